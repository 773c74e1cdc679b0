"""ftloc.calibrate gives the payload JSON of `ftloc calibrate --format json`."""

from __future__ import annotations

import json

import pytest

import ftloc


def test_calibrate_a_file_is_the_cli_json(cli, static_poses):
    log = static_poses / "wrench.csv"
    expected = cli.json("calibrate", log, "--format", "json")
    got = ftloc.calibrate(log)
    assert got == expected
    with open(static_poses / "payload.json") as f:
        truth = json.load(f)
    assert got["mass_kg"] == pytest.approx(truth["mass_kg"], rel=0.02)


def test_calibrate_options_are_the_cli_flags(cli, static_poses):
    log = static_poses / "wrench.csv"
    expected = cli.json(
        "calibrate", log, "--format", "json", "--from", "static-poses", "--min-pose-samples", "80",
        "--gravity", "0,0,-9.81",
    )
    got = ftloc.calibrate(log, **{"from": "static-poses"}, min_pose_samples=80, gravity=[0, 0, -9.81])
    assert got == expected


def test_calibrate_arrays_is_the_cli_json(cli, static_poses):
    log = static_poses / "wrench.csv"
    expected = cli.json("calibrate", log, "--format", "json")
    arrays = ftloc.read_log(log)
    assert ftloc.calibrate(arrays) == expected
    assert ftloc.calibrate(arrays["t"], arrays["wrench"], orientation=arrays["orientation"]) == expected


def test_the_calibration_feeds_locate(cli, moving_payload, tmp_path):
    # A payload dict from calibrate goes back into locate as it is.
    log = moving_payload / "wrench.csv"
    with open(moving_payload / "payload.json") as f:
        payload = json.load(f)
    path = tmp_path / "payload.json"
    path.write_text(json.dumps(payload))
    assert ftloc.locate(log, payload=payload)["contacts"] == ftloc.locate(log, payload=path)["contacts"]


def test_calibrate_without_orientation_is_the_cli_error(cli, press):
    log = press / "wrench.csv"
    message = cli.error("calibrate", log, "--format", "json")
    with pytest.raises(ValueError) as err:
        ftloc.calibrate(log)
    assert str(err.value) == message


def test_calibrate_free_motion_is_the_cli_json(cli, free_motion):
    log = free_motion / "wrench.csv"
    expected = cli.json("calibrate", log, "--format", "json")
    got = ftloc.calibrate(log)
    assert got == expected
    with open(free_motion / "payload.json") as f:
        truth = json.load(f)
    # The simulator's tool: inertia identified, mass within 0.5 %.
    assert got["inertia_kgm2"] is not None
    assert got["mass_kg"] == pytest.approx(truth["mass_kg"], rel=0.005)


def test_locate_a_moving_robot_is_the_cli_json(cli, moving_contacts):
    log = moving_contacts / "wrench.csv"
    payload = moving_contacts / "payload.json"
    expected = cli.json("locate", log, "--payload", payload, "--format", "json")
    assert ftloc.locate(log, payload=payload) == expected
    assert len(expected["contacts"]) > 0
