"""ftloc.locate and ftloc.locate_arrays give the CLI's answers."""

from __future__ import annotations

import json
import threading
import time
import warnings

import numpy as np
import pandas as pd
import pytest

import ftloc

# The parts of the JSON that depend on the data only (log.file, format and
# header name the input, which differs between a file and arrays).
SAME_FOR_ARRAYS = ("contacts", "noise", "method", "frame", "units")
LOG_FIELDS = ("samples", "t_first", "t_last", "rate_hz", "spikes")


@pytest.mark.parametrize("method", ["robust", "lsq", "paper"])
def test_locate_is_the_cli_json(cli, press, method):
    log = press / "wrench.csv"
    expected = cli.json("locate", log, "--format", "json", "--method", method)
    got = ftloc.locate(str(log), method=method)
    assert got == expected
    assert len(got["contacts"]) == 3


def test_locate_options_are_the_cli_flags(cli, press):
    log = press / "wrench.csv"
    expected = cli.json(
        "locate", log, "--format", "json", "--noise-force", "0.06,0.06,0.07", "--noise-torque", "0.0015",
        "--lowpass", "200", "--onset-sigma", "8", "--no-differences", "--truth", press / "truth.json",
    )
    got = ftloc.locate(
        log, noise_force=[0.06, 0.06, 0.07], noise_torque=0.0015, lowpass=200, onset_sigma=8.0,
        no_differences=True, truth=press / "truth.json",
    )
    assert got == expected
    assert got["noise"]["source"] == "given"
    assert got["truth"]["summary"]["compared"] >= 1


def test_locate_with_a_payload_file_or_dict(cli, moving_payload):
    log, payload = moving_payload / "wrench.csv", moving_payload / "payload.json"
    expected = cli.json("locate", log, "--format", "json", "--payload", payload)
    assert ftloc.locate(log, payload=payload) == expected
    with open(payload) as f:
        as_dict = json.load(f)
    assert ftloc.locate(log, payload=as_dict)["contacts"] == expected["contacts"]
    arrays = ftloc.read_log(log)
    assert "orientation" in arrays
    got = ftloc.locate_arrays(arrays["t"], arrays["wrench"], orientation=arrays["orientation"], payload=as_dict)
    assert got["contacts"] == expected["contacts"]


def test_locate_writes_the_mcap_of_out_as_the_cli(cli, press, tmp_path):
    log = press / "wrench.csv"
    expected = cli.json("locate", log, "--format", "json", "--out", tmp_path / "cli.mcap",
                        "--start-time", "2026-01-01T00:00:00Z")
    got = ftloc.locate(log, out=tmp_path / "py.mcap", start_time="2026-01-01T00:00:00Z")
    assert got == expected
    assert (tmp_path / "py.mcap").read_bytes() == (tmp_path / "cli.mcap").read_bytes()
    # --start-time needs --out: clap's usage error, the CLI's line.
    message = cli.error("locate", log, "--start-time", "2026-01-01T00:00:00Z")
    with pytest.raises(ValueError) as err:
        ftloc.locate(log, start_time="2026-01-01T00:00:00Z")
    assert str(err.value) == message


def check_same_as_cli(got: dict, expected: dict) -> None:
    for key in SAME_FOR_ARRAYS:
        assert got[key] == expected[key], key
    for key in LOG_FIELDS:
        assert got["log"][key] == expected["log"][key], key
    assert got["log"]["file"] == "<arrays>" and got["log"]["format"] == "arrays"


@pytest.mark.parametrize("method", ["robust", "paper"])
def test_locate_arrays_on_read_log_is_the_cli(cli, press, method):
    log = press / "wrench.csv"
    expected = cli.json("locate", log, "--format", "json", "--method", method)
    arrays = ftloc.read_log(log)
    assert set(arrays) == {"t", "wrench"}
    assert arrays["t"].dtype == np.float64 and arrays["wrench"].shape == (arrays["t"].size, 6)
    check_same_as_cli(ftloc.locate_arrays(arrays["t"], arrays["wrench"], method=method), expected)
    # The dict itself, and plain lists (any array-like), give the same.
    check_same_as_cli(ftloc.locate_arrays(arrays, method=method), expected)
    small = {k: v.tolist() for k, v in arrays.items()}
    check_same_as_cli(ftloc.locate_arrays(small["t"], small["wrench"], method=method), expected)


def test_locate_arrays_on_a_pandas_dataframe(cli, press):
    log = press / "wrench.csv"
    expected = cli.json("locate", log, "--format", "json")
    # pandas' own reader; its default float parsing may differ from a
    # correctly rounded one in the last bit, so ask for round-trip parsing
    # where this pandas has the option.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        frame = pd.read_csv(log, comment="#", float_precision="round_trip")
    check_same_as_cli(ftloc.locate_arrays(frame), expected)
    # Column names in another case and order, and a Fortran-ordered copy.
    shuffled = frame[["tz", "fx", "t", "fy", "tx", "fz", "ty"]].rename(columns=str.upper)
    check_same_as_cli(ftloc.locate_arrays(shuffled), expected)
    wrench = np.asfortranarray(frame[["fx", "fy", "fz", "tx", "ty", "tz"]].to_numpy())
    check_same_as_cli(ftloc.locate_arrays(frame["t"].to_numpy(), wrench), expected)


def test_read_log_reads_motion_columns_as_the_cli(moving_payload):
    arrays = ftloc.read_log(moving_payload / "wrench.csv")
    n = arrays["t"].size
    assert arrays["orientation"].shape == (n, 4)
    norms = np.linalg.norm(arrays["orientation"], axis=1)
    assert np.all(np.abs(norms - 1) < 1e-6)
    assert np.all(np.diff(arrays["t"]) > 0)


def test_read_log_units_follow_the_flags(press):
    si = ftloc.read_log(press / "wrench.csv")
    scaled = ftloc.read_log(press / "wrench.csv", torque_unit="Nmm", time_unit="ms")
    np.testing.assert_array_equal(scaled["wrench"][:, :3], si["wrench"][:, :3])
    np.testing.assert_allclose(scaled["wrench"][:, 3:], si["wrench"][:, 3:] * 1e-3, rtol=1e-15)
    np.testing.assert_allclose(scaled["t"], si["t"] * 1e-3, rtol=1e-15)


def test_warnings_are_in_the_result_and_issued(cli, press):
    # Forces read as mN when they are N: the points land 1000 times too far.
    log = press / "wrench.csv"
    expected = cli.json("locate", log, "--format", "json", "--force-unit", "mN")
    assert expected["warnings"]
    with pytest.warns(RuntimeWarning, match="more than 3 m from the sensor"):
        got = ftloc.locate(log, force_unit="mN")
    assert got == expected


def test_the_gil_is_released_during_a_long_locate(press):
    arrays = ftloc.read_log(press / "wrench.csv")
    # 160 copies of the log, one after the other: about 16 minutes at 1 kHz
    # (the call must last long enough to see the other thread run in it).
    reps = 160
    span = arrays["t"][-1] - arrays["t"][0] + 0.001
    t = np.concatenate([arrays["t"] + k * span for k in range(reps)])
    wrench = np.tile(arrays["wrench"], (reps, 1))
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    worker = threading.Thread(target=count)
    worker.start()
    start = time.perf_counter()
    result = ftloc.locate_arrays(t, wrench, method="lsq")
    end = time.perf_counter()
    done.set()
    worker.join()
    assert len(result["contacts"]) == 3 * reps
    during = [x for x in ticks if start < x < end]
    # The other thread kept running: ticks spread over the call, not only before and after.
    assert end - start > 0.05
    assert len(during) >= 0.2 * (end - start) / 0.0011, (len(during), end - start)


def test_locate_draws_the_pictures_of_plot_as_the_cli(cli, press, tmp_path):
    log = press / "wrench.csv"
    expected = cli.json("locate", log, "--format", "json", "--plot", tmp_path / "cli")
    got = ftloc.locate(log, plot=tmp_path / "py")
    assert got == expected
    names = sorted(p.name for p in (tmp_path / "py").iterdir())
    assert names == ["contact-01.png", "contact-02.png", "contact-03.png", "index.html", "timeline.png"]
    assert names == sorted(p.name for p in (tmp_path / "cli").iterdir())
    # The same drawing of the same data.
    for name in names:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    arrays = ftloc.read_log(log)
    got = ftloc.locate_arrays(arrays["t"], arrays["wrench"], plot=tmp_path / "arrays")
    assert got["contacts"] == expected["contacts"]
    assert sorted(p.name for p in (tmp_path / "arrays").iterdir()) == names
    # A file in the way: the CLI's message.
    (tmp_path / "file").write_text("x")
    message = cli.error("locate", log, "--plot", tmp_path / "file")
    with pytest.raises(ValueError) as err:
        ftloc.locate(log, plot=tmp_path / "file")
    assert str(err.value) == message


def test_locate_with_the_tool_mesh_is_the_cli_json(cli, tmp_path):
    box = tmp_path / "box"
    cli.run("simulate", "mesh-straight", "--seed", "1", "--out", str(box))
    log, mesh = box / "wrench.csv", box / "tool.stl"
    expected = cli.json("locate", log, "--format", "json", "--tool-mesh", mesh)
    assert [c["source"] for c in expected["contacts"]] == ["mesh"] * 5
    assert all(c["observable"] for c in expected["contacts"])
    assert ftloc.locate(log, tool_mesh=mesh) == expected
    arrays = ftloc.read_log(log)
    got = ftloc.locate_arrays(arrays["t"], arrays["wrench"], tool_mesh=mesh)
    assert got["contacts"] == expected["contacts"]
