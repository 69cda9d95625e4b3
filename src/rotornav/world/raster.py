"""Free space of a world for a disc-shaped vehicle, as a raster: connectivity and routes."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotornav import _core
from rotornav.geometry import GridFrame, Pose2
from rotornav.world.world import World


@dataclass(frozen=True)
class FreeRaster(GridFrame):
    """Cells whose centre a disc can occupy: ``free[row, col]``, placed by its GridFrame."""

    free: np.ndarray = None

    def steps_from(self, x: float, y: float) -> np.ndarray:
        """4-connected breadth-first steps from the cell of (x, y); -1 where unreachable."""
        r, c = self.cell_of(x, y)
        return _core.bfs_steps(np.ascontiguousarray(~self.free, dtype=np.uint8), r, c, False)


def free_raster(world: World, radius_m: float, cell_m: float = 0.1, margin_m: float = 0.0) -> FreeRaster:
    """Rasterises the free space of ``world`` for a disc of ``radius_m``.

    A cell is free when a disc of ``radius_m + cell_m / 2`` around its centre touches no
    wall; the half cell of extra clearance makes the straight step between two free
    neighbours free for the true disc, so connectivity on the raster implies a real path.
    """
    frame, rows, cols = GridFrame.covering(world.bounds, cell_m, margin_m)
    if rows * cols > 50_000_000:
        raise ValueError(f"a {rows} x {cols} raster is too large; use a larger cell than {cell_m} m")
    cx, cy = frame.center(np.arange(rows), np.arange(cols))
    gx, gy = np.meshgrid(cx, cy)
    free = world.disc_free(gx.ravel(), gy.ravel(), radius_m + cell_m / 2).reshape(rows, cols)
    return FreeRaster(frame.x0, frame.y0, cell_m, free)


def connected(world: World, a: tuple[float, float], b: tuple[float, float], radius_m: float, cell_m: float = 0.1) -> bool:
    """True when a disc of ``radius_m`` can travel from point a to point b (both free)."""
    if not (world.disc_free(a[0], a[1], radius_m) and world.disc_free(b[0], b[1], radius_m)):
        return False
    raster = free_raster(world, radius_m, cell_m)
    steps = raster.steps_from(*a)
    r, c = raster.cell_of(*b)
    inside = 0 <= r < steps.shape[0] and 0 <= c < steps.shape[1]
    return bool(inside and steps[r, c] >= 0)


def route(world: World, a: tuple[float, float], b: tuple[float, float], radius_m: float, cell_m: float = 0.1) -> np.ndarray:
    """A shortest 4-connected raster route for the disc from a to b, as cell centres (K x 2, m),
    from a's cell to b's. Raises ValueError when b cannot be reached."""
    raster = free_raster(world, radius_m, cell_m)
    steps = raster.steps_from(*b)
    r, c = raster.cell_of(*a)
    if not (0 <= r < steps.shape[0] and 0 <= c < steps.shape[1]) or steps[r, c] < 0:
        raise ValueError(f"no route for a disc of radius {radius_m} m from {a} to {b}")
    cells = [(r, c)]
    while steps[r, c] > 0:
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            rr, cc = r + dr, c + dc
            if 0 <= rr < steps.shape[0] and 0 <= cc < steps.shape[1] and steps[rr, cc] == steps[r, c] - 1:
                r, c = rr, cc
                break
        cells.append((r, c))
    rows, cols = np.array(cells).T
    return np.column_stack(raster.center(rows, cols))


def default_endpoints(world: World, radius_m: float, cell_m: float = 0.1) -> tuple[Pose2, tuple[float, float]]:
    """Two far-apart points of the largest free region: a start pose heading towards the
    goal, and the goal. Used for maps that name no start or goal."""
    raster = free_raster(world, radius_m, cell_m)
    if not raster.free.any():
        raise ValueError(f"world '{world.name}' has no free space for a disc of radius {radius_m} m")
    blocked = np.ascontiguousarray(~raster.free, dtype=np.uint8)
    labels, count = _core.label_regions(blocked)
    largest = int(np.argmax(np.bincount(labels[labels >= 0], minlength=count)))
    seed = np.argwhere(labels == largest)[0]
    steps = _core.bfs_steps(blocked, int(seed[0]), int(seed[1]), False)
    # Double sweep: the farthest cell from any cell, then the farthest from that one.
    far = np.unravel_index(np.argmax(steps), steps.shape)
    steps = _core.bfs_steps(blocked, int(far[0]), int(far[1]), False)
    other = np.unravel_index(np.argmax(steps), steps.shape)
    sx, sy = (float(v) for v in raster.center(*far))
    gx, gy = (float(v) for v in raster.center(*other))
    return Pose2(sx, sy, math.atan2(gy - sy, gx - sx)), (gx, gy)
