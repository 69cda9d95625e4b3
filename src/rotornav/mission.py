"""The mission: the paper's whole system in closed loop (its Fig. 1 and 2).

Each command step (0.1 s): (I) when a cycle is due, or new obstacles block the way, the
planner plans on the SLAM map from the estimated pose, and the flight regime and its
reference follow from what the modules report; (II) the inverse simulation computes the
commands that fly the reference from the onboard estimate; (III) the simulator flies them
on the true, disturbed vehicle; (IV) at the SLAM rate, the new scan is matched against
the map at the estimate, which becomes the guess, and corrects the estimate; a good
match updates the map. The onboard side never sees the truth; the simulator's truth is
only recorded.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from rotornav.config import CONTROL_NAMES, Settings
from rotornav.control import reference as ref_
from rotornav.control.estimator import OnboardEstimate
from rotornav.control.inverse_simulation import InverseSimulation, tracking_target
from rotornav.geometry import Pose2, polyline_length, wrap_angle
from rotornav.planning.astar import NoPathError
from rotornav.planning.field import path_clear
from rotornav.planning.planner import PathPlanner, Plan, optimal_length
from rotornav.sim.simulator import Simulator
from rotornav.slam.slam import Slam
from rotornav.vehicle.model import heading, position, velocity

OUTCOMES: tuple[str, ...] = ("reached", "collision", "unreachable", "timeout", "lost")
TIMING_FIELDS: tuple[str, ...] = ("wall_time_s", "real_time_factor", "time_share", "time_s")


@dataclass
class Snapshot:
    """The map and the plan at one planning cycle, for the figures (the map max-pooled to
    ``cell_m``)."""

    time_s: float
    counts: np.ndarray
    x0: float
    y0: float
    cell_m: float
    waypoints: np.ndarray
    field_xy: np.ndarray
    true_xy: np.ndarray
    estimated_xy: np.ndarray
    status: str


@dataclass
class MissionResult:
    """What a mission did: outcome and reason, the 10 Hz telemetry (rotornav frame, SI, rad),
    the SLAM estimates against the truth, counts, timing, the map, snapshots."""

    outcome: str
    reason: str
    world_name: str
    start: Pose2
    goal: tuple[float, float]
    telemetry: dict[str, np.ndarray]
    slam_t: np.ndarray
    slam_estimated: np.ndarray   # rows x, y, psi at each SLAM update (start included)
    slam_true: np.ndarray        # rows x, y, psi: the truth then
    slam_matched: np.ndarray
    replans: int
    replans_blocked: int         # of them, those forced by new obstacles across the path
    hovers: int
    time_s: dict[str, float]     # wall time per module: slam, planning, control, sim
    wall_time_s: float
    optimal_length_m: float
    grid: object
    explored_m2: float
    snapshots: list[Snapshot] = field(default_factory=list)

    @property
    def flight_time_s(self) -> float:
        return float(self.telemetry["t"][-1]) if len(self.telemetry["t"]) else 0.0

    @property
    def flown_length_m(self) -> float:
        xy = np.column_stack((self.telemetry["x"], self.telemetry["y"]))
        return polyline_length(xy)

    def slam_errors(self) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and heading (deg) errors of each SLAM estimate after the seeding scan."""
        d = self.slam_estimated[1:] - self.slam_true[1:]
        return np.hypot(d[:, 0], d[:, 1]), np.degrees(np.abs(wrap_angle(d[:, 2])))

    def summary(self) -> dict:
        pos, head = self.slam_errors()
        rms = lambda v: float(np.sqrt(np.mean(np.square(v)))) if len(v) else math.nan  # noqa: E731
        quarter = max(1, len(pos) // 4)
        total = sum(self.time_s.values())
        ratio = self.flown_length_m / self.optimal_length_m if self.optimal_length_m > 0 else math.nan
        return {
            "outcome": self.outcome, "reason": self.reason, "world": self.world_name,
            "start": [self.start.x, self.start.y, self.start.psi], "goal": list(self.goal),
            "flight_time_s": self.flight_time_s, "flown_length_m": self.flown_length_m,
            "optimal_length_m": self.optimal_length_m, "length_ratio": ratio,
            "slam_position_rms_m": rms(pos), "slam_position_max_m": float(pos.max()) if len(pos) else math.nan,
            "slam_heading_rms_deg": rms(head), "slam_heading_max_deg": float(head.max()) if len(head) else math.nan,
            "slam_position_rms_first_quarter_m": rms(pos[:quarter]), "slam_position_rms_last_quarter_m": rms(pos[-quarter:]),
            "slam_updates": int(len(self.slam_matched) - 1), "slam_failed": int((~self.slam_matched[1:]).sum()),
            "replans": self.replans, "replans_blocked": self.replans_blocked, "hovers": self.hovers, "explored_m2": self.explored_m2,
            "min_wall_clearance_m": float(np.min(self.telemetry["clearance_m"])) if len(self.telemetry["t"]) else math.nan,
            "time_share": {k: (v / total if total > 0 else 0.0) for k, v in self.time_s.items()},
            "time_s": dict(self.time_s),
            "wall_time_s": self.wall_time_s,
            "real_time_factor": self.flight_time_s / self.wall_time_s if self.wall_time_s > 0 else math.nan,
        }


def _snapshot(t: float, grid, plan: Plan, true_xy, est_xy, cell_m: float = 0.05) -> Snapshot:
    pooled, x0, y0, cell = grid.pooled_counts(cell_m)
    field_xy = plan.field.states[:, :2].copy() if plan.field is not None else np.zeros((0, 2))
    return Snapshot(t, pooled, x0, y0, cell, plan.waypoints.copy(), field_xy, np.array(true_xy),
                    np.array(est_xy), plan.status)


def fly_mission(world, start: Pose2, goal, settings: Settings | None = None, seed: int = 0,
                progress: Callable[[float, str], None] | None = None) -> MissionResult:
    """Flies from ``start`` (the known start pose) to ``goal`` (x, y) in ``world``, unknown to
    the vehicle. One seed gives one flight, bit for bit."""
    settings = settings or Settings()
    m, cs = settings.mission, settings.control
    dt = cs.step_s
    if abs(settings.laser.rate_hz * dt - round(settings.laser.rate_hz * dt)) > 1e-9:
        raise ValueError(f"laser.rate_hz ({settings.laser.rate_hz}) must give a whole number of scans per command step of {dt} s")
    slam_every = round(1.0 / (m.slam_rate_hz * dt))
    if slam_every < 1 or abs(slam_every * m.slam_rate_hz * dt - 1.0) > 1e-9:
        raise ValueError(f"mission.slam_rate_hz ({m.slam_rate_hz}) must divide the command rate ({1 / dt:g} Hz)")
    goal = (float(goal[0]), float(goal[1]))
    radius = settings.vehicle.radius_m
    rng = np.random.default_rng(seed)
    wall0 = time.perf_counter()
    timers = {"slam": 0.0, "planning": 0.0, "control": 0.0, "sim": 0.0}

    sim = Simulator(world, settings, start, rng)
    ivs = InverseSimulation(settings.vehicle, cs, sim.helicopter)
    ivs.reset()
    kalman = (m.kalman_position_noise_m, m.kalman_velocity_noise_mps, m.kalman_match_floor_m, m.kalman_prior_floor_m) \
        if m.position_filter == "kalman" else None
    est = OnboardEstimate(ivs.helicopter, sim.state, cs.substeps, m.velocity_gain, kalman)  # the start is known

    def fuse_match(match) -> Pose2:  # what the scan alone says of the position, fused with the prediction
        return est.correct_kalman(*match.scan_measurement(settings.slam.matcher.prior_points))
    slam = Slam(settings.slam, settings.grid)
    planner = PathPlanner(settings.planner, radius + m.safety_margin_m, rotor_radius_m=radius)
    try:
        optimal = optimal_length(world, (start.x, start.y), goal, radius)
    except NoPathError:
        optimal = math.nan

    t0 = time.perf_counter()
    slam.update(sim.scan(), start)  # (IV) at t = 0: the known start seeds the map ...
    for _ in range(m.preflight_scans):  # ... with the scans taken at rest before take-off
        slam.add_seed_scan(sim.scan())
    timers["slam"] += time.perf_counter() - t0
    slam_t, slam_est, slam_true, slam_ok = [0.0], [(start.x, start.y, start.psi)], [(start.x, start.y, start.psi)], [True]

    command = ivs.trim.controls.copy()
    reference = ref_.hover(0.0, dt, (start.x, start.y), start.psi, m.altitude_m, duration_s=0.0)
    pending_turn: float | None = None
    recovering, matches_in_row, last_match_t = False, 0, 0.0
    replan_now, next_plan_t, last_plan_t, hovers = True, 0.0, 0.0, 0
    outcome, reason = "timeout", f"not at the goal after {m.max_time_s:g} s"
    rows: list[tuple] = []
    snapshots: list[Snapshot] = []
    true_track: list[tuple[float, float]] = [(start.x, start.y)]
    est_track: list[tuple[float, float]] = [(start.x, start.y)]
    plan: Plan | None = None
    steps = int(round(m.max_time_s / dt))

    def begin(new: ref_.Reference) -> ref_.Reference:
        nonlocal hovers
        if new.regime == "hover" and reference.regime != "hover":
            hovers += 1
        return new

    for k in range(steps):
        t = k * dt
        pose, speed = est.pose, float(np.hypot(*est.velocity[:2]))
        here = (pose.x, pose.y)
        # (I) Plan when a cycle is due or the way is blocked; regimes follow from the modules.
        t_plan = time.perf_counter()
        if reference.regime == "to-hover" and t >= reference.end_s:
            if pending_turn is not None:
                reference, pending_turn = ref_.turn(t, dt, here, pose.psi, pending_turn, math.radians(m.turn_rate_deg_s), m.altitude_m), None
            else:
                reference = begin(ref_.hover(t, dt, here, pose.psi, m.altitude_m))
        elif reference.regime == "turn" and t >= reference.end_s:
            reference = begin(ref_.hover(t, dt, here, float(reference.heading[-1]), m.altitude_m, duration_s=0.2))
            replan_now = True
        due = reference.regime in ("flight", "resume") and (t >= next_plan_t or t >= reference.end_s)
        settled = reference.regime == "hover" and not recovering and t >= reference.end_s
        if not recovering and (replan_now or due or settled):
            plan = planner.step(slam.grid, pose, goal, speed)
            replan_now, next_plan_t, last_plan_t = False, t + 1.0 / m.planner_rate_hz, t
            if not snapshots or plan.status != "flying" or t - snapshots[-1].time_s >= 2.0:  # flight.png picks three
                t_snap = time.perf_counter()  # the figure's record, not the planner's work
                snapshots.append(_snapshot(t, slam.grid, plan, true_track, est_track))
                t_plan += time.perf_counter() - t_snap
            if plan.status in ("reached", "unreachable"):
                outcome, reason = plan.status, plan.reason
                if plan.status == "unreachable":
                    reason += f"; {_explored_m2(slam.grid):.1f} m^2 of the building seen"
                timers["planning"] += time.perf_counter() - t_plan
                break
            if plan.status == "turn":
                if speed > m.hover_speed_mps:
                    reference, pending_turn = ref_.stop(t, dt, here, est.velocity, pose.psi, m.stop_decel_mps2, m.altitude_m), plan.turn_to
                else:
                    reference = ref_.turn(t, dt, here, pose.psi, plan.turn_to, math.radians(m.turn_rate_deg_s), m.altitude_m)
            else:
                path = plan.field.states
                end = path[-1]
                gap = math.hypot(plan.waypoint[0] - end[0], plan.waypoint[1] - end[1])
                if gap > 0.01:  # the particle stops short of its goal; the vehicle flies on to it
                    n = int(math.ceil(gap / (0.5 * settings.planner.max_speed_mps * settings.planner.dt_s)))
                    f = np.linspace(0.0, 1.0, n + 1)[1:, None]
                    tail = np.column_stack((end[:2] + f * (np.array(plan.waypoint) - end[:2]), np.full((n, 1), end[2]),
                                            np.full((n, 1), 0.5 * settings.planner.max_speed_mps)))
                    path = np.vstack((path, tail))
                reference = ref_.follow_path(t, dt, path, settings.planner.dt_s, here, est.velocity,
                                             pose.psi, m.blend_s, m.altitude_m, m.stop_decel_mps2)
        timers["planning"] += time.perf_counter() - t_plan

        # (II) The inverse simulation: controls that fly the reference from the estimate.
        t_ctl = time.perf_counter()
        ahead = t + cs.horizon_steps * dt
        want_pos, want_vel, want_psi = reference.at(ahead)
        target = tracking_target(position(est.state), est.velocity, want_pos, want_vel, want_psi,
                                 cs.horizon_steps * dt, cs.position_time_s)
        target[3] = pose.psi + wrap_angle(target[3] - pose.psi)
        step = ivs.step(est.state, command, target)
        command = step.controls
        timers["control"] += time.perf_counter() - t_ctl

        # (III) The true vehicle flies them, disturbed.
        t_sim = time.perf_counter()
        done = sim.step(command, dt)
        truth = sim.pose
        timers["sim"] += time.perf_counter() - t_sim
        t_ctl = time.perf_counter()
        est.predict(command, dt)
        est.sense(sim.inertial())
        timers["control"] += time.perf_counter() - t_ctl
        if done.collision is not None:
            rows.append(_row(t + dt, sim, est, command, done, reference.regime, False, world, radius))
            outcome, reason = "collision", f"the rotor disc touched a wall at ({done.collision[0]:.2f}, {done.collision[1]:.2f}) at t = {t + dt:.1f} s"
            break

        # (IV) SLAM at its rate: the estimate is the guess; a good match corrects it.
        matched = None
        if (k + 1) % slam_every == 0:
            t_slam = time.perf_counter()
            scan = sim.scan()
            guess = est.pose
            since = t + dt - last_match_t  # s since the last good match
            gate = m.innovation_gate_m + m.innovation_gate_growth_mps * since
            if est.cov is not None:
                # Kalman: the predicted covariance is the match's prior, and the match fused with
                # the prediction is the estimate and where the scan enters the map.
                guess_cov, fuse = est.prior_cov(), fuse_match
            else:
                # The prediction as the match's prior: its error grows as a random walk since the last match.
                periods = max(1.0, since * m.slam_rate_hz)
                guess_cov = m.prediction_std_m ** 2 * periods * np.eye(2) if m.prediction_std_m > 0 else None
                fuse = None
            estimate = slam.update(scan, guess, gate if m.innovation_gate_m > 0 else None, guess_cov, fuse)
            timers["slam"] += time.perf_counter() - t_slam
            matched = estimate.matched
            slam_t.append(t + dt)
            slam_est.append((estimate.pose.x, estimate.pose.y, estimate.pose.psi))
            slam_true.append((truth.x, truth.y, truth.psi))
            slam_ok.append(matched)
            t_ctl = time.perf_counter()
            if matched:
                if est.cov is None:  # alpha-beta (the Kalman filter fused the match in slam.update)
                    est.correct(estimate.pose, slam_every * dt, estimate.match.scan_share() if estimate.match else None)
                last_match_t, matches_in_row = t + dt, matches_in_row + 1
            else:
                matches_in_row = 0
                if not recovering:  # SLAM lost the pose: slow to hover and rescan
                    recovering = True
                    p = est.pose
                    reference = ref_.stop(t + dt, dt, (p.x, p.y), est.velocity, p.psi, m.stop_decel_mps2, m.altitude_m)
                    pending_turn = None
            if recovering and matches_in_row >= m.recover_matches and reference.regime == "hover":
                recovering, replan_now = False, True
            timers["control"] += time.perf_counter() - t_ctl
            if t + dt - last_match_t > m.lost_after_s:
                rows.append(_row(t + dt, sim, est, command, done, reference.regime, matched, world, radius))
                outcome, reason = "lost", f"SLAM has not matched a scan for {m.lost_after_s:g} s (since t = {last_match_t:.1f} s)"
                break
            # The way ahead checked against the obstacles the scan added.
            if reference.regime in ("flight", "resume") and not recovering and not plan.crawl and t + dt >= last_plan_t + 0.5:
                ahead_xy = reference.remaining_xy(t + dt)
                if len(ahead_xy) > 1 and not path_clear(slam.grid, ahead_xy, radius + m.safety_margin_m - settings.planner.map_noise_m):
                    replan_now = True
        rows.append(_row(t + dt, sim, est, command, done, reference.regime, matched, world, radius))
        true_track.append((truth.x, truth.y))
        est_track.append((est.pose.x, est.pose.y))
        if progress and (k + 1) % 10 == 0:
            progress(t + dt, reference.regime)

    # The last picture: the map and the plan as the flight ended.
    if plan is not None:
        snapshots.append(_snapshot(rows[-1][0] if rows else 0.0, slam.grid, plan, true_track, est_track))
    telemetry = _columns(rows)
    return MissionResult(outcome, reason, world.name, start, goal, telemetry, np.array(slam_t), np.array(slam_est),
                         np.array(slam_true), np.array(slam_ok, dtype=bool), planner.replans, planner.blocked_replans, hovers, timers,
                         time.perf_counter() - wall0, optimal, slam.grid, _explored_m2(slam.grid), snapshots)


def _explored_m2(grid) -> float:
    """Area of the map's hit cells' bounding box, m^2: how much of the building was seen."""
    b = grid.bounds
    return 0.0 if b is None else float((b[2] - b[0]) * (b[3] - b[1]))


TELEMETRY_COLUMNS: tuple[str, ...] = (
    "t", "x", "y", "z", "psi", "vx", "vy", "vz", "phi", "theta",
    "x_est", "y_est", "z_est", "psi_est", "vx_est", "vy_est",
    *CONTROL_NAMES, *(f"{n}_applied" for n in CONTROL_NAMES),
    "regime", "slam_matched", "wind_x", "wind_y", "wind_z", "clearance_m",
)


def _row(t, sim: Simulator, est: OnboardEstimate, command, done, regime: str, matched, world, radius: float) -> tuple:
    s = sim.state
    p, v = position(s), velocity(s)
    pe, ve = position(est.state), est.velocity
    clearance = float(world.nearest_distance(np.array([p[0]]), np.array([p[1]]))[0]) - radius
    flag = -1 if matched is None else int(matched)  # -1: no SLAM update this step
    return (t, *p, heading(s), *v, s[8], s[7], *pe, heading(est.state), ve[0], ve[1],
            *command, *done.applied, regime, flag, *done.wind, clearance)


def _columns(rows: list[tuple]) -> dict[str, np.ndarray]:
    if not rows:
        return {c: np.zeros(0) for c in TELEMETRY_COLUMNS}
    cols = list(zip(*rows))
    out = {}
    for name, values in zip(TELEMETRY_COLUMNS, cols):
        out[name] = np.array(values, dtype=object if name == "regime" else float)
    out["slam_matched"] = out["slam_matched"].astype(int)
    return out


__all__ = ["MissionResult", "OUTCOMES", "Snapshot", "TELEMETRY_COLUMNS", "TIMING_FIELDS", "fly_mission"]
