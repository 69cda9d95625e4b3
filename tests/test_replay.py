"""Replaying a log: the settings chosen from what the log shows, and a dense bag's path kept
at its true length."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from rotornav import LaserRangeFinder, Pose2
from rotornav.cli import app
from rotornav.io.bags import write_bag
from rotornav.world.world import World

pytest.importorskip("rosbags", reason="the 'bags' extra (rosbags) is not installed")


def corridor() -> World:
    """A 16 x 3 m corridor with posts along one wall (a straight corridor alone would not fix
    the position along it)."""
    segments = [(-2, 0, 14, 0), (14, 0, 14, 3), (14, 3, -2, 3), (-2, 3, -2, 0)]
    for x in np.arange(-1.0, 13.5, 1.7):
        segments += [(x, 2.7, x + 0.3, 2.7), (x + 0.3, 2.7, x + 0.3, 3.0), (x, 2.7, x, 3.0)]
    return World.from_segments(segments)


def test_a_dense_bag_keeps_its_straight_path_at_its_length(tmp_path):
    # 100 scans of the simulator's UTM-30LX (1081 beams, 1.5 % noise) at 40 Hz along a straight
    # 9.9 m path: the log shows dense data, so the defaults are chosen, not the recorded-log
    # preset (which shrank this path to 8.77 m). Length within 0.5 % and heading within 0.2 deg,
    # the issue's figures; the matches' own error over 100 steps is well inside both.
    world, laser, rng = corridor(), LaserRangeFinder(), np.random.default_rng(0)
    truth = [Pose2(0.1 * k, 1.5, 0.0) for k in range(100)]
    write_bag(tmp_path / "bag", [laser.scan(world, p, rng, stamp=100.0 + k / 40) for k, p in enumerate(truth)])
    result = CliRunner().invoke(app, ["slam", str(tmp_path / "bag"), "--out", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    assert "preset    defaults (0.25 deg beams, 0.025 s between scans (medians): dense, the defaults)" in result.output
    poses = np.loadtxt(tmp_path / "out" / "trajectory.tum")
    length = math.hypot(poses[-1, 1] - poses[0, 1], poses[-1, 2] - poses[0, 2])
    assert length == pytest.approx(9.9, rel=0.005)
    heading_deg = math.degrees(2 * math.atan2(poses[-1, 6], poses[-1, 7]))
    assert abs(heading_deg) < 0.2
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["preset"] == "defaults" and summary["matched"] == 100


def test_key_framed_logs_get_the_recorded_log_preset(tmp_path, shared_data):
    from rotornav.io.logs import open_log
    from rotornav.replay import preset_for

    for name in ("intel", "aces", "mit-csail"):
        chosen, why = preset_for(open_log(shared_data / "slam" / f"{name}-corrected.log.gz"))
        assert chosen == "recorded-log", (name, why)
        assert "sparse" in why
