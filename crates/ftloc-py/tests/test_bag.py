"""ROS 2 bags written by `rosbags` (scripts/make_bags.py), read as the CLI does."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import ftloc
from conftest import REPO

pytest.importorskip("rosbags")


@pytest.fixture(scope="module", params=["mcap", "sqlite3"])
def bag(request, press, tmp_path_factory):
    out = tmp_path_factory.mktemp("bag") / f"press-{request.param}"
    subprocess.run(
        [sys.executable, str(REPO / "scripts" / "make_bags.py"), str(press / "wrench.csv"), str(out),
         "--storage", request.param],
        check=True, capture_output=True,
    )
    return out


def test_locate_a_bag_is_the_cli_json(cli, bag):
    expected = cli.json("locate", bag, "--format", "json")
    got = ftloc.locate(bag)
    assert got == expected
    assert got["frame"] == "ft_sensor" and len(got["contacts"]) == 3
    assert ftloc.locate(bag, topic="/ft_sensor/wrench") == expected


def test_read_log_of_a_bag_matches_its_csv_and_locates_as_the_cli(cli, bag, press):
    from_bag = ftloc.read_log(bag)
    from_csv = ftloc.read_log(press / "wrench.csv")
    np.testing.assert_array_equal(from_bag["wrench"], from_csv["wrench"])
    # Stamps are integer nanoseconds in a bag.
    np.testing.assert_allclose(from_bag["t"], from_csv["t"], rtol=0, atol=1e-9)
    expected = cli.json("locate", bag, "--format", "json")
    got = ftloc.locate_arrays(from_bag)
    assert got["contacts"] == expected["contacts"]
    assert got["noise"] == expected["noise"]


def test_a_missing_topic_is_the_cli_value_error(cli, bag):
    message = cli.error("locate", bag, "--topic", "/nope")
    with pytest.raises(ValueError) as err:
        ftloc.locate(bag, topic="/nope")
    assert str(err.value) == message
