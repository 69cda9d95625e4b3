"""`rotornav bench`: timings of the hot paths, as medians over repeated calls.

Each figure times the public Python call a user makes (wrapper included) on a fixed
scene, so the numbers compare across versions and machines.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import platform
import time
from collections.abc import Callable

import numpy as np

from rotornav.config import GridSettings, PlannerSettings, Settings, SlamSettings
from rotornav.control.inverse_simulation import InverseSimulation
from rotornav.geometry import Pose2
from rotornav.planning.astar import NoPathError, astar
from rotornav.planning.field import PotentialField
from rotornav.sensors.laser import LaserRangeFinder
from rotornav.slam.global_slam import GlobalSlam
from rotornav.slam.grid import OccupancyGrid
from rotornav.slam.slam import Slam
from rotornav.world.generators import DEFAULT_RADIUS_M, generate
from rotornav.world.raster import route


def machine() -> dict:
    """What the figures were measured on."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    import rotornav

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "system": f"{platform.system()} {platform.release()}",
        "python": platform.python_version(),
        "numpy": np.__version__,
        "rotornav": rotornav.__version__,
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }


def lap_poses(world, step_m: float = 0.1) -> list[Pose2]:
    """Poses along a there-and-back route from the world's start to its goal, heading
    along the route, every ``step_m``."""
    there = route(world, (world.start.x, world.start.y), world.goal, DEFAULT_RADIUS_M)
    path = np.vstack((there, there[::-1]))
    seg = np.hypot(*np.diff(path, axis=0).T)
    s = np.concatenate(([0.0], np.cumsum(seg)))
    at = np.arange(0.0, s[-1], step_m)
    x, y = np.interp(at, s, path[:, 0]), np.interp(at, s, path[:, 1])
    # Heading from a look-ahead of 0.5 m smooths the raster route's stairs.
    ahead = np.minimum(np.searchsorted(at, at + 0.5), len(at) - 1)
    psi = np.arctan2(y[ahead] - y, x[ahead] - x)
    return [Pose2(float(a), float(b), float(c)) for a, b, c in zip(x, y, psi)]


def _time_calls(fn: Callable[[int], object], runs: int) -> dict:
    """Times ``fn(i)`` for i in range(runs); milliseconds per call."""
    fn(0)  # warm-up: first-touch allocations and caches
    t = np.empty(runs)
    for i in range(runs):
        t0 = time.perf_counter_ns()
        fn(i)
        t[i] = (time.perf_counter_ns() - t0) / 1e6
    return {"median": float(np.median(t)), "p10": float(np.percentile(t, 10)),
            "p90": float(np.percentile(t, 90)), "runs": runs}


def _scene(grid_settings: GridSettings | None = None):
    """The office world, a Hokuyo, a lap around the world and the grid (``grid_settings``,
    default: the defaults) mapped along it."""
    world = generate("office", 0)
    laser = LaserRangeFinder()
    poses = lap_poses(world)
    rng = np.random.default_rng(0)
    scans = [laser.scan(world, p, rng) for p in poses]
    return world, laser, poses, scans, _mapped(scans, poses, grid_settings)


def _mapped(scans, poses, grid_settings: GridSettings | None = None) -> OccupancyGrid:
    """A grid with every scan of the lap added at its true pose."""
    grid = OccupancyGrid(grid_settings)
    for scan, pose in zip(scans, poses):
        grid.integrate(scan, pose)
    return grid


def _slam_inputs(world, laser, poses, rng: np.random.Generator):
    """The SLAM figure's inputs: a fresh scan at each lap pose, and the guesses' offsets from
    the truth (up to 0.07 m per axis and 2 deg)."""
    offsets = [Pose2(*rng.uniform(-0.07, 0.07, 2), np.radians(rng.uniform(-2, 2))) for _ in poses]
    fresh = [laser.scan(world, p, rng) for p in poses]
    return fresh, offsets


FIGURES: tuple[str, ...] = ("laser_scan_ms", "virtual_scan_ms", "grid_integrate_ms", "slam_update_ms", "slam_update_large_ms",
                            "astar_replan_ms", "field_step_ms", "is_step_ms", "is_step_linear_ms", "is_step_nonlinear_ms",
                            "heli_10s_ms")  # the timed cases of run(), in its order
OPT_IN = {"slam_update_large_ms"}  # a minute to set up: run only when named (--only)


def run(runs: int = 500, only: list[str] | None = None, progress: Callable[[str], None] | None = None) -> dict:
    """Runs the benchmarks (``only``: these; default: all but OPT_IN) and returns {"machine",
    "figures" (name: median ms), "details"}."""
    if runs < 1:
        raise ValueError(f"runs must be at least 1, got {runs}")
    world, laser, poses, scans, grid = _scene()
    rng = np.random.default_rng(1)
    n = len(poses)
    # SLAM on the lap's map: a fresh scan at each pose, guessed up to 0.1 m and 2 deg off.
    slam = Slam()
    slam.grid = grid
    fresh, offsets = _slam_inputs(world, laser, poses, rng)
    maze60 = []
    while len(maze60) < 20:  # solvable random 60 x 60 grids
        b = rng.random((60, 60)) < 0.25
        b[0, 0] = b[59, 59] = False
        try:
            astar(b, (0, 0), (59, 59))
        except NoPathError:
            continue
        maze60.append(b)
    field = PotentialField()
    planner = PlannerSettings()
    # The helicopter: one inverse-simulation step per model from hover towards a gentle target,
    # and 10 s of the nonlinear model at the simulator's default step.
    settings = Settings()
    controllers = {m: InverseSimulation(settings.vehicle, settings.control.model_copy(update={"model": m}))
                   for m in ("linear-aero", "linear", "nonlinear")}
    hover = controllers["linear"].trim
    targets = [np.array([0.3 * math.cos(a), 0.3 * math.sin(a), 0.1, 0.2 * a]) for a in rng.uniform(-1, 1, 64)]

    def is_step(model: str) -> Callable[[int], object]:
        ivs = controllers[model]

        def call(i: int) -> object:
            ivs.reset()  # every call starts from hover: no bias from the previous call
            return ivs.step(hover.state, hover.controls, targets[i % len(targets)])
        return call

    heli = controllers["linear"].helicopter
    sim_dt = settings.vehicle.sim_dt_s
    sim_controls = np.tile(hover.controls, (round(10.0 / sim_dt), 1))
    cases: dict[str, Callable[[int], object]] = {
        # One 1081-beam scan with noise in the office world.
        "laser_scan_ms": lambda i: laser.scan(world, poses[i % n], rng),
        # One 1081-beam virtual scan of the 10 mm grid mapped over the lap.
        "virtual_scan_ms": lambda i: grid.virtual_scan(poses[i % n], laser.angles, laser.settings.range_max_m),
        # Adding one 1081-beam scan to that grid.
        "grid_integrate_ms": lambda i: grid.integrate(scans[i % n], poses[i % n]),
        # One SLAM update: matching (coarse start, pattern search, re-casts) and the map update.
        "slam_update_ms": lambda i: slam.update(fresh[i % n], poses[i % n].compose(offsets[i % n])),
        # ... and with global SLAM (submaps of 100 scans, closures, the pose graph) in a 60 m
        # warehouse after 2000 scans of a there-and-back lap 5 cm apart: the cost must not grow
        # with the building (built on its first call, the warm-up).
        "slam_update_large_ms": _large_building_update(laser, rng),
        # A* as the planner runs it (plain by default; planner.jump_points: jump point search)
        # on a 60 x 60 coarse grid (random obstacles, 25 %) between far corners.
        "astar_replan_ms": lambda i: astar(maze60[i % len(maze60)], (0, 0), (59, 59), planner.heuristic, planner.jump_points),
        # One evaluation of the potential field's forces on the lap's 10 mm grid.
        "field_step_ms": lambda i: field.force(grid, poses[i % n], world.goal),
        # One 0.1 s inverse-simulation step (Newton, 2-step horizon), the default linear-aero model.
        "is_step_ms": is_step("linear-aero"),
        # ... with the paper's plain linear model, and with the nonlinear one.
        "is_step_linear_ms": is_step("linear"),
        "is_step_nonlinear_ms": is_step("nonlinear"),
        # 10 s of hover on the nonlinear model, RK4 at the simulator's default step.
        "heli_10s_ms": lambda i: heli.simulate(hover.state, sim_controls, sim_dt, 1),
    }
    assert tuple(cases) == FIGURES, "FIGURES lists run()'s cases"
    unknown = sorted(set(only or []) - set(cases))
    if unknown:
        raise ValueError(f"unknown benchmark(s) {', '.join(unknown)}; choose from {', '.join(cases)}")
    details = {}
    for name, fn in cases.items():
        if (only and name not in only) or (not only and name in OPT_IN):
            continue
        if progress:
            progress(name)
        details[name] = _time_calls(fn, runs)
    figures = {k: round(v["median"], 5) for k, v in details.items()}
    if "heli_10s_ms" in details:  # simulated over wall-clock time
        figures["heli_rtf"] = round(10.0 / (details["heli_10s_ms"]["median"] / 1e3), 1)
    return {
        "machine": machine(),
        "scene": {"world": world.name, "lap_poses": n, "beams": len(laser.angles), "grid_cell_m": grid.cell_m,
                  "heli_dt_s": sim_dt},
        "figures": figures,
        "details": details,
    }


def _large_building_update(laser: LaserRangeFinder, rng: np.random.Generator,
                           scans_before: int = 2000) -> Callable[[int], object]:
    """One GlobalSlam.add in warehouse seed 6 (59.6 x 10.1 m) after ``scans_before`` scans
    along its there-and-back lap (5 cm apart, guesses as slam_update_ms's); built on the first call."""
    state: dict = {}

    def build() -> None:
        world = generate("warehouse", 6)
        poses = lap_poses(world, 0.05)
        scans = [laser.scan(world, p, rng) for p in poses]
        _, offsets = _slam_inputs(world, laser, poses, rng)
        settings = SlamSettings()
        slam = GlobalSlam(settings.model_copy(update={"graph": settings.graph.model_copy(update={"submap_scans": 100})}))
        for k in range(scans_before):
            slam.add(scans[k % len(poses)], poses[k % len(poses)].compose(offsets[k % len(poses)]) if k else poses[0])
        state.update(slam=slam, scans=scans, poses=poses, offsets=offsets, next=scans_before)

    def call(i: int) -> object:
        if not state:
            build()
        k = state["next"] % len(state["poses"])
        state["next"] += 1
        return state["slam"].add(state["scans"][k], state["poses"][k].compose(state["offsets"][k]))
    return call


def compare_slam_update(other: Settings, runs: int = 500, base: Settings | None = None,
                        progress: Callable[[str], None] | None = None) -> dict:
    """``slam_update_ms`` with ``base`` (default: the defaults) and with ``other``'s SLAM and
    grid settings, timed in alternation on the same scans and guesses (each side on its own
    grid of the lap, updated by its own matches), so that a machine whose speed drifts
    slows both alike. Returns both medians, their ratio (other over base) and the median of
    the paired differences, ms."""
    if runs < 1:
        raise ValueError(f"runs must be at least 1, got {runs}")
    base = base if base is not None else Settings()
    if progress:
        progress("mapping the lap twice")
    world, laser, poses, scans, grid_a = _scene(base.grid)
    sides = []
    for settings, grid in ((base, grid_a), (other, _mapped(scans, poses, other.grid))):
        slam = Slam(settings.slam, settings.grid)
        slam.grid = grid
        sides.append(slam)
    fresh, offsets = _slam_inputs(world, laser, poses, np.random.default_rng(1))
    n = len(poses)
    times = np.empty((runs, 2))
    if progress:
        progress(f"timing slam_update_ms, {runs} runs each side in turn")
    for i in range(-1, runs):  # i = -1: the warm-up of both
        k = max(i, 0) % n
        for side in ((0, 1) if i % 2 == 0 else (1, 0)):  # who goes first alternates
            t0 = time.perf_counter_ns()
            sides[side].update(fresh[k], poses[k].compose(offsets[k]))
            if i >= 0:
                times[i, side] = (time.perf_counter_ns() - t0) / 1e6
    med = np.median(times, axis=0)
    return {
        "machine": machine(),
        "runs": runs,
        "base_ms": round(float(med[0]), 5),
        "other_ms": round(float(med[1]), 5),
        "ratio": round(float(med[1] / med[0]), 4),
        "paired_difference_ms": round(float(np.median(times[:, 1] - times[:, 0])), 5),
        # What each side's grid was built with, read back from the grids timed.
        "base_grid": sides[0].grid.settings.model_dump(),
        "other_grid": sides[1].grid.settings.model_dump(),
    }


def format_table(result: dict) -> str:
    """The figures as a small text table."""
    lines = [f"{'figure':<22}{'median':>10}{'p10':>10}{'p90':>10}{'runs':>7}"]
    for name, d in result["details"].items():
        lines.append(f"{name:<22}{d['median']:>10.4f}{d['p10']:>10.4f}{d['p90']:>10.4f}{d['runs']:>7}")
    if "heli_rtf" in result["figures"]:
        lines.append(f"{'heli_rtf':<22}{result['figures']['heli_rtf']:>10.0f}  x real time (10 s / heli_10s_ms)")
    m = result["machine"]
    lines.append(f"on {m['cpu']} ({m['cores']} cores), Python {m['python']}, rotornav {m['rotornav']}")
    return "\n".join(lines)


def lap_guess(truth: Pose2, rng: np.random.Generator) -> Pose2:
    """The simulated flight's guess: ``truth`` moved up to 0.2 m (uniform over the disc) and
    turned up to 5 deg (uniform)."""
    r, a = 0.2 * math.sqrt(rng.random()), rng.uniform(-math.pi, math.pi)
    return Pose2(truth.x + r * math.cos(a), truth.y + r * math.sin(a), truth.psi + math.radians(rng.uniform(-5, 5)))


def slam_flight(scans: int = 2000, world_seed: int = 0, seed: int = 0, settings: SlamSettings | None = None,
                preflight_scans: int = 0, map_at_truth: bool = False, per_scan: bool = False) -> dict:
    """A scripted flight through a generated office, scans 2.5 cm apart along a
    there-and-back route, Hokuyo defaults with 1.5 % range noise, each guess off the truth
    by up to 0.2 m and 5 deg; the SLAM errors against the simulator's truth. ``settings``:
    the SLAM's (default: SlamSettings()); ``preflight_scans``: scans taken at rest at the
    start pose after the first (Slam.add_seed_scan), as the mission takes them.

    ``map_at_truth`` is a diagnostic, not a mode: each matched scan enters the map at its
    true pose instead of its estimate (and there is no re-anchoring, which only moves the
    map). The map then cannot drift, and the errors left are the matches' own: the same
    noise seed draws the same scans and guesses either way, so the two flights pair.
    ``per_scan`` adds each scan's error (estimate minus truth, global frame: x and y in m,
    heading in deg) under "per_scan"."""
    world = generate("office", world_seed)
    poses = lap_poses(world, 0.025)
    poses = (poses * (scans // len(poses) + 1))[:scans]  # laps again when one lap is short
    if map_at_truth:
        settings = (settings or SlamSettings()).model_copy(update={"anchor_scans": 0})
    graph = settings is not None and settings.graph.submap_scans > 0  # global SLAM: submaps, closures, the graph
    if graph and (map_at_truth or preflight_scans):
        raise ValueError("slam_flight with global SLAM (slam.graph.submap_scans > 0) takes no preflight and no map at truth")
    laser, rng = LaserRangeFinder(), np.random.default_rng(seed)
    slam = GlobalSlam(settings) if graph else Slam(settings)
    update = slam.add if graph else slam.update
    update(laser.scan(world, poses[0], rng), poses[0])  # the known start seeds the map ...
    for _ in range(preflight_scans):  # ... with the scans at rest before take-off
        slam.add_seed_scan(laser.scan(world, poses[0], rng))
    if map_at_truth:
        integrate, truth = slam.grid.integrate, [poses[0]]
        slam.grid.integrate = lambda scan, _estimate: integrate(scan, truth[0])
    errors = []  # estimate minus truth: x, y (m, global frame), heading (deg)
    t0 = time.perf_counter()
    for p in poses[1:]:
        if map_at_truth:
            truth[0] = p
        guess = lap_guess(p, rng)
        update(laser.scan(world, p, rng), guess)
    wall = time.perf_counter() - t0
    estimates = slam.estimates() if graph else slam.estimates  # global SLAM: at the optimised poses
    for e, p in zip(estimates[1:], poses[1:]):
        errors.append((e.pose.x - p.x, e.pose.y - p.y, math.degrees(math.remainder(e.pose.psi - p.psi, math.tau))))
    errors = np.array(errors)
    pos, head = np.hypot(errors[:, 0], errors[:, 1]), np.abs(errors[:, 2])
    rms = lambda v: float(np.sqrt(np.mean(v**2)))  # noqa: E731
    times = np.array([e.time_s for e in estimates[1:]]) * 1e3
    return {
        "world": world.name, "scans": scans, "seed": seed, "preflight_scans": preflight_scans, "map_at_truth": map_at_truth,
        "matched": int(sum(e.matched for e in estimates)),
        "position_rms_m": rms(pos), "position_max_m": float(pos.max()),
        "heading_rms_deg": rms(head), "heading_max_deg": float(head.max()),
        "first_200_position_rms_m": rms(pos[:200]), "last_200_position_rms_m": rms(pos[-200:]),
        "first_200_heading_rms_deg": rms(head[:200]), "last_200_heading_rms_deg": rms(head[-200:]),
        "update_ms_median": float(np.median(times)), "update_ms_p95": float(np.percentile(times, 95)),
        "wall_time_s": wall,
    } | ({"per_scan": {"x_error_m": errors[:, 0].tolist(), "y_error_m": errors[:, 1].tolist(),
                       "heading_error_deg": errors[:, 2].tolist()}} if per_scan else {})


__all__ = ["compare_slam_update", "format_table", "lap_guess", "lap_poses", "machine", "run", "slam_flight"]
