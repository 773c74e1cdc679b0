"""Type stubs of the native module ftloc._ftloc (use the functions of
``ftloc`` itself; these are its building blocks)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
STATUS_NAMES: Sequence[str]

_F64 = npt.NDArray[np.float64]

def _options(command: str) -> List[Tuple[str, bool]]: ...
def _locate(argv: List[str], payload_json: Optional[str] = None) -> Tuple[str, List[str]]: ...
def _locate_arrays(
    t: _F64,
    wrench: _F64,
    orientation: Optional[_F64],
    position: Optional[_F64],
    accel: Optional[_F64],
    gyro: Optional[_F64],
    argv: List[str],
    payload_json: Optional[str] = None,
) -> Tuple[str, List[str]]: ...
def _read_log(argv: List[str]) -> Tuple[Dict[str, _F64], List[str]]: ...
def _calibrate(argv: List[str]) -> Tuple[str, List[str]]: ...
def _calibrate_arrays(
    t: _F64,
    wrench: _F64,
    orientation: Optional[_F64],
    position: Optional[_F64],
    accel: Optional[_F64],
    gyro: Optional[_F64],
    argv: List[str],
) -> Tuple[str, List[str]]: ...

class StreamingEstimator:
    def __init__(
        self,
        rate_hz: float,
        *,
        noise_force: Union[float, Sequence[float]],
        noise_torque: Union[float, Sequence[float]],
        payload_json: Optional[str] = None,
        payload_path: Optional[str] = None,
        forgetting_factor: float = 1.0,
        solve_every: int = 16,
        warm_start: bool = True,
        onset_sigma: Optional[float] = None,
        end_sigma: Optional[float] = None,
        min_quiet: Optional[float] = None,
    ) -> None: ...
    def update(self, t: Any, wrench: Any, orientation: Any = None) -> Union[str, npt.NDArray[np.uint8]]: ...
    def finish(self) -> List[Dict[str, Any]]: ...
    @property
    def in_contact(self) -> bool: ...
    @property
    def estimate(self) -> Optional[_F64]: ...
    @property
    def covariance(self) -> Optional[_F64]: ...
    @property
    def line(self) -> Optional[Tuple[_F64, _F64]]: ...
    @property
    def finished(self) -> List[Dict[str, Any]]: ...
    @property
    def last_contact(self) -> Optional[Dict[str, Any]]: ...
    @property
    def status(self) -> str: ...
    @property
    def contacts(self) -> int: ...
    @property
    def spikes(self) -> int: ...
    @property
    def skipped(self) -> Tuple[int, int]: ...
