"""The mission: the paper's whole system in closed loop (its Fig. 1 and 2), assembled from parts.

Each command step (0.1 s): (I) when a cycle is due, or new obstacles block the way, the
planner plans on the SLAM map from the estimated pose, and the flight regime and its
reference follow from what it reports; (II) the inverse simulation computes the commands
that fly the reference from the onboard estimate; (III) the simulator flies them on the
true, disturbed vehicle; (IV) at the SLAM rate, the new scan is matched against the map
from the estimate, the match is fused with the estimate, and a good match enters the map.
The onboard parts never see the truth; the simulator's truth is only recorded.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from rotornav.config import Settings
from rotornav.control import reference as ref_
from rotornav.control.estimator import OnboardEstimate
from rotornav.control.inverse_simulation import InverseSimulation, tracking_target
from rotornav.evaluation import optimal_length
from rotornav.geometry import Pose2, wrap_angle
from rotornav.planning.field import path_clear
from rotornav.planning.planner import PathPlanner, Plan
from rotornav.recorder import OUTCOMES, TELEMETRY_COLUMNS, TIMING_FIELDS, MissionResult, Recorder, Snapshot, explored_m2
from rotornav.sim.simulator import Simulator, SimStep
from rotornav.slam.global_slam import GlobalSlam
from rotornav.slam.slam import Slam
from rotornav.vehicle.model import Helicopter, position


class Planner(Protocol):
    """What the mission asks of a planner: one cycle from the estimated pose on the SLAM map."""

    def step(self, grid, pose: Pose2, goal: tuple[float, float], speed_mps: float) -> Plan: ...


@dataclass
class Parts:
    """The parts a mission flies with. Any may be a user's own with the same methods."""

    slam: Slam | GlobalSlam          # match(scan, guess, gate, cov), integrate(scan, pose, match), grid
    planner: Planner                 # step(grid, pose, goal, speed_mps) -> Plan
    controller: InverseSimulation    # step(state, previous controls, target) -> .controls; .trim
    estimator: OnboardEstimate       # pose, velocity, state; predict, sense, correct, correct_kalman
    simulator: Simulator             # the truth: step(command, dt_s), scan(), inertial(), pose, state


def default_parts(world, start: Pose2, settings: Settings, rng: np.random.Generator) -> Parts:
    """The paper's parts, built from ``settings``; the simulator draws from ``rng``."""
    m, radius = settings.mission, settings.vehicle.radius_m
    simulator = Simulator(world, settings, start, rng)
    controller = InverseSimulation(settings.vehicle, settings.control, Helicopter(settings.vehicle))
    controller.reset()
    kalman = (m.kalman_position_noise_m, m.kalman_velocity_noise_mps, m.kalman_match_floor_m, m.kalman_prior_floor_m) \
        if m.position_filter == "kalman" else None
    # The start is known: the estimate begins at the true state.
    estimator = OnboardEstimate(controller.helicopter, simulator.state, settings.control.substeps, m.velocity_gain, kalman)
    planner = PathPlanner(settings.planner, radius + m.safety_margin_m, rotor_radius_m=radius)
    # slam.graph.submap_scans > 0: global SLAM (submaps, closures, the pose graph); else the paper's one map.
    slam = GlobalSlam(settings.slam, settings.grid) if settings.slam.graph.submap_scans > 0 else Slam(settings.slam, settings.grid)
    return Parts(slam, planner, controller, estimator, simulator)


class Mission:
    """One flight from ``start`` (the known start pose) to ``goal`` (x, y) in ``world``, which
    only the simulator and the recorder read. ``run`` flies it; one method per phase."""

    def __init__(self, parts: Parts, world, start: Pose2, goal, settings: Settings | None = None,
                 progress: Callable[[float, str], None] | None = None, keep_scans: bool = False) -> None:
        self.settings = settings = settings or Settings()
        self.parts, self.world, self.start, self.progress = parts, world, start, progress
        self.goal = (float(goal[0]), float(goal[1]))
        m, self.dt_s = settings.mission, settings.control.step_s
        if abs(settings.laser.rate_hz * self.dt_s - round(settings.laser.rate_hz * self.dt_s)) > 1e-9:
            raise ValueError(f"laser.rate_hz ({settings.laser.rate_hz}) must give a whole number of scans per command step of {self.dt_s} s")
        self.slam_every = round(1.0 / (m.slam_rate_hz * self.dt_s))
        if self.slam_every < 1 or abs(self.slam_every * m.slam_rate_hz * self.dt_s - 1.0) > 1e-9:
            raise ValueError(f"mission.slam_rate_hz ({m.slam_rate_hz}) must divide the command rate ({1 / self.dt_s:g} Hz)")
        self.record = Recorder(world, start, settings.vehicle.radius_m, keep_scans)  # keep_scans: for a bag of the flight
        self.optimal_length_m = optimal_length(world, (start.x, start.y), self.goal, settings.vehicle.radius_m)
        self.command_ = parts.controller.trim.controls.copy()
        self.reference = ref_.hover(0.0, self.dt_s, (start.x, start.y), start.psi, m.altitude_m, duration_s=0.0)
        self.plan_: Plan | None = None
        self.pending_turn: float | None = None       # a turn in hover to fly once the stop ends, rad
        self.recovering = False                      # SLAM lost the pose: hover until it matches again
        self.matches_in_row, self.last_match_t = 0, 0.0
        self.replan_now, self.next_plan_t, self.last_plan_t = True, 0.0, 0.0
        self.replans = self.replans_blocked = self.hovers = 0
        self.outcome: str | None = None
        self.reason = ""

    @classmethod
    def default(cls, world, start: Pose2, goal, settings: Settings | None = None, seed: int = 0,
                progress: Callable[[float, str], None] | None = None, keep_scans: bool = False) -> Mission:
        """The paper's mission with every part built from ``settings``; one seed, one flight."""
        settings = settings or Settings()
        return cls(default_parts(world, start, settings, np.random.default_rng(seed)), world, start, goal, settings, progress,
                   keep_scans)

    def run(self) -> MissionResult:
        """The paper's cycle, a command step at a time, until the goal, a fault or the time limit."""
        self.seed_map()                                           # (IV) at t = 0: the known start seeds the map
        for k in range(int(round(self.settings.mission.max_time_s / self.dt_s))):
            t = k * self.dt_s
            if self.plan(t):                                      # (I) plan when due or blocked; the regime follows
                break
            self.command(t)                                       # (II) the controls that fly the reference
            step = self.fly(t)                                    # (III) the true vehicle flies them, disturbed
            due = (k + 1) % self.slam_every == 0 and step.collision is None
            matched = self.sense_and_correct(t + self.dt_s) if due else None  # (IV) match, fuse, map
            self.record_step(t + self.dt_s, step, matched, report=(k + 1) % 10 == 0)
            if self.outcome is not None:                          # a collision, or the pose lost
                break
        return self.finish()

    def seed_map(self) -> None:
        """The known start pose seeds the map, with the scans taken at rest before take-off
        (none when the first scan saw nothing: then the first scan that sees seeds it)."""
        slam, sim = self.parts.slam, self.parts.simulator
        with self.record.timed("slam"):
            slam.integrate(sim.scan(), self.start)
            if slam.grid.empty:
                return  # a blind start (a blackout at t = 0): the first scan with returns will seed the map
            for _ in range(self.settings.mission.preflight_scans):
                slam.add_seed_scan(sim.scan())

    def plan(self, t: float) -> bool:
        """(I) The regime's own ends; then, when a cycle is due, the way was blocked or a hover
        has settled, a plan and the reference that flies it. True when the mission ends here
        (the goal reached, or out of reach)."""
        est, m = self.parts.estimator, self.settings.mission
        with self.record.timed("planning"):
            pose, speed = est.pose, float(np.hypot(*est.velocity[:2]))
            self._regime_ends(t, pose)
            regime = self.reference.regime
            due = regime in ("flight", "resume") and (t >= self.next_plan_t or t >= self.reference.end_s)
            settled = regime == "hover" and not self.recovering and t >= self.reference.end_s
            if self.recovering or not (self.replan_now or due or settled):
                return False
            plan = self.plan_ = self.parts.planner.step(self.parts.slam.grid, pose, self.goal, speed)
            if plan.replanned and plan.status in ("flying", "turn"):
                self.replans += 1
                self.replans_blocked += plan.blocked
            self.replan_now, self.next_plan_t, self.last_plan_t = False, t + 1.0 / m.planner_rate_hz, t
            with self.record.timed("planning", sign=-1.0):  # the figure's record, not the planner's work
                self.record.snapshot(t, self.parts.slam.grid, plan)
            if plan.status in ("reached", "unreachable"):
                self.outcome, self.reason = plan.status, plan.reason
                if plan.status == "unreachable":
                    self.reason += f"; {explored_m2(self.parts.slam.grid):.1f} m^2 of the building seen"
                return True
            self.reference = self._turn(t, pose, speed, plan.turn_to) if plan.status == "turn" else self._follow(t, pose, plan)
        return False

    def command(self, t: float) -> None:
        """(II) The inverse simulation: the controls that fly the reference from the estimate."""
        est, cs = self.parts.estimator, self.settings.control
        with self.record.timed("control"):
            horizon_s = cs.horizon_steps * self.dt_s
            want_pos, want_vel, want_psi = self.reference.at(t + horizon_s)
            target = tracking_target(position(est.state), est.velocity, want_pos, want_vel, want_psi,
                                     horizon_s, cs.position_time_s)
            psi = est.pose.psi
            target[3] = psi + wrap_angle(target[3] - psi)
            self.command_ = self.parts.controller.step(est.state, self.command_, target).controls

    def fly(self, t: float) -> SimStep:
        """(III) The true vehicle flies the controls for one step, disturbed; the onboard model
        predicts the same step and the stabiliser's sensing corrects it. A touch of a wall ends
        the mission."""
        sim, est = self.parts.simulator, self.parts.estimator
        with self.record.timed("sim"):
            step = sim.step(self.command_, self.dt_s)
        with self.record.timed("control"):
            est.predict(self.command_, self.dt_s)
            est.sense(sim.inertial())
        if step.collision is not None:
            x, y = step.collision
            self.outcome = "collision"
            self.reason = f"the rotor disc touched a wall at ({x:.2f}, {y:.2f}) at t = {t + self.dt_s:.1f} s"
        return step

    def sense_and_correct(self, t: float) -> bool:
        """(IV) The scan at ``t`` matched from the estimate, the match fused with the estimate,
        a good match into the map; a failed match starts a recovery (stop and rescan), and a
        long run of them loses the pose. Then the way ahead is checked against what the scan
        added. Returns whether the scan matched."""
        slam, est, m = self.parts.slam, self.parts.estimator, self.settings.mission
        kalman, moves = est.cov is not None, getattr(slam, "map_moves", 0)  # a SLAM that closes loops counts its map's moves
        with self.record.timed("slam"):
            scan, guess, since = self.parts.simulator.scan(), est.pose, t - self.last_match_t
            gate = m.innovation_gate_m + m.innovation_gate_growth_mps * since if m.innovation_gate_m > 0 else None
            match = slam.match(scan, guess, gate, est.prior_cov() if kalman else self._random_walk_cov(since))
            pose = match.pose
            if kalman and match.good and match.result is not None:
                # The match fused with the prediction is the estimate, and where the scan enters the map.
                pose = est.correct_kalman(*match.result.scan_measurement(self.settings.slam.matcher.prior_points))
            estimate = slam.integrate(scan, pose, match)
        self.replan_now |= getattr(slam, "map_moves", 0) != moves  # a closure moved the map: plan on the moved one
        self.record.slam(t, estimate.pose, self.parts.simulator.pose, estimate.matched, scan)
        with self.record.timed("control"):
            if estimate.matched and not kalman:  # alpha-beta: the pose sets the position
                est.correct(estimate.pose, self.slam_every * self.dt_s, estimate.match.scan_share() if estimate.match else None)
            self._recovery(t, estimate.matched)
        if t - self.last_match_t > m.lost_after_s:
            self.outcome = "lost"
            self.reason = f"SLAM has not matched a scan for {m.lost_after_s:g} s (since t = {self.last_match_t:.1f} s)"
            return estimate.matched
        with self.record.timed("planning"):
            self._check_way(t)
        return estimate.matched

    def record_step(self, t: float, step: SimStep, matched: bool | None, report: bool) -> None:
        """The step's telemetry row; while flying on, the tracks and (with ``report``) the progress."""
        sim, est = self.parts.simulator, self.parts.estimator
        _, want_vel, want_psi = self.reference.at(t)
        self.record.row(t, sim.state, est.state, self.command_, step, self.reference.regime,
                        False if step.collision is not None else matched, (want_vel, want_psi))
        if self.outcome is None:
            self.record.track(sim.pose, est.pose)
            if self.progress and report:
                self.progress(t, self.reference.regime)

    def finish(self) -> MissionResult:
        """The last picture (the map and the plan as the flight ended) and the result."""
        if self.plan_ is not None:
            rows = self.record.rows
            self.record.snapshot(rows[-1][0] if rows else 0.0, self.parts.slam.grid, self.plan_, force=True)
        if self.outcome is None:
            self.outcome, self.reason = "timeout", f"not at the goal after {self.settings.mission.max_time_s:g} s"
        slam = self.parts.slam
        return self.record.result(self.outcome, self.reason, self.goal, self.replans, self.replans_blocked, self.hovers,
                                  self.optimal_length_m, slam.grid, slam.summary() if isinstance(slam, GlobalSlam) else None)

    # The phases' parts.

    def _regime_ends(self, t: float, pose: Pose2) -> None:
        """A stop ends in the turn that waits for it, or in a hover; a turn ends in a short
        hover and a new plan."""
        m, ref = self.settings.mission, self.reference
        here = (pose.x, pose.y)
        if ref.regime == "to-hover" and t >= ref.end_s:
            if self.pending_turn is not None:
                self.reference = ref_.turn(t, self.dt_s, here, pose.psi, self.pending_turn,
                                           math.radians(m.turn_rate_deg_s), m.altitude_m)
                self.pending_turn = None
            else:
                self._hover(ref_.hover(t, self.dt_s, here, pose.psi, m.altitude_m))
        elif ref.regime == "turn" and t >= ref.end_s:
            self._hover(ref_.hover(t, self.dt_s, here, float(ref.heading[-1]), m.altitude_m, duration_s=0.2))
            self.replan_now = True

    def _hover(self, hover: ref_.Reference) -> None:
        """Begins a hover (counted when it follows another regime)."""
        self.hovers += self.reference.regime != "hover"
        self.reference = hover

    def _turn(self, t: float, pose: Pose2, speed: float, turn_to: float) -> ref_.Reference:
        """A turn in hover to ``turn_to`` (rad), after a stop when the vehicle is moving."""
        m, est = self.settings.mission, self.parts.estimator
        if speed > m.hover_speed_mps:
            self.pending_turn = turn_to
            return ref_.stop(t, self.dt_s, (pose.x, pose.y), est.velocity, pose.psi, m.stop_decel_mps2, m.altitude_m)
        return ref_.turn(t, self.dt_s, (pose.x, pose.y), pose.psi, turn_to, math.radians(m.turn_rate_deg_s), m.altitude_m)

    def _follow(self, t: float, pose: Pose2, plan: Plan) -> ref_.Reference:
        """The reference along the plan's field trajectory, on to its waypoint when the
        particle stopped short of it."""
        m, p = self.settings.mission, self.settings.planner
        path, end = plan.field.states, plan.field.states[-1]
        gap = math.hypot(plan.waypoint[0] - end[0], plan.waypoint[1] - end[1])
        if gap > 0.01:
            n = int(math.ceil(gap / (0.5 * p.max_speed_mps * p.dt_s)))
            f = np.linspace(0.0, 1.0, n + 1)[1:, None]
            tail = np.column_stack((end[:2] + f * (np.array(plan.waypoint) - end[:2]), np.full((n, 1), end[2]),
                                    np.full((n, 1), 0.5 * p.max_speed_mps)))
            path = np.vstack((path, tail))
        return ref_.follow_path(t, self.dt_s, path, p.dt_s, (pose.x, pose.y), self.parts.estimator.velocity,
                                pose.psi, m.blend_s, m.altitude_m, m.stop_decel_mps2)

    def _random_walk_cov(self, since_s: float):
        """Without the Kalman filter, the match's prior: the prediction's error grows as a
        random walk since the last match (None without ``prediction_std_m``)."""
        m = self.settings.mission
        periods = max(1.0, since_s * m.slam_rate_hz)
        return m.prediction_std_m ** 2 * periods * np.eye(2) if m.prediction_std_m > 0 else None

    def _recovery(self, t: float, matched: bool) -> None:
        """A failed match slows the vehicle to a hover to rescan; enough good ones in a row in
        that hover end the recovery and call for a plan."""
        m = self.settings.mission
        if matched:
            self.last_match_t, self.matches_in_row = t, self.matches_in_row + 1
        else:
            self.matches_in_row = 0
            if not self.recovering:
                self.recovering, self.pending_turn = True, None
                p, v = self.parts.estimator.pose, self.parts.estimator.velocity
                self.reference = ref_.stop(t, self.dt_s, (p.x, p.y), v, p.psi, m.stop_decel_mps2, m.altitude_m)
        if self.recovering and self.matches_in_row >= m.recover_matches and self.reference.regime == "hover":
            self.recovering, self.replan_now = False, True

    def _check_way(self, t: float) -> None:
        """The way ahead checked against the obstacles the scan added: a plan is due when they block it."""
        m, ref = self.settings.mission, self.reference
        if ref.regime not in ("flight", "resume") or self.recovering or self.plan_.crawl or t < self.last_plan_t + 0.5:
            return
        ahead_xy = ref.remaining_xy(t)
        clearance = self.settings.vehicle.radius_m + m.safety_margin_m - self.settings.planner.map_noise_m
        if len(ahead_xy) > 1 and not path_clear(self.parts.slam.grid, ahead_xy, clearance):
            self.replan_now = True


def fly_mission(world, start: Pose2, goal, settings: Settings | None = None, seed: int = 0,
                progress: Callable[[float, str], None] | None = None, keep_scans: bool = False) -> MissionResult:
    """Flies from ``start`` (the known start pose) to ``goal`` (x, y) in ``world``, unknown to
    the vehicle, with the default parts. One seed gives one flight, bit for bit; ``keep_scans``
    keeps each SLAM update's scan and a map snapshot at every planning cycle (for a bag)."""
    return Mission.default(world, start, goal, settings, seed, progress, keep_scans).run()


__all__ = ["Mission", "MissionResult", "OUTCOMES", "Parts", "Planner", "Snapshot", "TELEMETRY_COLUMNS",
           "TIMING_FIELDS", "default_parts", "fly_mission"]
