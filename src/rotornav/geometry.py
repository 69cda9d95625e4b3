"""Planar poses (SE(2)) and angle wrapping, in the frames of DESIGN.md.

Global frame: x east, y north. Body frame: x forward, y left. Heading ``psi`` is the
angle of the body x axis from global +x, counter-clockwise positive, in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def polyline_length(xy) -> float:
    """Length of the polyline through the points ``xy`` (K x 2, m); 0 for fewer than two."""
    xy = np.asarray(xy, dtype=float)
    return float(np.sum(np.hypot(*np.diff(xy[:, :2], axis=0).T))) if len(xy) > 1 else 0.0


def wrap_angle(angle_rad):
    """Wraps an angle in rad (a float or a numpy array) into [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Pose2:
    """A pose in the plane: position (x, y) in m and heading psi in rad.

    Read ``a.compose(b)`` as "b expressed in a's frame, taken to a's parent frame":
    if ``a`` is the body in the global frame and ``b`` a point's pose in the body frame,
    the result is that pose in the global frame.
    """

    x: float = 0.0
    y: float = 0.0
    psi: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "psi"):
            value = float(getattr(self, name))  # numpy scalars become plain floats
            if not math.isfinite(value):
                raise ValueError(f"Pose2.{name} must be finite, got {value!r}")
            object.__setattr__(self, name, value)

    def compose(self, other: Pose2) -> Pose2:
        """This pose followed by ``other`` (given in this pose's frame)."""
        c, s = math.cos(self.psi), math.sin(self.psi)
        return Pose2(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            wrap_angle(self.psi + other.psi),
        )

    def inverse(self) -> Pose2:
        """The pose that composed with this one gives the identity."""
        c, s = math.cos(self.psi), math.sin(self.psi)
        return Pose2(-c * self.x - s * self.y, s * self.x - c * self.y, wrap_angle(-self.psi))

    def between(self, other: Pose2) -> Pose2:
        """``other`` expressed in this pose's frame: ``self.inverse().compose(other)``."""
        return self.inverse().compose(other)

    def transform_points(self, points: np.ndarray) -> np.ndarray:
        """Points (N x 2) given in this pose's frame, expressed in its parent frame."""
        p = np.asarray(points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2:
            raise ValueError(f"points must be an (N, 2) array, got shape {p.shape}")
        c, s = math.cos(self.psi), math.sin(self.psi)
        return np.column_stack((self.x + c * p[:, 0] - s * p[:, 1], self.y + s * p[:, 0] + c * p[:, 1]))

    def inverse_transform_points(self, points: np.ndarray) -> np.ndarray:
        """Points (N x 2) of the parent frame, expressed in this pose's frame."""
        return self.inverse().transform_points(points)

    def as_array(self) -> np.ndarray:
        """(x, y, psi) as a float array."""
        return np.array([self.x, self.y, self.psi])

    @classmethod
    def from_array(cls, values) -> Pose2:
        """A pose from any sequence (x, y, psi)."""
        x, y, psi = (float(v) for v in values)
        return cls(x, y, psi)


@dataclass(frozen=True)
class GridFrame:
    """Where a raster lies: cell (row, col) covers x in [x0 + col * cell_m, x0 + (col + 1) * cell_m)
    and y likewise from y0, so row 0 is at the lowest y. Lengths in m."""

    x0: float
    y0: float
    cell_m: float

    @staticmethod
    def covering(bounds: tuple[float, float, float, float], cell_m: float, margin_m: float = 0.0):
        """The frame aligned to multiples of ``cell_m`` and the (rows, cols) that cover
        ``bounds`` (xmin, ymin, xmax, ymax) plus ``margin_m`` on every side."""
        if not (cell_m > 0):
            raise ValueError(f"raster cell size must be positive, got {cell_m}")
        xmin, ymin, xmax, ymax = bounds
        x0 = math.floor((xmin - margin_m) / cell_m) * cell_m
        y0 = math.floor((ymin - margin_m) / cell_m) * cell_m
        cols = max(1, math.ceil((xmax + margin_m - x0) / cell_m))
        rows = max(1, math.ceil((ymax + margin_m - y0) / cell_m))
        return GridFrame(x0, y0, cell_m), rows, cols

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the cell holding point (x, y); it may lie outside any array."""
        return int(math.floor((y - self.y0) / self.cell_m)), int(math.floor((x - self.x0) / self.cell_m))

    def center(self, row, col):
        """Centre (x, y) of cell (row, col); rows and cols may be arrays."""
        return self.x0 + (np.asarray(col) + 0.5) * self.cell_m, self.y0 + (np.asarray(row) + 0.5) * self.cell_m
