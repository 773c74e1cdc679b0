"""ftloc.StreamingEstimator: the batch's contacts, and batch == per sample."""

from __future__ import annotations

import numpy as np
import pytest

import ftloc


@pytest.fixture(scope="module")
def setup(cli, press):
    log = press / "wrench.csv"
    batch = cli.json("locate", log, "--format", "json", "--method", "lsq")
    arrays = ftloc.read_log(log)
    noise = batch["noise"]
    return arrays, batch, dict(noise_force=noise["force_std_n"], noise_torque=noise["torque_std_nm"])


def run_batch(arrays, noise):
    est = ftloc.StreamingEstimator(1000.0, **noise)
    codes = est.update(arrays["t"], arrays["wrench"])
    closed = list(est.finished) + est.finish()
    return est, codes, closed


def test_streaming_finds_the_batch_contacts_within_their_sigma(setup):
    arrays, batch, noise = setup
    est, codes, closed = run_batch(arrays, noise)
    assert codes.dtype == np.uint8 and codes.shape == arrays["t"].shape
    assert len(closed) == len(batch["contacts"]) == 3
    assert est.contacts == 3
    for s, b in zip(closed, batch["contacts"]):
        assert abs(s["t_start"] - b["t_start"]) < 0.05
        assert s["observable"] and b["observable"]
        p_s, p_b = np.array(s["point"]), np.array(b["point"])
        sd = np.array(s["std"])
        # Two estimates from the same samples: their difference is a fraction
        # of either's standard deviation; 3 sigma of the stream's own.
        assert np.all(np.abs(p_s - p_b) < 3 * sd), (p_s, p_b, sd)


def test_batch_update_is_the_per_sample_update(setup):
    arrays, _, noise = setup
    _, codes, closed = run_batch(arrays, noise)
    est = ftloc.StreamingEstimator(1000.0, **noise)
    names = []
    one_by_one = []
    running = []
    for t, w in zip(arrays["t"].tolist(), arrays["wrench"]):
        names.append(est.update(t, w))
        one_by_one.extend(est.finished)
        if est.in_contact and est.estimate is not None:
            running.append(est.estimate)
            assert est.covariance.shape == (3, 3)
    one_by_one.extend(est.finish())
    assert names == [ftloc.STATUS_NAMES[c] for c in codes]
    assert one_by_one == closed
    assert running, "no running estimate while in contact"


def test_streaming_settings_are_checked():
    with pytest.raises(ValueError, match="forgetting_factor"):
        ftloc.StreamingEstimator(1000.0, noise_force=0.05, noise_torque=0.001, forgetting_factor=1.5)
    with pytest.raises(ValueError, match="noise_force"):
        ftloc.StreamingEstimator(1000.0, noise_force=[0.05, 0.05], noise_torque=0.001)
    with pytest.raises(FileNotFoundError):
        ftloc.StreamingEstimator(1000.0, noise_force=0.05, noise_torque=0.001, payload="missing.json")


def test_bad_samples_are_skipped_not_raised():
    est = ftloc.StreamingEstimator(1000.0, noise_force=0.05, noise_torque=0.001)
    assert est.update(0.0, [0, 0, 0, 0, 0, 0]) == "quiet"
    assert est.update(0.001, [float("nan"), 0, 0, 0, 0, 0]) == "quiet"
    assert est.update(0.0, [0, 0, 0, 0, 0, 0]) == "quiet"
    assert est.skipped == (1, 1)
    with pytest.raises(ValueError, match="6 numbers"):
        est.update(0.002, [0, 0, 0])


def test_streaming_with_a_payload_and_orientation(cli, moving_payload):
    log, payload = moving_payload / "wrench.csv", moving_payload / "payload.json"
    batch = cli.json("locate", log, "--format", "json", "--method", "lsq", "--payload", payload)
    arrays = ftloc.read_log(log)
    noise = batch["noise"]
    est = ftloc.StreamingEstimator(
        batch["log"]["rate_hz"], noise_force=noise["force_std_n"], noise_torque=noise["torque_std_nm"], payload=payload,
    )
    est.update(arrays["t"], arrays["wrench"], arrays["orientation"])
    closed = list(est.finished) + est.finish()
    assert len(closed) == len(batch["contacts"]) >= 1
    for s, b in zip(closed, batch["contacts"]):
        if s["observable"] and b["observable"]:
            assert np.all(np.abs(np.array(s["point"]) - np.array(b["point"])) < 3 * np.array(s["std"]))
