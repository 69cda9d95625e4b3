"""The paper's occupancy grid: hit counts per cell, growing with the explored space."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotornav import _core
from rotornav.config import GridSettings
from rotornav.geometry import GridFrame, Pose2
from rotornav.sensors.laser import LaserScan


@dataclass(frozen=True)
class CoarseGrid(GridFrame):
    """Blocked / free cells for A*: ``blocked[row, col]``, placed by its GridFrame."""

    blocked: np.ndarray = None


class OccupancyGrid:
    """Square cells of ``cell_m`` holding laser hit counts (saturating at 65535).

    The grid is aligned to the global origin: cell (ix, iy) covers
    [ix * cell_m, (ix + 1) * cell_m) in x, likewise in y. It has no fixed extent: storage
    is added as hits arrive in unseen space. A cell is an obstacle once its count reaches
    ``hit_threshold``.
    """

    def __init__(self, settings: GridSettings | None = None, **fields) -> None:
        if settings is not None and fields:
            raise TypeError("pass either a GridSettings or its fields, not both")
        self.settings = settings if settings is not None else GridSettings(**fields)
        self._grid = _core.HitGrid(self.settings.cell_m)
        s = self.settings
        # The believed range noise: taken out of surface neighbourhoods, kept clear of free space.
        noise_m, noise_rel = s.range_noise_m, s.range_noise_rel
        if s.free_ratio > 0:
            self._grid.set_free_space(s.free_ratio, s.free_margin_m + s.free_margin_sigmas * noise_m,
                                      s.free_margin_sigmas * noise_rel, math.radians(s.free_min_incidence_deg))
        if s.sided_hits:
            self._grid.set_sides(noise_m, noise_rel, s.surface_window_m)
        if s.join_points > 0:
            self._grid.set_join(s.join_points, s.join_max_step_rel, s.join_max_step_m)
        self._surfaces = None
        if s.surface_block_m > 0:
            self._surfaces = _core.SurfaceMap(s.surface_block_m, noise_m, noise_rel, s.surface_window_m,
                                              s.sided_hits)

    @property
    def cell_m(self) -> float:
        return self.settings.cell_m

    @property
    def hit_threshold(self) -> int:
        return self.settings.hit_threshold

    def _threshold(self, threshold: int | None) -> int:
        t = self.settings.hit_threshold if threshold is None else int(threshold)
        if not 1 <= t <= 65535:
            raise ValueError(f"hit threshold must lie in 1..65535, got {t}")
        return t

    def integrate(self, scan: LaserScan, pose: Pose2) -> int:
        """Adds one hit at the end point of each valid beam of ``scan`` taken at ``pose``
        (global frame), and with ``join_points`` the hits that join consecutive returns of
        one surface. Returns the number of hits added."""
        if self._surfaces is not None:
            self._surfaces.integrate(pose.x, pose.y, pose.psi, scan.angle_min, scan.angle_increment,
                                     scan.ranges, scan.range_min, scan.range_max)
        return self._grid.integrate(
            pose.x, pose.y, pose.psi, scan.angle_min, scan.angle_increment,
            scan.ranges, scan.range_min, scan.range_max,
        )

    def surface_fit(self, x: float, y: float, radius_m: float) -> tuple[float, float, float, float, float, float]:
        """The straight surface the map holds around (x, y) (global frame, m), from the
        surface evidence (``surface_block_m`` > 0): the mean (x, y) of the hits in a square
        about 2 ``radius_m`` wide, the unit normal (nx, ny; either sign), the hits, and the
        ratio of the noise-free scatter across to that along (0 for a straight surface); on a
        grid with ``sided_hits``, both sides' hits."""
        if self._surfaces is None:
            raise ValueError("this grid keeps no surface evidence: set grid.surface_block_m > 0")
        if not radius_m > 0:
            raise ValueError(f"radius_m must be positive, got {radius_m}")
        return self._surfaces.fit(float(x), float(y), float(radius_m))

    def virtual_scan(self, pose: Pose2, angles_rad, max_range_m: float, threshold: int | None = None,
                     window_m: float = 0.0, window_rel: float = 0.0, recentre: int = 0) -> np.ndarray:
        """Ranges from ``pose`` along ``angles_rad`` (sensor frame, relative to pose.psi) to
        the first cell whose count reaches the threshold: the distance along the ray to the
        foot of that cell's centre, m; +inf where none lies within ``max_range_m``. With a
        depth window (``window_m`` + ``window_rel`` x range > 0), the hit-weighted middle of
        the cells within it, as the scan matcher casts; ``recentre`` > 0 then centres the
        window on that middle and takes it again, this many times (a mean shift)."""
        if recentre < 0:
            raise ValueError(f"recentre must be 0 or more, got {recentre}")
        angles = pose.psi + np.ascontiguousarray(angles_rad, dtype=np.float64).ravel()
        return self._grid.virtual_scan(pose.x, pose.y, angles, float(max_range_m), self._threshold(threshold),
                                       float(window_m), float(window_rel), int(recentre))

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(ix, iy) of the cell holding point (x, y)."""
        return math.floor(x / self.cell_m), math.floor(y / self.cell_m)

    def hit_count(self, x: float, y: float) -> int:
        """Hits of the cell holding point (x, y) in m."""
        return self._grid.count(*self.cell_of(x, y))

    def add_hits(self, x: float, y: float, n: int = 1) -> None:
        """Adds ``n`` hits to the cell holding point (x, y)."""
        self._grid.add_hits(*self.cell_of(x, y), int(n))

    def merge(self, other: OccupancyGrid) -> None:
        """Adds every hit of ``other`` (a grid of the same cell size) to this one; not its
        surface evidence (the merged maps are for the map files, which hold hits alone)."""
        if other.cell_m != self.cell_m:
            raise ValueError(f"cannot merge a grid of {other.cell_m} m cells into one of {self.cell_m} m")
        if other.empty:
            return
        counts, x0, y0 = other.counts()
        ix0, iy0 = round(x0 / self.cell_m), round(y0 / self.cell_m)
        for row, col in zip(*np.nonzero(counts)):
            self._grid.add_hits(ix0 + int(col), iy0 + int(row), int(counts[row, col]))

    @property
    def empty(self) -> bool:
        return self._grid.empty

    @property
    def bounds(self) -> tuple[float, float, float, float] | None:
        """(xmin, ymin, xmax, ymax) in m of the cells hit so far; None before the first hit."""
        if self._grid.empty:
            return None
        ix0, iy0, ix1, iy1 = self._grid.cell_bounds
        c = self.cell_m
        return (ix0 * c, iy0 * c, (ix1 + 1) * c, (iy1 + 1) * c)

    def counts(self, bounds: tuple[float, float, float, float] | None = None) -> tuple[np.ndarray, float, float]:
        """Hit counts over ``bounds`` (default: every cell hit), as (counts, x0, y0):
        ``counts[row, col]`` (uint16, row 0 at the lowest y) of the cell whose lower-left
        corner is (x0 + col * cell_m, y0 + row * cell_m)."""
        ix0, iy0, nx, ny = self._window(bounds, 1)
        return self._grid.window(ix0, iy0, nx, ny), ix0 * self.cell_m, iy0 * self.cell_m

    def pooled_counts(self, cell_m: float) -> tuple[np.ndarray, float, float, float]:
        """Hit counts of every cell hit, max-pooled to cells of about ``cell_m`` (a whole
        multiple of the grid's, so thin walls stay whole), as (counts, x0, y0, pooled cell)."""
        f = max(1, round(cell_m / self.cell_m))
        ix0, iy0, nx, ny = self._window(None, f)
        return self._grid.window(ix0, iy0, nx, ny, f), ix0 * f * self.cell_m, iy0 * f * self.cell_m, f * self.cell_m

    def _window(self, bounds, factor: int) -> tuple[int, int, int, int]:
        """Window (first index, count) in cells of ``factor`` x the grid's, covering bounds."""
        if bounds is None:
            bounds = self.bounds or (0.0, 0.0, self.cell_m, self.cell_m)
        xmin, ymin, xmax, ymax = bounds
        if not (xmax > xmin and ymax > ymin):
            raise ValueError(f"bounds must have xmax > xmin and ymax > ymin, got {bounds}")
        size = self.cell_m * factor
        # A small tolerance keeps bounds that sit on a cell edge from adding a cell.
        i0, j0 = math.floor(xmin / size + 1e-9), math.floor(ymin / size + 1e-9)
        i1, j1 = math.ceil(xmax / size - 1e-9), math.ceil(ymax / size - 1e-9)
        if (i1 - i0) * (j1 - j0) > 500_000_000:
            raise ValueError(f"window of {i1 - i0} x {j1 - j0} cells is too large")
        return i0, j0, max(1, i1 - i0), max(1, j1 - j0)

    def _factor(self, cell_m: float) -> int:
        factor = round(cell_m / self.cell_m)
        if factor < 1 or abs(factor * self.cell_m - cell_m) > 1e-6 * cell_m:
            raise ValueError(
                f"cell size {cell_m} m must be a whole multiple of the grid's {self.cell_m} m cells"
            )
        return factor

    def coarsen(self, cell_m: float, bounds=None, threshold: int | None = None, min_hits: int = 1,
                free_space: bool = False) -> CoarseGrid:
        """Blocked / free grid of ``cell_m`` cells (a whole multiple of the grid's) over
        ``bounds`` (default: every cell hit): a coarse cell is blocked when its fine cells
        at or over the threshold hold ``min_hits`` hits together (1: any such cell). Cells
        never hit count as free (plan optimistically). With ``free_space``, cells that the
        beams' crossings free (``free_ratio``) count as never hit."""
        factor = self._factor(cell_m)
        i0, j0, nx, ny = self._window(bounds, factor)
        if min_hits < 1:
            raise ValueError(f"min_hits must be at least 1, got {min_hits}")
        blocked = self._grid.coarsen(factor, self._threshold(threshold), i0, j0, nx, ny, int(min_hits), bool(free_space)).astype(bool)
        return CoarseGrid(i0 * factor * self.cell_m, j0 * factor * self.cell_m, factor * self.cell_m, blocked)


def crossed_cells(scans, poses, frame: GridFrame, shape: tuple[int, int], chunk: int = 2_000_000) -> np.ndarray:
    """Cells of the raster ``frame`` x ``shape`` (rows, cols) that a return's beam crossed on
    its way (the sensor's cell to a cell short of the hit): the free space a map_server map
    marks white. Beams with no return free nothing: they say not how far the space is empty.
    Sampled every half cell along each beam; ``scans`` and ``poses`` (the sensor's, global)
    pair up. Returns a bool array, row 0 at the lowest y."""
    rows, cols = shape
    free = np.zeros(rows * cols, dtype=bool)
    h = 0.5 * frame.cell_m
    starts, ends, lengths = [], [], []
    for scan, pose in zip(scans, poses):
        ok = scan.valid
        a, r = pose.psi + scan.angles[ok], scan.ranges[ok] - frame.cell_m  # stop a cell short: the hit is not free
        keep = r > 0
        a, r = a[keep], r[keep]
        starts.append(np.broadcast_to([pose.x, pose.y], (len(r), 2)))
        ends.append(np.stack((np.cos(a), np.sin(a)), axis=1))
        lengths.append(r)
    if not lengths:
        return free.reshape(rows, cols)
    o, d, r = np.concatenate(starts), np.concatenate(ends), np.concatenate(lengths)
    steps = np.ceil(r / h).astype(np.int64) + 1
    done = 0
    while done < len(r):  # beams in chunks of about ``chunk`` samples: memory stays bounded
        stop = done + max(1, int(np.searchsorted(np.cumsum(steps[done:]), chunk)))
        beam = np.repeat(np.arange(done, stop), steps[done:stop])
        first = np.repeat(np.cumsum(steps[done:stop]) - steps[done:stop], steps[done:stop])
        t = np.minimum((np.arange(len(beam)) - first) * h, r[beam])
        x, y = o[beam, 0] + t * d[beam, 0], o[beam, 1] + t * d[beam, 1]
        col, row = np.floor((x - frame.x0) / frame.cell_m).astype(np.int64), np.floor((y - frame.y0) / frame.cell_m).astype(np.int64)
        inside = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
        free[row[inside] * cols + col[inside]] = True
        done = stop
    return free.reshape(rows, cols)
