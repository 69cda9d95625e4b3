"""Replaying a log: the settings chosen from what the log shows, and a dense bag's path kept
at its true length."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from rotornav import LaserRangeFinder, Pose2
from rotornav.cli import app
from rotornav.io.bags import RunBag, write_run_bag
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
    write_run_bag(tmp_path / "bag", RunBag([laser.scan(world, p, rng, stamp=100.0 + k / 40) for k, p in enumerate(truth)]))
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


def test_slam_bag_holds_the_scans_the_estimate_and_the_map(tmp_path):
    # `rotornav slam --bag` on a simulated bag along a known path, read back with rosbags: a
    # scan and a transform per scan at the log's stamps, the estimate within 5 cm of the truth
    # over 5.9 m (the dense-bag test's 0.5 % of length), and one trinary map whose walls are the corridor's.
    from rosbags.highlevel import AnyReader

    world, laser, rng = corridor(), LaserRangeFinder(), np.random.default_rng(1)
    truth = [Pose2(0.1 * k, 1.5, 0.0) for k in range(60)]
    write_run_bag(tmp_path / "in", RunBag([laser.scan(world, p, rng, stamp=100.0 + k / 40) for k, p in enumerate(truth)]))
    result = CliRunner().invoke(app, ["slam", str(tmp_path / "in"), "--submaps", "20", "--bag", "--out", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    topics: dict[str, list] = {}
    with AnyReader([tmp_path / "out" / "slam_bag"]) as reader:
        for conn, _, raw in reader.messages():
            topics.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
    assert set(topics) == {"/scan", "/tf", "/tf_static", "/map", "/estimated_path"}
    assert len(topics["/scan"]) == len(topics["/tf"]) == 60 and len(topics["/map"]) == 1
    stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in topics["/scan"]]
    np.testing.assert_allclose(stamps, 100.0 + np.arange(60) / 40, atol=1e-6)
    xy = np.array([(m.transforms[0].transform.translation.x, m.transforms[0].transform.translation.y) for m in topics["/tf"]])
    # A log's SLAM starts at its origin: the estimate in the first pose's frame (the truth heads along x).
    assert np.abs(xy - xy[0] - [(p.x - truth[0].x, p.y - truth[0].y) for p in truth]).max() < 0.05
    grid = topics["/map"][0]
    cells = np.asarray(grid.data).reshape(grid.info.height, grid.info.width)
    assert {0, 100} <= set(np.unique(cells).tolist()) <= {-1, 0, 100}  # global SLAM keeps the scans: free space known
    rows, cols = np.nonzero(cells == 100)
    r = grid.info.resolution
    # The map is in the first pose's frame: moved by it, its occupied cells lie on the corridor's
    # walls and posts (the typical one within the 1.5 % range noise at the corridor's 1.5 m half-width).
    x0, y0 = grid.info.origin.position.x + truth[0].x, grid.info.origin.position.y + truth[0].y
    d = world.nearest_distance(x0 + (cols + 0.5) * r, y0 + (rows + 0.5) * r)
    assert np.median(d) <= 0.03, np.median(d)
