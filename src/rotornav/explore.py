"""Exploration with the planner alone: a point vehicle with perfect position and the laser
flies the plan through an unknown world, mapping as it goes and replanning (the planner's
test bed before the helicopter and the SLAM join it in the mission)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from rotornav.config import Settings
from rotornav.geometry import Pose2, polyline_length, wrap_angle
from rotornav.planning.field import path_clear
from rotornav.evaluation import optimal_length
from rotornav.planning.planner import PathPlanner, Plan
from rotornav.sensors.laser import LaserRangeFinder
from rotornav.slam.grid import OccupancyGrid


@dataclass
class Snapshot:
    """The map and the plan at one cycle, for the figure."""

    time_s: float
    pose: Pose2
    counts: tuple[np.ndarray, float, float]  # the grid's hit counts and their corner (grid.counts())
    cell_m: float
    plan: Plan
    flown: np.ndarray


@dataclass
class Exploration:
    """What the flight did. Poses are the true (and here also the known) ones."""

    outcome: str                 # reached, unreachable, collision or timeout
    reason: str
    goal: tuple[float, float]
    flown: np.ndarray            # rows of t (s), x, y, psi
    replans: int
    dead_ends: int
    cycles: int
    optimal_length_m: float
    max_curvature: float         # of the flown path where it moved, 1/m
    min_clearance_m: float       # nearest wall to the vehicle's centre along the flight
    snapshots: list[Snapshot] = field(default_factory=list)

    @property
    def flown_length_m(self) -> float:
        return polyline_length(self.flown[:, 1:3])

    def summary(self) -> dict:
        return {
            "outcome": self.outcome, "reason": self.reason,
            "flown_length_m": self.flown_length_m, "optimal_length_m": self.optimal_length_m,
            "length_ratio": self.flown_length_m / self.optimal_length_m if self.optimal_length_m > 0 else math.nan,
            "replans": self.replans, "dead_ends": self.dead_ends, "cycles": self.cycles,
            "flight_time_s": float(self.flown[-1, 0]) if len(self.flown) else 0.0,
            "max_curvature_per_m": self.max_curvature, "min_clearance_m": self.min_clearance_m,
        }


def grid_from_world(world, settings: Settings, hits: int | None = None) -> OccupancyGrid:
    """A grid that knows the whole map: ``hits`` hits in every cell a wall crosses; by
    default more than any of the planner's filters of sparse hits asks (4 x obstacle_hits,
    its last try), so that no known wall is filtered away as a stray return."""
    hits = hits if hits is not None else 4 * settings.planner.obstacle_hits + 1
    grid = OccupancyGrid(settings.grid)
    step = 0.5 * grid.cell_m
    for x0, y0, x1, y1 in world.segments:
        n = max(2, int(math.hypot(x1 - x0, y1 - y0) / step) + 1)
        cells = {grid.cell_of(x0 + f * (x1 - x0), y0 + f * (y1 - y0)) for f in np.linspace(0.0, 1.0, n)}
        for ix, iy in cells:
            grid.add_hits((ix + 0.5) * grid.cell_m, (iy + 0.5) * grid.cell_m, hits)
    return grid


def explore(world, start: Pose2, goal, settings: Settings, rng: np.random.Generator | None = None,
            cycle_s: float = 1.0, max_time_s: float = 600.0, known_map: bool = False,
            progress: Callable[[float, Pose2], None] | None = None) -> Exploration:
    """Flies from ``start`` to ``goal``: every ``cycle_s`` the planner runs on the map seen so
    far and the vehicle follows the field trajectory, taking a scan at every step of it.
    With ``known_map`` the planner knows every wall from the start and no scan is taken."""
    s = settings.planner
    radius = settings.vehicle.radius_m
    laser = LaserRangeFinder(settings.laser)
    # No scan matching here (the position is perfect), so no free-space crossings to count:
    # the planner reads the raw hits.
    grid = grid_from_world(world, settings) if known_map else OccupancyGrid(settings.grid.model_copy(update={"free_ratio": 0.0}))
    # The disc the mission plans for: the rotor with its safety margin, the rotor alone where that is too wide.
    planner = PathPlanner(s, radius + settings.mission.safety_margin_m, rotor_radius_m=radius)
    pose, t, speed = start, 0.0, 0.0

    def look(at: Pose2) -> None:
        if not known_map:
            grid.integrate(laser.scan(world, at, rng), at)

    look(pose)
    flown = [(t, pose.x, pose.y, pose.psi)]
    snapshots: list[Snapshot] = []
    dead_ends, cycles, stuck = 0, 0, 0
    steps_per_cycle = max(1, round(cycle_s / s.dt_s))
    optimal = optimal_length(world, (start.x, start.y), goal, radius)
    outcome, reason = "timeout", f"not at the goal after {max_time_s} s"
    next_snapshot = 0.0
    while t < max_time_s:
        plan = planner.step(grid, pose, goal, speed)
        cycles += 1
        # Snapshots for the figure: the first cycle, every turn, and one every 5 s.
        if cycles == 1 or plan.status == "turn" or t >= next_snapshot:
            snapshots.append(Snapshot(t, pose, grid.counts(), grid.cell_m, plan, np.array(flown)))
            next_snapshot = t + 5.0
        if plan.status in ("reached", "unreachable"):
            outcome, reason = plan.status, plan.reason
            break
        if plan.status == "turn":
            # Stop, turn in hover towards the way on, look again.
            dead_ends += plan.dead_end
            speed = 0.0
            pose = Pose2(pose.x, pose.y, plan.turn_to)
            t += abs(wrap_angle(plan.turn_to - flown[-1][3])) / math.radians(90.0)  # turn at 90 deg/s
            look(pose)
            flown.append((t, pose.x, pose.y, pose.psi))
            continue
        states = plan.field.states[1 : steps_per_cycle + 1]
        moved_from = (pose.x, pose.y)
        hit = False
        for k, (x, y, psi, v) in enumerate(states):
            # The rest of the cycle's path, checked against what the last scans added.
            if not plan.crawl and not path_clear(grid, states[k:], radius - s.map_noise_m):
                break
            t += s.dt_s
            pose, speed = Pose2(x, y, psi), float(v)
            if not world.disc_free(x, y, radius):
                outcome, reason, hit = "collision", f"the rotor disc touched a wall at ({x:.2f}, {y:.2f})", True
                flown.append((t, x, y, psi))
                break
            look(pose)
            flown.append((t, x, y, psi))
        if progress:
            progress(t, pose)
        if hit:
            break
        stuck = stuck + 1 if math.hypot(pose.x - moved_from[0], pose.y - moved_from[1]) < 1e-6 else 0
        if stuck >= 10:
            outcome, reason = "timeout", "stuck: ten cycles without moving"
            break
    flown_arr = np.array(flown)
    snapshots.append(Snapshot(t, pose, grid.counts(), grid.cell_m, plan, flown_arr))
    return Exploration(outcome, reason, (float(goal[0]), float(goal[1])), flown_arr, planner.replans, dead_ends, cycles, optimal,
                       max_curvature(flown_arr), float(world.nearest_distance(flown_arr[:, 1], flown_arr[:, 2]).min()),
                       snapshots)


def max_curvature(flown: np.ndarray) -> float:
    """Largest |dpsi / ds| over the steps that moved (turns in hover are not curvature), 1/m."""
    ds = np.hypot(*np.diff(flown[:, 1:3], axis=0).T)
    dpsi = np.abs(wrap_angle(np.diff(flown[:, 3])))
    moving = ds > 1e-6
    return float(np.max(dpsi[moving] / ds[moving])) if moving.any() else 0.0
