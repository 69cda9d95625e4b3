"""A flight or a SLAM run as the ROS 2 messages RViz and Foxglove play (a RunBag, for
io.bags.write_run_bag): the bags rotornav writes out.

Frames: ``map`` is the rotornav world frame; ``map -> odom`` is the identity (the onboard
estimate is already in the map frame), ``odom -> base_link`` is the onboard estimate, and
the truth is its own frame, ``map -> base_link_true`` (a log's reference: ``base_link_reference``).
``base_link -> laser`` is the identity: the laser sits at the vehicle's centre.
"""

from __future__ import annotations

import numpy as np

from rotornav.geometry import Pose2
from rotornav.io.bags import RunBag, TimedGrid, TimedPath, TimedPoses
from rotornav.io.map_server import grid_trinary
from rotornav.sensors.laser import LaserScan

STATIC_FRAMES: list[tuple[str, str]] = [("map", "odom"), ("base_link", "laser")]
PATH_SPACING_M = 0.05  # the estimate's path thinned to points this far apart: a long flight's paths stay small


def flight_bag(result, obstacle_hits: int, altitude_m: float) -> RunBag:
    """A flight (a rotornav.recorder.MissionResult) kept with ``keep_scans``: /scan at the SLAM rate; /tf at the telemetry's 10 Hz;
    at each planning cycle /map (cells hit ``obstacle_hits`` times occupied, the rest unknown:
    the paper's grid counts hits only), /plan (the A* cells), /field_path (the local
    planner's path), /estimated_path and /true_path (flown so far); /cmd_vel, the reference
    velocity in base_link with its yaw rate, at 10 Hz."""
    T = result.telemetry
    t = T["t"]
    bag = RunBag(scans=list(result.scans), static=list(STATIC_FRAMES))
    bag.poses = [TimedPoses("odom", "base_link", t, np.column_stack((T["x_est"], T["y_est"], T["z_est"])), T["psi_est"]),
                 TimedPoses("map", "base_link_true", t, np.column_stack((T["x"], T["y"], T["z"])), T["psi"])]
    # Each snapshot's tracks are the start of the last one's: thin that once, cut it per snapshot.
    longest = max(result.snapshots, key=lambda snap: len(snap.true_xy), default=None)
    keep = {name: _spaced(getattr(longest, name)) if longest else np.zeros(0, int) for name in ("true_xy", "estimated_xy")}
    for snap in result.snapshots:
        occupancy = np.where(snap.counts >= obstacle_hits, 100, -1).astype(np.int8)
        bag.grids.append(TimedGrid(snap.time_s, occupancy, (snap.x0, snap.y0), snap.cell_m))
        tracks = {name: _cut(getattr(snap, name), keep[name]) for name in keep}
        for topic, xy in (("/plan", snap.waypoints), ("/field_path", snap.field_xy),
                          ("/estimated_path", tracks["estimated_xy"]), ("/true_path", tracks["true_xy"])):
            xy = np.asarray(xy, dtype=float).reshape(-1, 2)
            bag.paths.append(TimedPath(topic, snap.time_s, xy, _headings(xy), altitude_m))
    if len(t):
        psi = np.unwrap(T["psi_ref"])
        c, s = np.cos(T["psi_est"]), np.sin(T["psi_est"])
        vx, vy = c * T["vx_ref"] + s * T["vy_ref"], -s * T["vx_ref"] + c * T["vy_ref"]  # map -> base_link
        rate = np.gradient(psi, t) if len(t) > 1 else np.zeros(1)
        bag.twist_t_s, bag.twist = t, np.column_stack((vx, vy, T["vz_ref"], rate))
    return bag


def slam_bag(scans: list[LaserScan], stamps, estimated: list[Pose2], references: list[Pose2] | None,
             whole_map, free_of=None, resolution_m: float | None = None) -> RunBag:
    """A SLAM run on a log: /scan and /tf (``odom -> base_link`` the estimate, the reference
    as ``map -> base_link_reference``) at each scan; at the end, /map (the whole map,
    trinary where the free space is known) and /estimated_path (and /reference_path)."""
    t = np.asarray(stamps, dtype=float)
    end = float(t[-1]) if len(t) else 0.0
    scans = [LaserScan(s.ranges, s.angle_min, s.angle_increment, s.range_min, s.range_max, float(k)) for s, k in zip(scans, t)]
    bag = RunBag(scans=scans, static=list(STATIC_FRAMES))
    tracks = [("odom", "base_link", "/estimated_path", estimated)]
    if references is not None:
        tracks.append(("map", "base_link_reference", "/reference_path", references))
    for parent, child, topic, trajectory in tracks:
        xy = np.array([(p.x, p.y) for p in trajectory]).reshape(-1, 2)
        psi = np.array([p.psi for p in trajectory])
        bag.poses.append(TimedPoses(parent, child, t, np.column_stack((xy, np.zeros(len(xy)))), psi))
        bag.paths.append(TimedPath(topic, end, xy, psi))
    coarse, known = grid_trinary(whole_map, resolution_m, None, free_of)
    occupancy = np.where(coarse.blocked, 100, np.where(known, 0, -1)).astype(np.int8)
    bag.grids.append(TimedGrid(end, occupancy, (coarse.x0, coarse.y0), coarse.cell_m))
    return bag


def _spaced(xy) -> np.ndarray:
    """Indices of the points of a path at least PATH_SPACING_M apart along it (the first kept)."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(xy) == 0:
        return np.zeros(0, dtype=int)
    along = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))))
    return np.unique(np.searchsorted(along, np.arange(0.0, along[-1] + PATH_SPACING_M, PATH_SPACING_M)).clip(0, len(xy) - 1))


def _cut(xy, keep: np.ndarray) -> np.ndarray:
    """The kept points of a path's first len(xy) points, and its last point."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(xy) == 0:
        return xy
    return xy[np.append(keep[keep < len(xy) - 1], len(xy) - 1)]


def _headings(xy: np.ndarray) -> np.ndarray:
    """The heading of each point of a path: along the segment that leaves it (the last: the one that reaches it)."""
    if len(xy) < 2:
        return np.zeros(len(xy))
    d = np.diff(xy, axis=0)
    psi = np.arctan2(d[:, 1], d[:, 0])
    return np.append(psi, psi[-1])


__all__ = ["STATIC_FRAMES", "flight_bag", "slam_bag"]
