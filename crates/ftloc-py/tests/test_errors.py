"""Bad input raises OSError or ValueError with the CLI's message."""

from __future__ import annotations

import numpy as np
import pytest

import ftloc


def test_a_missing_file_is_file_not_found_with_the_cli_message(cli, tmp_path):
    missing = tmp_path / "missing.csv"
    message = cli.error("locate", missing, "--format", "json")
    for call in (ftloc.locate, ftloc.read_log, ftloc.calibrate):
        with pytest.raises(FileNotFoundError) as err:
            call(missing)
        assert isinstance(err.value, OSError)
        assert str(err.value).replace("calibrate", "locate") == message.replace("calibrate", "locate")


def test_a_missing_payload_file_is_file_not_found(cli, press, tmp_path):
    missing = tmp_path / "payload.json"
    message = cli.error("locate", press / "wrench.csv", "--payload", missing)
    with pytest.raises(FileNotFoundError) as err:
        ftloc.locate(press / "wrench.csv", payload=missing)
    assert str(err.value) == message


def test_a_missing_column_is_the_cli_value_error(cli, tmp_path):
    log = tmp_path / "no_fz.csv"
    log.write_text("t,fx,fy,tx,ty,tz\n0,1,2,3,4,5\n0.001,1,2,3,4,5\n")
    message = cli.error("locate", log, "--format", "json")
    assert "fz" in message
    for call in (ftloc.locate, ftloc.read_log):
        with pytest.raises(ValueError) as err:
            call(log)
        assert str(err.value) == message


def test_a_bad_cell_is_the_cli_value_error(cli, tmp_path):
    log = tmp_path / "bad.csv"
    log.write_text("t,fx,fy,fz,tx,ty,tz\n0,1,2,3,4,5,6\n0.001,1,abc,3,4,5,6\n")
    message = cli.error("locate", log)
    assert ":3" in message  # line 3
    with pytest.raises(ValueError) as err:
        ftloc.locate(log)
    assert str(err.value) == message


def test_bad_method_and_bad_values_are_the_cli_value_errors(cli, press):
    log = press / "wrench.csv"
    for flags, options in [
        (["--method", "best"], {"method": "best"}),
        (["--lowpass", "-3"], {"lowpass": -3}),
        (["--noise-force", "0.1"], {"noise_force": 0.1}),
        (["--end-sigma", "9"], {"end_sigma": 9}),
    ]:
        message = cli.error("locate", log, *flags)
        with pytest.raises(ValueError) as err:
            ftloc.locate(log, **options)
        assert str(err.value) == message


def test_an_unknown_option_is_a_value_error_listing_the_valid_ones(press):
    with pytest.raises(ValueError) as err:
        ftloc.locate(press / "wrench.csv", noise=0.1)
    text = str(err.value)
    assert "'noise'" in text and "noise_force" in text and "onset_sigma" in text
    with pytest.raises(ValueError, match="unknown option 'rate'"):
        ftloc.locate_arrays([0.0, 0.001], np.zeros((2, 6)), rate=1000)
    with pytest.raises(ValueError, match="switch"):
        ftloc.locate(press / "wrench.csv", no_differences="yes")


def test_bad_arrays_are_value_errors_naming_the_row_and_column():
    t = np.arange(100) * 0.001
    wrench = np.zeros((100, 6))
    wrench[40, 4] = np.nan
    with pytest.raises(ValueError, match=r"wrench\[40, 4\] \(ty\) is NaN"):
        ftloc.locate_arrays(t, wrench)
    with pytest.raises(ValueError, match=r"shape \[100, 5\]"):
        ftloc.locate_arrays(t, np.zeros((100, 5)))
    with pytest.raises(ValueError, match=r"t\[51\] = 0.05 s is not after"):
        ftloc.locate_arrays(np.r_[t[:51], t[50:99]], np.zeros((100, 6)))
    with pytest.raises(ValueError, match="orientation\\[0\\] has norm 2"):
        ftloc.locate_arrays(t, np.zeros((100, 6)), orientation=np.tile([2.0, 0, 0, 0], (100, 1)))
    with pytest.raises(ValueError, match="no column for fz"):
        import pandas as pd

        ftloc.locate_arrays(pd.DataFrame({"t": t, "fx": 0.0, "fy": 0.0, "tx": 0.0, "ty": 0.0, "tz": 0.0}))


def test_a_payload_without_orientation_is_the_cli_error(cli, press, moving_payload):
    log, payload = press / "wrench.csv", moving_payload / "payload.json"
    message = cli.error("locate", log, "--payload", payload)
    with pytest.raises(ValueError) as err:
        ftloc.locate(log, payload=payload)
    assert str(err.value) == message
