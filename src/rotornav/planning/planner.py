"""PathPlanner: A* on a coarse grid of the SLAM map, the farthest waypoint in sight, the
potential field to it, and the checks and replanning of every cycle."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rotornav.config import PlannerSettings
from rotornav.geometry import Pose2, wrap_angle
from rotornav.planning.astar import NoPathError, astar
from rotornav.planning.field import FieldPath, PotentialField, path_clear, segment_clear
from rotornav.slam.grid import CoarseGrid, OccupancyGrid


@dataclass(frozen=True)
class Plan:
    """One planning cycle. ``status``: flying, reached, unreachable or turn (stop, turn in
    hover to ``turn_to`` rad, then fly on; ``reason`` says whether a dead end caused it)."""

    status: str
    reason: str
    waypoints: np.ndarray            # A* cell centres (K x 2, m) from the vehicle to the goal
    waypoint: tuple[float, float] | None  # the intermediate goal: farthest waypoint in sight
    field: FieldPath | None          # the particle's trajectory to it
    replanned: bool                  # A* ran again this cycle
    turn_to: float | None = None
    coarse: CoarseGrid | None = field(default=None, repr=False)
    dead_end: bool = False           # the turn follows a path that a new obstacle blocked
    crawl: bool = False              # the trajectory creeps along A* cells through a tight place
    blocked: bool = False            # A* ran again because a new obstacle blocked the old path


def inflate(blocked: np.ndarray, cell_m: float, radius_m: float) -> np.ndarray:
    """Blocks every cell whose centre lies within ``radius_m`` of a blocked cell's square."""
    reach = int(math.ceil(radius_m / cell_m + 0.5))
    out = blocked.copy()
    rows, cols = blocked.shape
    for di in range(-reach, reach + 1):
        for dj in range(-reach, reach + 1):
            near = math.hypot(max(abs(di) - 0.5, 0.0), max(abs(dj) - 0.5, 0.0)) * cell_m
            if (di, dj) == (0, 0) or near >= radius_m:
                continue
            src = blocked[max(0, -di) : rows - max(0, di), max(0, -dj) : cols - max(0, dj)]
            out[max(0, di) : rows - max(0, -di), max(0, dj) : cols - max(0, -dj)] |= src
    return out


class PathPlanner:
    """Plans in an unknown map: cells never hit count as free, obstacles are inflated by the
    vehicle's radius plus a margin. Keeps its A* path between cycles and runs A* again only
    when a new obstacle blocks it or the vehicle left it."""

    def __init__(self, settings: PlannerSettings | None = None, radius_m: float = 0.276,
                 rotor_radius_m: float | None = None) -> None:
        """``radius_m``: the disc planned for (the rotor's with a safety margin); with
        ``rotor_radius_m`` (smaller), a place too tight for that disc is tried for the rotor
        alone before the goal is declared out of reach: a 0.8 m door leaves a 0.55 m rotor
        12 cm a side, less than a margin and the A* cells' rounding take."""
        self.settings = settings if settings is not None else PlannerSettings()
        self.radius_m = radius_m
        if rotor_radius_m is not None and not 0 < rotor_radius_m <= radius_m:
            raise ValueError(f"rotor_radius_m must lie in (0, radius_m = {radius_m}], got {rotor_radius_m}")
        self.rotor_radius_m = rotor_radius_m
        self.field = PotentialField(self.settings)
        self.replans = 0
        self._path: np.ndarray | None = None  # current A* path, cell centres (m)
        self._grid_args: tuple[float | None, int] = (None, self.settings.obstacle_hits)  # (margin, hits) it was planned with

    def coarse_grid(self, grid: OccupancyGrid, pose: Pose2, goal, margin_m: float | None = None,
                    hits: int | None = None) -> tuple[CoarseGrid, CoarseGrid]:
        """The A* grids over the known map, the vehicle and the goal, padded, as (raw,
        inflated): SLAM cells hit ``hits`` times (default: the setting) are obstacles, and
        the inflated grid grows them by the vehicle's radius plus ``margin_m`` (default:
        the setting)."""
        s = self.settings
        pad = s.unknown_padding_m
        xs, ys = [pose.x - pad, pose.x + pad, goal[0] - pad, goal[0] + pad], [pose.y - pad, pose.y + pad, goal[1] - pad, goal[1] + pad]
        if grid.bounds is not None:
            x0, y0, x1, y1 = grid.bounds
            xs += [x0 - pad, x1 + pad]
            ys += [y0 - pad, y1 + pad]
        raw = grid.coarsen(s.astar_cell_m, (min(xs), min(ys), max(xs), max(ys)), threshold=hits or s.obstacle_hits,
                           free_space=s.astar_free_space)
        margin = s.inflation_margin_m if margin_m is None else margin_m
        blocked = inflate(raw.blocked, raw.cell_m, self.radius_m + margin)
        return raw, CoarseGrid(raw.x0, raw.y0, raw.cell_m, blocked)

    def _astar(self, raw: CoarseGrid, coarse: CoarseGrid, pose: Pose2, goal) -> np.ndarray:
        """A* from the vehicle's cell to the goal's. When either lies inside the inflation,
        the inflated cells around it are freed, so a vehicle close to a wall can leave it."""
        s, g = coarse.cell_of(pose.x, pose.y), coarse.cell_of(*goal)
        blocked = coarse.blocked.copy()
        for r0, c0 in (s, g):
            if blocked[r0, c0]:  # inside the inflation: free its cells next to this one
                rows, cols = slice(max(0, r0 - 1), r0 + 2), slice(max(0, c0 - 1), c0 + 2)
                blocked[rows, cols] &= raw.blocked[rows, cols]
        path = astar(blocked, s, g, self.settings.heuristic, self.settings.jump_points)
        xy = np.column_stack(coarse.center(path.cells[:, 0], path.cells[:, 1]))
        xy[-1] = goal
        return xy

    def _path_blocked(self, coarse: CoarseGrid, pose: Pose2) -> bool:
        """True when a cell of the remaining path is now blocked (the vehicle's own excepted)."""
        here = coarse.cell_of(pose.x, pose.y)
        for x, y in self._path[1:-1]:
            r, c = coarse.cell_of(x, y)
            if (r, c) != here and 0 <= r < coarse.blocked.shape[0] and 0 <= c < coarse.blocked.shape[1] and coarse.blocked[r, c]:
                return True
        return False

    def _advance(self, pose: Pose2) -> None:
        """Drops the path cells the vehicle has passed: those before the one nearest it."""
        d = np.hypot(self._path[:, 0] - pose.x, self._path[:, 1] - pose.y)
        k = int(np.argmin(d))
        self._path = np.vstack(([pose.x, pose.y], self._path[k + 1 :])) if k + 1 < len(self._path) else np.array([[pose.x, pose.y], self._path[-1]])

    def waypoint(self, grid: OccupancyGrid, pose: Pose2) -> tuple[tuple[float, float], bool]:
        """The intermediate goal and whether to crawl to it. The farthest point of the A*
        path that the vehicle's disc reaches in a straight line (checked on the fine grid),
        with the inflation margin to spare if it can, with the bare radius else; in tight
        places (a door) none may be, and the vehicle crawls along the A* cells instead."""
        s = self.settings
        for clearance in (self.radius_m + s.inflation_margin_m, self.radius_m):
            for x, y in self._path[:0:-1]:
                if math.hypot(x - pose.x, y - pose.y) <= s.goal_tolerance_m:
                    break  # nothing farther is in sight with this clearance
                if segment_clear(grid, (pose.x, pose.y), (x, y), clearance):
                    return (float(x), float(y)), False
        d = np.hypot(self._path[:, 0] - pose.x, self._path[:, 1] - pose.y)
        ahead = d > 0.5 * self.settings.astar_cell_m
        x, y = self._path[int(np.argmax(ahead))] if ahead.any() else self._path[-1]
        return (float(x), float(y)), True

    def step(self, grid: OccupancyGrid, pose: Pose2, goal, speed_mps: float = 0.0) -> Plan:
        """One planning cycle from ``pose`` (global frame) towards ``goal`` (x, y)."""
        s = self.settings
        goal = (float(goal[0]), float(goal[1]))
        empty = np.zeros((0, 2))
        if math.hypot(goal[0] - pose.x, goal[1] - pose.y) <= s.goal_tolerance_m:
            return Plan("reached", f"within {s.goal_tolerance_m} m of the goal", empty, None, None, False)
        # The path is checked on the grid it was planned on: a fallback's (below) ignores sparse hits.
        raw, coarse = self.coarse_grid(grid, pose, goal, *self._grid_args)
        replanned = False
        blocked_before = self._path is not None and self._path_blocked(coarse, pose)
        left = self._path is not None and np.min(np.hypot(*(self._path - [pose.x, pose.y]).T)) > 2 * coarse.cell_m
        if self._path is None or blocked_before or left:
            # With the margin; then the bare disc; then only cells hit four times as often
            # (stray far hits filtered); then the rotor alone: the goal is out of reach when
            # even that has no path.
            self._path = None
            have = self._grid_args  # the grids raw and coarse were made with
            tries = [(None, s.obstacle_hits), (0.0, s.obstacle_hits), (0.0, 4 * s.obstacle_hits)]
            rotor_alone = None
            if self.rotor_radius_m is not None and self.rotor_radius_m < self.radius_m:
                rotor_alone = (self.rotor_radius_m - self.radius_m, 4 * s.obstacle_hits)
                tries.append(rotor_alone)
            for margin, hits in tries:
                if (margin, hits) != have:
                    raw, coarse = self.coarse_grid(grid, pose, goal, margin, hits)
                    have = (margin, hits)
                try:
                    self._path, self._grid_args = self._astar(raw, coarse, pose, goal), (margin, hits)
                    break
                except NoPathError:
                    continue
            if self._path is not None and rotor_alone is not None and self._grid_args != rotor_alone and s.squeeze_ratio > 0:
                # A narrow door the rotor alone fits may spare a long way round through unknown space.
                tight_raw, tight = self.coarse_grid(grid, pose, goal, *rotor_alone)
                try:
                    squeezed = self._astar(tight_raw, tight, pose, goal)
                    if _length(squeezed) < s.squeeze_ratio * _length(self._path):
                        self._path, self._grid_args, raw, coarse = squeezed, rotor_alone, tight_raw, tight
                except NoPathError:
                    pass
            if self._path is None:
                return Plan("unreachable", "the known map leaves no way to the goal for the vehicle's disc", empty,
                            None, None, True, coarse=coarse)
            self.replans += 1
            replanned = True
        else:
            self._advance(pose)
        target, crawl = self.waypoint(grid, pose)
        # A sharp change of heading is flown as stop, turn in hover, resume; after a blocked
        # path it is the dead end of the paper's Fig. 7.
        bearing = math.atan2(target[1] - pose.y, target[0] - pose.x)
        if not crawl and abs(math.degrees(wrap_angle(bearing - pose.psi))) > s.turn_in_hover_deg:
            dead_end = replanned and blocked_before
            why = "dead end: a new obstacle blocks the way ahead" if dead_end else "the way on turns sharply"
            return Plan("turn", why, self._path.copy(), target, None, replanned, bearing, coarse, dead_end=dead_end,
                        blocked=blocked_before)
        if crawl:
            # Along the A* cells, slowly: their centres keep the disc off the walls.
            return Plan("flying", "crawling through a tight place", self._path.copy(), target,
                        straight_path(pose, target, 0.25 * s.max_speed_mps, s.dt_s), replanned, coarse=coarse, crawl=True,
                        blocked=blocked_before)
        path = self.field.path(grid, pose, target, speed_mps)
        stalled = not path.reached and path.states[-1, 3] == 0.0
        if stalled or not path_clear(grid, path.states, self.radius_m):
            # The field holds the particle back (a local minimum between close walls), or its
            # curve sweeps a wall: the waypoint is in sight of the disc, so fly the line slowly.
            path = straight_path(pose, target, 0.5 * s.max_speed_mps, s.dt_s)
        return Plan("flying", "", self._path.copy(), target, path, replanned, coarse=coarse, blocked=blocked_before)


def _length(path: np.ndarray) -> float:
    """Length of a polyline (K x 2, m)."""
    return float(np.hypot(*np.diff(path, axis=0).T).sum())


def straight_path(pose: Pose2, target, speed_mps: float, dt_s: float) -> FieldPath:
    """A turn on the spot onto the line from ``pose`` to ``target``, then the line at a
    constant speed."""
    d = math.hypot(target[0] - pose.x, target[1] - pose.y)
    heading = math.atan2(target[1] - pose.y, target[0] - pose.x)
    n = max(1, int(math.ceil(d / (speed_mps * dt_s))))
    f = np.linspace(0.0, 1.0, n + 1)
    states = np.column_stack((pose.x + f * (target[0] - pose.x), pose.y + f * (target[1] - pose.y),
                              np.full(n + 1, heading), np.full(n + 1, speed_mps)))
    # It starts with a turn on the spot (in hover) onto the line.
    turn = np.array([[pose.x, pose.y, pose.psi, 0.0], [pose.x, pose.y, heading, 0.0]])
    return FieldPath(np.vstack((turn, states[1:])), True)


__all__ = ["Plan", "PathPlanner", "inflate"]
