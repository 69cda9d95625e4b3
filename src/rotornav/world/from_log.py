"""A building from a recorded log: the walls its scans hit, drawn at its reference poses."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from rotornav.geometry import Pose2
from rotornav.sensors.laser import LaserScan
from rotornav.world.contours import straight_walls
from rotornav.world.raster import free_raster
from rotornav.world.world import World


def hit_counts(scans: Sequence[LaserScan], poses: Sequence[Pose2], cell_m: float, margin_m: float = 1.0):
    """The returns of ``scans`` taken at ``poses`` (the sensor's, global frame), counted per
    square cell of ``cell_m``: (counts with row 0 at the lowest y, x0, y0 of its corner)."""
    xs, ys = [], []
    for scan, pose in zip(scans, poses):
        ok = scan.valid
        a = pose.psi + scan.angles[ok]
        r = scan.ranges[ok]
        xs.append(pose.x + r * np.cos(a))
        ys.append(pose.y + r * np.sin(a))
    x = np.concatenate(xs) if xs else np.zeros(0)
    y = np.concatenate(ys) if ys else np.zeros(0)
    if x.size == 0:
        raise ValueError("the log's scans hold no valid return to draw walls from")
    x0 = math.floor((min(x.min(), min(p.x for p in poses)) - margin_m) / cell_m) * cell_m
    y0 = math.floor((min(y.min(), min(p.y for p in poses)) - margin_m) / cell_m) * cell_m
    cols = int(math.ceil((max(x.max(), max(p.x for p in poses)) + margin_m - x0) / cell_m))
    rows = int(math.ceil((max(y.max(), max(p.y for p in poses)) + margin_m - y0) / cell_m))
    if rows * cols > 200_000_000:
        raise ValueError(f"the log spans {cols * cell_m:.0f} x {rows * cell_m:.0f} m: too large a map at {cell_m} m cells")
    ix = np.clip(((x - x0) / cell_m).astype(np.int64), 0, cols - 1)
    iy = np.clip(((y - y0) / cell_m).astype(np.int64), 0, rows - 1)
    counts = np.bincount(iy * cols + ix, minlength=rows * cols).reshape(rows, cols)
    return counts, x0, y0


def world_from_log(scans: Sequence[LaserScan], poses: Sequence[Pose2], radius_m: float, cell_m: float | None = None,
                   min_hits: int | None = None, name: str = "log", straighten_px: float | None = None) -> World:
    """The walls a log's scans hit at its reference poses: cells of ``cell_m`` hit at least
    ``min_hits`` times are wall (fewer: people walking by, noise), outlined as segments and the
    outlines simplified to within ``straighten_px`` cells (as a map file's, contours.straight_walls).
    Start: the first reference pose free for a disc of ``radius_m``, heading as logged; goal:
    the reference pose farthest from it along the disc's free space (4-connected steps).
    Raises ValueError without poses, or when no two of them are connected for the disc. The
    defaults are WorldSettings' log_cell_m, log_min_hits and map_straighten_px."""
    from rotornav.config import WorldSettings

    defaults = WorldSettings()
    cell_m = defaults.log_cell_m if cell_m is None else cell_m
    min_hits = defaults.log_min_hits if min_hits is None else min_hits
    straighten_px = defaults.map_straighten_px if straighten_px is None else straighten_px
    if len(poses) == 0 or len(poses) != len(scans):
        raise ValueError(f"a world from a log needs one reference pose per scan ({len(scans)} scans, {len(poses)} poses)")
    if not (cell_m > 0) or min_hits < 1:
        raise ValueError(f"cell_m must be positive and min_hits at least 1, got {cell_m} and {min_hits}")
    counts, x0, y0 = hit_counts(scans, poses, cell_m)
    world = World(straight_walls(counts >= min_hits, cell_m, x0, y0, tol_px=straighten_px), name=name)
    px, py = np.array([p.x for p in poses]), np.array([p.y for p in poses])
    free = world.disc_free(px, py, radius_m)
    if not free.any():
        raise ValueError(f"no reference pose of the log is free for a disc of radius {radius_m} m")
    first = int(np.argmax(free))
    raster = free_raster(world, radius_m)
    steps = raster.steps_from(px[first], py[first])
    r = np.floor((py - raster.y0) / raster.cell_m).astype(np.int64)
    c = np.floor((px - raster.x0) / raster.cell_m).astype(np.int64)
    inside = (r >= 0) & (r < steps.shape[0]) & (c >= 0) & (c < steps.shape[1])
    reach = np.full(len(poses), -1)
    reach[inside] = steps[r[inside], c[inside]]
    reach[~free] = -1
    last = int(np.argmax(reach))
    if reach[last] <= 0:
        raise ValueError(f"no two reference poses of the log are connected for a disc of radius {radius_m} m")
    start = Pose2(float(px[first]), float(py[first]), poses[first].psi)
    return world.with_endpoints(start, (float(px[last]), float(py[last])))


__all__ = ["hit_counts", "world_from_log"]
