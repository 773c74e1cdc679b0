"""ftloc: where was the tool touched? Contact localisation from six-axis
force/torque logs, with the same answers as the ``ftloc`` command.

Functions (docs/python.md has a worked example):

* :func:`locate` -- the object of ``ftloc locate FILE --format json``.
* :func:`locate_arrays` -- the same on numpy arrays or a pandas DataFrame.
* :func:`read_log` -- a CSV log or ROS 2 bag as numpy arrays, read as the
  CLI reads it.
* :func:`calibrate` -- the payload JSON of ``ftloc calibrate --format json``.
* :class:`StreamingEstimator` -- the online estimator of ``ftloc live``, for
  control loops (one sample, or a batch of arrays, per call).

Options are the CLI's flags with ``_`` for ``-`` (``noise_force=0.05`` is
``--noise-force 0.05``; ``no_differences=True`` is ``--no-differences``).
Bad input raises ``ValueError`` (data, settings) or ``OSError`` (files;
``FileNotFoundError`` for a missing one) with the CLI's one-line message.
The work runs in Rust with the GIL released; no Python code runs per sample.
"""

from __future__ import annotations

import json as _json
import os as _os
import warnings as _warnings
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as _np

from . import _ftloc

__all__ = [
    "locate",
    "locate_arrays",
    "read_log",
    "calibrate",
    "StreamingEstimator",
    "STATUS_NAMES",
    "__version__",
]

__version__: str = _ftloc.__version__

#: The status names of :meth:`StreamingEstimator.update`, indexed by the codes
#: its batch form returns.
STATUS_NAMES: Tuple[str, ...] = tuple(_ftloc.STATUS_NAMES)

PathLike = Union[str, "_os.PathLike[str]"]
Payload = Union[PathLike, Mapping[str, Any], None]

# Column names (lower case) of a DataFrame, as the CSV reader accepts them
# (docs/locate.md).
_TIME_NAMES = ("t", "time", "timestamp")
_FORCE_NAMES = (
    ("fx", "force_x", "field.wrench.force.x"),
    ("fy", "force_y", "field.wrench.force.y"),
    ("fz", "force_z", "field.wrench.force.z"),
)
_TORQUE_NAMES = (
    ("tx", "mx", "torque_x", "field.wrench.torque.x"),
    ("ty", "my", "torque_y", "field.wrench.torque.y"),
    ("tz", "mz", "torque_z", "field.wrench.torque.z"),
)
_GROUPS = {
    "orientation": (("qw",), ("qx",), ("qy",), ("qz",)),
    "position": (("px",), ("py",), ("pz",)),
    "accel": (("ax",), ("ay",), ("az",)),
    "gyro": (("wx",), ("wy",), ("wz",)),
}


def _options(command: str) -> Dict[str, bool]:
    return dict(_ftloc._options(command))


_OPTIONS = {
    c: _options(c) for c in ("locate", "locate_arrays", "read_log", "calibrate", "calibrate_arrays")
}


def _flag_value(name: str, value: Any) -> str:
    if isinstance(value, (str, _os.PathLike)):
        return _os.fspath(value)
    if isinstance(value, (bool, _np.bool_)):
        raise ValueError(f"option {name}={value!r}: a number or text is needed, not a bool")
    if isinstance(value, (int, _np.integer)):
        return str(int(value))
    if isinstance(value, (float, _np.floating)):
        return repr(float(value))
    if isinstance(value, (list, tuple, _np.ndarray)):
        return ",".join(_flag_value(name, v) for v in _np.asarray(value).ravel().tolist())
    return str(value)


def _argv(command: str, first: Optional[str], options: Mapping[str, Any]) -> List[str]:
    """The CLI arguments of ``options`` (flag names with ``_``), checked
    against the options ``command`` takes."""
    valid = _OPTIONS[command]
    argv = [] if first is None else [first]
    for name, value in options.items():
        if name not in valid:
            raise ValueError(
                f"unknown option {name!r} for ftloc.{command}; valid options: {', '.join(sorted(valid))}"
            )
        if value is None:
            continue
        flag = "--" + name.replace("_", "-")
        if not valid[name]:
            if not isinstance(value, (bool, _np.bool_)):
                raise ValueError(f"option {name} is a switch: give {name}=True or leave it out")
            if value:
                argv.append(flag)
            continue
        argv.append(f"{flag}={_flag_value(name, value)}")
    return argv


def _payload_options(payload: Payload) -> Tuple[Dict[str, Any], Optional[str]]:
    """A payload path becomes the --payload flag (the CLI's own reading and
    messages); a dict is handed over as JSON."""
    if payload is None:
        return {}, None
    if isinstance(payload, (str, _os.PathLike)):
        return {"payload": payload}, None
    if isinstance(payload, Mapping):
        return {}, _json.dumps(dict(payload))
    raise ValueError(
        f"payload must be a path to a payload JSON file or a dict, not {type(payload).__name__}"
    )


def _warn(warnings: Sequence[str]) -> None:
    for w in warnings:
        _warnings.warn(w, RuntimeWarning, stacklevel=3)


def _path(path: PathLike) -> str:
    if not isinstance(path, (str, _os.PathLike)):
        raise ValueError(f"path must be a str or os.PathLike, not {type(path).__name__}")
    return _os.fspath(path)


def _float_array(name: str, value: Any, ndim: int) -> Optional[_np.ndarray]:
    if value is None:
        return None
    a = _np.ascontiguousarray(value, dtype=_np.float64)
    if ndim == 1 and a.ndim != 1:
        raise ValueError(f"<arrays>: {name} has shape {a.shape}, not (N,)")
    if ndim == 2 and a.ndim != 2:
        raise ValueError(f"<arrays>: {name} has shape {a.shape}, not (N, width)")
    return a


def _frame_columns(frame: Any) -> Dict[str, Any]:
    """The arrays of a pandas DataFrame (or anything with ``columns``) named
    as the CSV reader names them, any case."""
    by_name = {str(c).strip().lower(): c for c in frame.columns}

    def column(names: Sequence[str]) -> Optional[Any]:
        for n in names:
            if n in by_name:
                return by_name[n]
        return None

    def group(spec: Sequence[Sequence[str]], what: str, required: bool) -> Optional[_np.ndarray]:
        found = [column(names) for names in spec]
        if all(c is None for c in found) and not required:
            return None
        missing = [names[0] for names, c in zip(spec, found) if c is None]
        if missing:
            raise ValueError(
                f"<DataFrame>: no column for {', '.join(missing)} ({what}); found columns "
                f"[{', '.join(map(str, frame.columns))}]"
            )
        return _np.column_stack([_np.asarray(frame[c], dtype=_np.float64) for c in found])

    time = column(_TIME_NAMES)
    if time is None:
        raise ValueError(
            f"<DataFrame>: no time column (t, time or timestamp, seconds); found columns "
            f"[{', '.join(map(str, frame.columns))}]"
        )
    out: Dict[str, Any] = {
        "t": _np.asarray(frame[time], dtype=_np.float64),
        "wrench": group(_FORCE_NAMES + _TORQUE_NAMES, "the wrench", True),
    }
    for key, spec in _GROUPS.items():
        out[key] = group(spec, key, False)
    return out


def _columns(
    t: Any,
    wrench: Any,
    orientation: Any,
    position: Any,
    accel: Any,
    gyro: Any,
) -> Dict[str, Optional[_np.ndarray]]:
    """The arrays of a call: ``t`` and ``wrench`` (any array-like), or a
    DataFrame in ``t`` (CONTRACT column names), or the dict read_log gives."""
    given = {"orientation": orientation, "position": position, "accel": accel, "gyro": gyro}
    if wrench is None:
        if hasattr(t, "columns"):
            cols = _frame_columns(t)
        elif isinstance(t, Mapping):
            cols = dict(t)
            if "t" not in cols or "wrench" not in cols:
                raise ValueError("a dict of arrays needs the keys 't' and 'wrench' (as read_log gives)")
        else:
            raise ValueError(
                "give t (N,) and wrench (N, 6), a pandas DataFrame with columns t,fx,fy,fz,tx,ty,tz, "
                "or the dict read_log returns"
            )
        for key, value in given.items():
            if value is not None:
                cols[key] = value
    else:
        cols = {"t": t, "wrench": wrench, **given}
    out = {"t": _float_array("t", cols["t"], 1), "wrench": _float_array("wrench", cols["wrench"], 2)}
    for key in given:
        out[key] = _float_array(key, cols.get(key), 2)
    return out


def locate(
    path: PathLike,
    *,
    method: str = "robust",
    payload: Payload = None,
    topic: Optional[str] = None,
    **options: Any,
) -> Dict[str, Any]:
    """Find the contact events in a wrench log and locate each one.

    The same object as ``ftloc locate PATH --format json`` prints (same keys
    and values; ``None`` for null): ``contacts`` (one dict per event, in time
    order: ``t_start``, ``t_end``, ``samples``, ``observable``, ``point``,
    ``std``, ``covariance`` in metres in the sensor frame, ``line``,
    ``residual_rms``, ``peak_force``, ``spread_deg``, ``flags``, ...), and
    ``log``, ``noise``, ``warnings``, ``method``, ``frame``, ``units``.

    Args:
        path: a CSV wrench log (also ``.gz``/``.zst``) or a ROS 2 bag (a
            folder with ``metadata.yaml``, a ``.mcap`` or ``.db3`` file).
        method: ``"robust"`` (default), ``"lsq"`` or ``"paper"``.
        payload: a payload JSON file (e.g. from ``ftloc calibrate``) or a
            dict with its fields; tool gravity and bias are removed first.
        topic: a bag's ``WrenchStamped`` topic (default: its only one).
        **options: any other ``ftloc locate`` flag with ``_`` for ``-``:
            ``noise_force``, ``noise_torque`` (a number or three),
            ``lowpass``, ``onset_sigma``, ``end_sigma``, ``min_quiet``,
            ``no_differences=True``, ``torque_unit="Nmm"``, ``time_unit``,
            ``rate``, ``columns``, ``truth``, ``out`` (an MCAP file),
            ``plot`` (a folder for the pictures: ``timeline.png``,
            ``contact-NN.png``, ``index.html``; docs/locate.md), ...

    Returns:
        The JSON object as a dict. The warnings the CLI prints are in
        ``result["warnings"]`` and are also issued as ``RuntimeWarning``.

    Raises:
        FileNotFoundError, OSError: the file cannot be opened or read.
        ValueError: bad data or settings (an unknown option, a bad column,
            an unknown method), with the CLI's message.
    """
    extra, payload_json = _payload_options(payload)
    argv = _argv("locate", _path(path), {"method": method, "topic": topic, **extra, **options})
    text, warnings = _ftloc._locate(argv, payload_json)
    _warn(warnings)
    return _json.loads(text)


def locate_arrays(
    t: Any,
    wrench: Any = None,
    *,
    orientation: Any = None,
    method: str = "robust",
    payload: Payload = None,
    position: Any = None,
    accel: Any = None,
    gyro: Any = None,
    **options: Any,
) -> Dict[str, Any]:
    """Locate the contacts in a log held in memory.

    The same contacts as ``ftloc locate`` on a file with the same numbers.

    Args:
        t: times in seconds, shape (N,), strictly increasing; or a pandas
            DataFrame with the CSV log's column names (``t``, ``fx`` .. ``tz``,
            optionally ``qw`` .. ``qz``, ``px`` .. ``pz``, ``ax`` .. ``az``,
            ``wx`` .. ``wz``; aliases as in docs/locate.md), or the dict
            :func:`read_log` returns; ``wrench`` is then left out.
        wrench: shape (N, 6): fx, fy, fz (N), tx, ty, tz (N*m), sensor frame.
        orientation: shape (N, 4): qw, qx, qy, qz of ``world_from_sensor``.
        method: ``"robust"`` (default), ``"lsq"`` or ``"paper"``.
        payload: a payload JSON file or a dict (needs the orientation or an
            IMU).
        position: shape (N, 3): the sensor origin in the world (m).
        accel: shape (N, 3): an IMU's accelerometer (m/s², specific force).
        gyro: shape (N, 3): an IMU's gyro (rad/s).
        **options: the locate flags that do not describe a file:
            ``noise_force``, ``noise_torque``, ``lowpass``, ``onset_sigma``,
            ``end_sigma``, ``min_quiet``, ``no_differences``.

    Any array-like is taken; float64 C-contiguous arrays are used without a
    copy. Non-finite values are refused (the CLI skips such CSV rows: drop
    them first, e.g. ``df.dropna()``).

    Returns:
        The object of ``ftloc locate --format json``; ``log.file`` is
        ``"<arrays>"`` and ``log.format`` ``"arrays"``.

    Raises:
        ValueError: bad shapes, non-finite or implausible values, times that
            do not increase, bad settings.
    """
    cols = _columns(t, wrench, orientation, position, accel, gyro)
    extra, payload_json = _payload_options(payload)
    argv = _argv("locate_arrays", "<arrays>", {"method": method, **extra, **options})
    text, warnings = _ftloc._locate_arrays(
        cols["t"], cols["wrench"], cols["orientation"], cols["position"], cols["accel"], cols["gyro"],
        argv, payload_json,
    )
    _warn(warnings)
    return _json.loads(text)


def read_log(path: PathLike, **options: Any) -> Dict[str, _np.ndarray]:
    """Read a wrench log (CSV or ROS 2 bag) as ``ftloc locate`` reads it.

    Args:
        path: a CSV wrench log (also ``.gz``/``.zst``) or a ROS 2 bag.
        **options: the CLI's input flags: ``topic``, ``orientation_topic``,
            ``imu_topic``, ``pose_topic``, ``world_frame``, ``sensor_frame``,
            ``use_record_time`` (bags); ``torque_unit``, ``force_unit``,
            ``time_unit``, ``accel_unit``, ``gyro_unit``, ``rate``,
            ``columns``, ``delimiter`` (CSV).

    Returns:
        A dict of float64 arrays in SI units: ``t`` (N,), ``wrench`` (N, 6)
        and, when the log has them, ``orientation`` (N, 4, qw..qz),
        ``position`` (N, 3), ``accel`` (N, 3), ``gyro`` (N, 3); NaN rows
        where a sample lacks a motion value. Rows the CLI skips (empty cells)
        are not in it. Reader warnings are issued as ``RuntimeWarning``.

    Raises:
        FileNotFoundError, OSError: the file cannot be opened or read.
        ValueError: a malformed log, with the CLI's message.
    """
    argv = _argv("read_log", _path(path), options)
    arrays, warnings = _ftloc._read_log(argv)
    _warn(warnings)
    return arrays


def calibrate(
    log: Any,
    wrench: Any = None,
    *,
    orientation: Any = None,
    position: Any = None,
    accel: Any = None,
    gyro: Any = None,
    **options: Any,
) -> Dict[str, Any]:
    """Identify the payload (mass, centre of mass, biases; inertia from free
    motion) from a log without contact.

    Args:
        log: a path (CSV or bag: as ``ftloc calibrate PATH --format json``),
            or the times (N,) with ``wrench`` (N, 6), or a DataFrame, or the
            dict :func:`read_log` returns.
        wrench, orientation, position, accel, gyro: the arrays, as in
            :func:`locate_arrays` (static poses need the orientation; free
            motion an IMU or a pose).
        **options: the calibrate flags: ``--from`` as
            ``**{"from": "static-poses"}`` (a Python keyword), ``gravity``
            (three numbers),
            ``min_pose_secs``, ``min_pose_samples``, ``settle_secs``,
            ``force_tolerance``, ``torque_tolerance``,
            ``motion_window_secs``, and for a path the input flags.

    Returns:
        The payload JSON object (``mass_kg``, ``com_m``, ``force_bias_n``,
        ``torque_bias_nm``, ``gravity_world``, ``inertia_kgm2`` and ``fit``);
        ``None`` where the log cannot determine a value. It can be passed
        as ``payload=`` to :func:`locate`.

    Raises:
        FileNotFoundError, OSError: the file cannot be opened or read.
        ValueError: a log that cannot determine the payload, bad settings.
    """
    if isinstance(log, (str, _os.PathLike)) and wrench is None:
        argv = _argv("calibrate", _os.fspath(log), options)
        text, warnings = _ftloc._calibrate(argv)
    else:
        cols = _columns(log, wrench, orientation, position, accel, gyro)
        argv = _argv("calibrate_arrays", "<arrays>", options)
        text, warnings = _ftloc._calibrate_arrays(
            cols["t"], cols["wrench"], cols["orientation"], cols["position"], cols["accel"], cols["gyro"],
            argv,
        )
    _warn(warnings)
    return _json.loads(text)


class StreamingEstimator:
    """The online estimator of ``ftloc live``: contact onset, a running
    point with its covariance while the contact lasts, and the final contact
    when it closes; fixed memory, no allocation per sample.

    Args:
        rate_hz: the stream's sample rate (Hz).
        noise_force: the force noise, 1-sigma per axis (N): one number or
            three (e.g. ``result["noise"]["force_std_n"]`` of a locate run on
            a quiet stretch, or the sensor's datasheet).
        noise_torque: the torque noise, 1-sigma per axis (N*m).
        payload: a payload JSON file or dict: biases, gravity (and inertia)
            removed from each sample, from its orientation.
        forgetting_factor: in (0, 1]; 1 keeps every sample of the event,
            ``1 - 1/N`` follows a contact that moves over about N samples.
        solve_every: re-solve the running estimate every this many samples.
        warm_start: warm-started running re-solves (see docs/live.md).
        onset_sigma, end_sigma, min_quiet: the event thresholds (noise
            sigmas; seconds), as the locate flags of the same names.

    Attributes:
        in_contact: whether a contact is in progress.
        estimate: the running point (3,) in metres, or None.
        covariance: its 3x3 covariance (m²), or None.
        line: the running line of action (point, direction), or None.
        finished: the contacts closed by the last ``update`` or ``finish``
            (dicts with the fields of a ``contacts`` entry of locate).
        last_contact: the most recent closed contact, or None.
        status: the name of the last status.
        contacts, spikes, skipped: counters.
    """

    def __init__(
        self,
        rate_hz: float,
        *,
        noise_force: Union[float, Sequence[float]],
        noise_torque: Union[float, Sequence[float]],
        payload: Payload = None,
        forgetting_factor: float = 1.0,
        solve_every: int = 16,
        warm_start: bool = True,
        onset_sigma: Optional[float] = None,
        end_sigma: Optional[float] = None,
        min_quiet: Optional[float] = None,
    ) -> None:
        extra, payload_json = _payload_options(payload)
        self._inner = _ftloc.StreamingEstimator(
            float(rate_hz),
            noise_force=noise_force,
            noise_torque=noise_torque,
            payload_json=payload_json,
            payload_path=extra.get("payload"),
            forgetting_factor=float(forgetting_factor),
            solve_every=int(solve_every),
            warm_start=bool(warm_start),
            onset_sigma=onset_sigma,
            end_sigma=end_sigma,
            min_quiet=min_quiet,
        )
        #: The native update, bound once: a single-sample call goes straight
        #: to Rust (see :meth:`update`).
        self.update = self._inner.update

    def update(self, t: Any, wrench: Any, orientation: Any = None) -> Any:  # noqa: F811 (replaced per instance)
        """Feed one sample or a batch.

        One sample: ``t`` a number (s), ``wrench`` 6 numbers (fx..tz, N and
        N*m), ``orientation`` 4 numbers (qw..qz) or None; returns the status
        name: ``"quiet"``, ``"onset"``, ``"in_contact"`` or ``"closed"``.

        A batch: ``t`` float64 (N,), ``wrench`` float64 (N, 6),
        ``orientation`` (N, 4) or None; runs the N updates in Rust with the
        GIL released and returns the N status codes (uint8; names in
        :data:`STATUS_NAMES`); ``finished`` then holds every contact closed
        during the batch.

        Samples that are not finite or whose time does not increase are
        ignored (counted in ``skipped``).
        """
        return self._inner.update(t, wrench, orientation)

    def finish(self) -> List[Dict[str, Any]]:
        """End the stream: close the open events; returns the contacts that
        closed (flagged ``open_at_end`` when in contact)."""
        return self._inner.finish()

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name == "_inner":
            raise AttributeError(name)
        return getattr(self._inner, name)

    def __repr__(self) -> str:
        return f"<ftloc.StreamingEstimator status={self.status!r} contacts={self.contacts}>"
