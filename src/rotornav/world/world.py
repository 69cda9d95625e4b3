"""The true building: walls as 2D line segments, indexed in C++ for ray and disc queries."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from rotornav import _core
from rotornav.geometry import Pose2


class Door(NamedTuple):
    """A door of a generated building: the middle of its opening (global frame, m), its clear
    width (m), and whether it lies along y (in a wall of constant x)."""

    x: float
    y: float
    width_m: float
    along_y: bool

    def passable(self, radius_m: float, margin_m: float = 0.0) -> bool:
        """True when a disc of ``radius_m`` with ``margin_m`` on either side fits through."""
        return self.width_m >= 2.0 * (radius_m + margin_m)


@dataclass(frozen=True, eq=False)
class World:
    """Walls as segments (N x 4 array of x0, y0, x1, y1 in m, global frame), with an
    optional default start pose and goal point for the vehicle, and the doors a generator
    drew (none for a world from a file)."""

    segments: np.ndarray
    start: Pose2 | None = None
    goal: tuple[float, float] | None = None
    name: str = "world"
    doors: tuple[Door, ...] = ()
    _index: _core.SegmentIndex = field(init=False, repr=False)

    def __post_init__(self) -> None:
        segs = np.array(self.segments, dtype=np.float64, copy=True)
        if segs.size == 0:
            segs = segs.reshape(0, 4)
        if segs.ndim != 2 or segs.shape[1] != 4:
            raise ValueError(f"World segments must be an (N, 4) array of x0, y0, x1, y1; got shape {segs.shape}")
        if not np.all(np.isfinite(segs)):
            bad = int(np.argwhere(~np.isfinite(segs))[0, 0])
            raise ValueError(f"World segment {bad} has a non-finite coordinate: {segs[bad].tolist()}")
        segs.setflags(write=False)
        object.__setattr__(self, "segments", segs)
        if self.goal is not None:
            gx, gy = (float(v) for v in self.goal)
            object.__setattr__(self, "goal", (gx, gy))
        object.__setattr__(self, "_index", _core.SegmentIndex(segs, 0.0))

    @classmethod
    def from_segments(cls, segments, start: Pose2 | None = None, goal=None, name: str = "segments") -> World:
        """A world from an (N, 4) array-like of wall segments x0, y0, x1, y1 in m."""
        return cls(np.asarray(segments, dtype=np.float64), start, goal, name)

    def __reduce__(self):
        # The C++ index is rebuilt on unpickling, so worlds can be sent to worker processes.
        return (World, (self.segments, self.start, self.goal, self.name, self.doors))

    def __len__(self) -> int:
        return len(self.segments)

    def with_endpoints(self, start: Pose2 | None, goal) -> World:
        """The same walls with another start pose and goal."""
        return World(self.segments, start, goal, self.name, self.doors)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the walls, m; the start and goal are included."""
        xs = [*self.segments[:, 0], *self.segments[:, 2]]
        ys = [*self.segments[:, 1], *self.segments[:, 3]]
        if self.start is not None:
            xs.append(self.start.x)
            ys.append(self.start.y)
        if self.goal is not None:
            xs.append(self.goal[0])
            ys.append(self.goal[1])
        if not xs:
            return (0.0, 0.0, 0.0, 0.0)
        return (float(min(xs)), float(min(ys)), float(max(xs)), float(max(ys)))

    def cast(self, x: float, y: float, angles_rad: np.ndarray, max_range_m: float) -> np.ndarray:
        """Exact distance from (x, y) to the first wall along each global angle, m;
        +inf where no wall lies within ``max_range_m``."""
        angles = np.ascontiguousarray(angles_rad, dtype=np.float64).ravel()
        return self._index.cast(float(x), float(y), angles, float(max_range_m))

    def nearest_distance(self, xs, ys, limit_m: float = math.inf) -> np.ndarray:
        """Distance from each point to the nearest wall, m; +inf where it is ``limit_m`` or more."""
        xs = np.ascontiguousarray(xs, dtype=np.float64).ravel()
        ys = np.ascontiguousarray(ys, dtype=np.float64).ravel()
        return self._index.nearest_distance(xs, ys, float(limit_m))

    def disc_free(self, xs, ys, radius_m: float):
        """True where a disc of ``radius_m`` centred at the point touches no wall.
        Scalars give a bool, arrays a bool array."""
        scalar = np.ndim(xs) == 0 and np.ndim(ys) == 0
        xa = np.ascontiguousarray(xs, dtype=np.float64).ravel()
        ya = np.ascontiguousarray(ys, dtype=np.float64).ravel()
        free = self._index.disc_free(xa, ya, float(radius_m))
        return bool(free[0]) if scalar else free.reshape(np.shape(xs))
