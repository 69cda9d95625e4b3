"""A run's ROS 2 bag, read back with rosbags (a reader we did not write): every topic there,
at the rates the README states, with the stamps and frames a ROS tool expects, and holding
what the flight did (checked against the simulator's truth and the mission's own record)."""

from __future__ import annotations

import math
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import pytest

from rotornav.config import Settings
from rotornav.mission import fly_mission

pytest.importorskip("rosbags", reason="the 'bags' extra (rosbags) is not installed")
from rosbags.highlevel import AnyReader  # noqa: E402

from rotornav.io.bags import write_run_bag  # noqa: E402
from rotornav.io.run_bag import flight_bag  # noqa: E402
from test_mission import two_rooms  # noqa: E402  (its two rooms joined by a door: one world for both)


def _read(folder: Path) -> dict[str, list]:
    """Every message of the bag by topic, as (receive time ns, message)."""
    out = defaultdict(list)
    with AnyReader([folder]) as reader:
        assert {c.msgtype for c in reader.connections} >= {"sensor_msgs/msg/LaserScan", "tf2_msgs/msg/TFMessage"}
        for conn, t_ns, raw in reader.messages():
            out[conn.topic].append((t_ns, reader.deserialize(raw, conn.msgtype)))
    return out


def _stamp(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


@pytest.fixture(scope="module")
def flight_and_bag(tmp_path_factory):
    settings = Settings()
    world = two_rooms()
    result = fly_mission(world, world.start, world.goal, settings, seed=0, keep_scans=True)
    folder = tmp_path_factory.mktemp("bag") / "flight_bag"
    write_run_bag(folder, flight_bag(result, settings.planner.obstacle_hits, settings.mission.altitude_m))
    return world, settings, result, folder, _read(folder)


def test_the_bag_is_mcap_and_holds_every_topic(flight_and_bag):
    _, _, _, folder, topics = flight_and_bag
    assert [p.suffix for p in folder.iterdir() if p.name != "metadata.yaml"] == [".mcap"]
    assert set(topics) == {"/scan", "/tf", "/tf_static", "/map", "/plan", "/field_path", "/estimated_path",
                           "/true_path", "/cmd_vel"}
    # The receive times run forward, as ros2 bag play sends them.
    with AnyReader([folder]) as reader:
        times = [t for _, t, _ in reader.messages()]
    assert times == sorted(times)


def test_rates_and_stamps_are_the_flights(flight_and_bag):
    _, settings, result, _, topics = flight_and_bag
    T, m = result.telemetry, settings.mission
    flight_s = result.flight_time_s
    # /scan: one per SLAM update (5 Hz), stamped at its update, frame laser; header stamp = receive time.
    scans = topics["/scan"]
    assert len(scans) == len(result.slam_t) - 1 == round(flight_s * m.slam_rate_hz)
    np.testing.assert_allclose([_stamp(s) for _, s in scans], result.slam_t[1:], atol=1e-9)
    assert all(s.header.frame_id == "laser" and t == round(_stamp(s) * 1e9) for t, s in scans)
    # /tf: the estimate and the truth at each 10 Hz telemetry row; /cmd_vel at 10 Hz too.
    tf = Counter((msg.transforms[0].header.frame_id, msg.transforms[0].child_frame_id) for _, msg in topics["/tf"])
    assert tf == {("odom", "base_link"): len(T["t"]), ("map", "base_link_true"): len(T["t"])}
    assert len(T["t"]) == round(flight_s / settings.control.step_s) and len(topics["/cmd_vel"]) == len(T["t"])
    static = {(tr.header.frame_id, tr.child_frame_id) for _, msg in topics["/tf_static"] for tr in msg.transforms}
    assert static == {("map", "odom"), ("base_link", "laser")}
    # /map and the paths: one each per planning cycle (at least the planner's 1 Hz over the flight).
    cycles = len(result.snapshots)
    assert cycles >= flight_s * m.planner_rate_hz
    for topic in ("/map", "/plan", "/field_path", "/estimated_path", "/true_path"):
        assert len(topics[topic]) == cycles, topic
        assert all(msg.header.frame_id == "map" for _, msg in topics[topic])


def test_the_transforms_are_the_estimate_and_the_truth(flight_and_bag):
    _, _, result, _, topics = flight_and_bag
    T = result.telemetry
    truth = [msg.transforms[0] for _, msg in topics["/tf"] if msg.transforms[0].child_frame_id == "base_link_true"]
    xyz = np.array([(tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z) for tr in truth])
    np.testing.assert_allclose(xyz, np.column_stack((T["x"], T["y"], T["z"])), atol=1e-12)
    q = truth[len(truth) // 2].transform.rotation
    assert (q.x, q.y) == (0.0, 0.0)  # a rotation about z alone
    yaw = 2 * math.atan2(q.z, q.w)
    assert math.remainder(yaw - T["psi"][len(truth) // 2], 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


def test_the_maps_walls_lie_on_the_true_walls(flight_and_bag):
    world, settings, _, _, topics = flight_and_bag
    _, grid = topics["/map"][-1]
    cells = np.asarray(grid.data).reshape(grid.info.height, grid.info.width)
    assert set(np.unique(cells)) <= {-1, 100}  # the paper's grid counts hits: occupied or unknown
    rows, cols = np.nonzero(cells == 100)
    assert len(rows) > 100
    r = grid.info.resolution
    x = grid.info.origin.position.x + (cols + 0.5) * r
    y = grid.info.origin.position.y + (rows + 0.5) * r
    d = world.nearest_distance(x, y)
    # The laser's 1.5 % range noise is 1.5 to 12 cm over these rooms' 1 to 8 m ranges: the typical
    # occupied cell within a cell of a true wall, nearly all within the noise at the longest range.
    assert np.median(d) <= r and np.percentile(d, 95) <= 0.15, (np.median(d), np.percentile(d, 95))
    # And it is the map the mission planned on then (the snapshot, thresholded at obstacle_hits).
    snap = flight_and_bag[2].snapshots[-1]
    np.testing.assert_array_equal(cells == 100, snap.counts >= settings.planner.obstacle_hits)


def test_commands_and_paths_are_the_plans(flight_and_bag):
    _, _, result, _, topics = flight_and_bag
    T = result.telemetry
    speeds = np.array([math.hypot(msg.linear.x, msg.linear.y) for _, msg in topics["/cmd_vel"]])
    # The body-frame command has the reference's speed, the map frame's.
    np.testing.assert_allclose(speeds, np.hypot(T["vx_ref"], T["vy_ref"]), atol=1e-9)
    assert speeds.max() > 0.3  # it flew
    _, last = topics["/true_path"][-1]
    end = last.poses[-1].pose.position
    assert (end.x, end.y) == pytest.approx((T["x"][-1], T["y"][-1]), abs=1e-9)
    assert end.z == pytest.approx(1.0)  # drawn at the flight's altitude
    _, plan = topics["/plan"][0]
    assert len(plan.poses) >= 2  # the first plan's A* cells, start to goal


def test_keeping_the_scans_changes_nothing_of_the_flight(flight_and_bag):
    world, settings, kept, _, _ = flight_and_bag
    plain = fly_mission(world, world.start, world.goal, settings, seed=0)
    assert plain.scans == [] and len(kept.scans) == len(kept.slam_t) - 1
    for name, column in plain.telemetry.items():
        np.testing.assert_array_equal(column, kept.telemetry[name], err_msg=name)
