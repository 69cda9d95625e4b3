"""The paper's potential field on the hit grid (C++), and the particle flown through it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotornav import _core
from rotornav.config import PlannerSettings
from rotornav.geometry import Pose2, polyline_length
from rotornav.slam.grid import OccupancyGrid


def core_settings(s: PlannerSettings, threshold: int) -> _core.FieldSettings:
    """The C++ field settings from the planner's (degrees become radians)."""
    c = _core.FieldSettings()
    c.goal_intensity, c.obstacle_intensity = s.goal_intensity, s.obstacle_intensity
    c.radius_m, c.half_angle_rad, c.hit_cap = s.field_radius_m, math.radians(s.field_half_angle_deg), s.hit_cap
    c.threshold, c.mass_kg, c.max_speed_mps = threshold, s.mass_kg, s.max_speed_mps
    c.min_turn_radius_m, c.dt_s, c.goal_tolerance_m, c.max_steps = s.min_turn_radius_m, s.dt_s, s.goal_tolerance_m, s.max_field_steps
    return c


@dataclass(frozen=True)
class FieldPath:
    """The particle's trajectory: rows of x (m), y (m), heading (rad), speed (m/s), one per
    dt_s, the start first; ``reached`` when it ended at the goal."""

    states: np.ndarray
    reached: bool

    @property
    def length_m(self) -> float:
        return polyline_length(self.states[:, :2])


class PotentialField:
    """Attraction to a goal and repulsion from the grid's obstacle cells ahead (eqs. 1, 2)."""

    def __init__(self, settings: PlannerSettings | None = None) -> None:
        self.settings = settings if settings is not None else PlannerSettings()

    def force(self, grid: OccupancyGrid, pose: Pose2, goal) -> tuple[float, float]:
        """Resultant force (fx, fy) on the particle at ``pose`` (global frame, N)."""
        return _core.field_force(grid._grid, pose.x, pose.y, pose.psi, float(goal[0]), float(goal[1]),
                                 core_settings(self.settings, grid.hit_threshold))

    def path(self, grid: OccupancyGrid, pose: Pose2, goal, speed_mps: float = 0.0) -> FieldPath:
        """Flies the particle from ``pose`` at ``speed_mps`` to ``goal``."""
        states, reached = _core.field_path(grid._grid, pose.x, pose.y, pose.psi, float(speed_mps),
                                           float(goal[0]), float(goal[1]), core_settings(self.settings, grid.hit_threshold))
        return FieldPath(states, bool(reached))


def segment_clear(grid: OccupancyGrid, a, b, radius_m: float) -> bool:
    """True when a disc of ``radius_m`` slides from point a to point b without touching a
    cell at or over the grid's threshold (the fine line-of-sight check)."""
    return _core.segment_clear(grid._grid, float(a[0]), float(a[1]), float(b[0]), float(b[1]), float(radius_m), grid.hit_threshold)


def path_clear(grid: OccupancyGrid, states: np.ndarray, radius_m: float) -> bool:
    """True when the disc can follow the polyline of ``states`` (x, y first) on the map,
    from one radius ahead of its start on (the vehicle may already be close to a wall)."""
    pts = states[:, :2]
    pts = pts[np.hypot(pts[:, 0] - pts[0, 0], pts[:, 1] - pts[0, 1]) > radius_m]
    if len(pts) < 2:
        return True
    step = max(1, len(pts) // 8)  # a handful of chords is enough at this length
    idx = list(range(0, len(pts), step)) + [len(pts) - 1]
    return all(segment_clear(grid, pts[a], pts[b], radius_m) for a, b in zip(idx, idx[1:]))
