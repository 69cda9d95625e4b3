"""ADS-33 mission-task elements for a MAV: the slalom and the pirouette (the paper's eqs. 9
to 11, with the corrections of DESIGN.md), flown by inverse simulation on the nonlinear model.

Sizes are Froude-scaled from the full-size ADS-33E-PRF courses by the ratio of rotor radii,
0.276 m / 8.18 m (a UH-60A's) = 0.0337: lengths x 0.0337, speeds and times x 0.184. All
positions are in rotornav's earth frame (x east, y north, z up), headings counter-clockwise
from x, in m, m/s and rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rotornav.config import CONTROL_NAMES, PirouetteSettings, Settings, SlalomSettings
from rotornav.control.inverse_simulation import InverseSimulation, tracking_target
from rotornav.control.reference import smooth_step, smooth_step_integral
from rotornav.geometry import Pose2, wrap_angle
from rotornav.sim.disturbances import Disturbances
from rotornav.sim.simulator import Simulator
from rotornav.vehicle.model import heading, position, velocity

MANEUVERS: tuple[str, ...] = ("slalom", "pirouette")
ALTITUDE_M = 1.0  # height of both courses above the floor, m


@dataclass
class Trajectory:
    """Desired positions (n, 3), velocities (n, 3) and headings (n,) at times t (n,)."""

    name: str
    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    heading: np.ndarray
    start: int          # index of the manoeuvre's first sample (after the lead-in)
    end: int            # index of its last sample (before the lead-out)
    center: tuple[float, float] | None = None  # pirouette only


def slalom(s: SlalomSettings, step_s: float) -> Trajectory:
    """The slalom of eq. 9 (corrected: the last term is -2 xi^7): x = V t, and
    y = -(d/8) xi^3 (3 - xi)^3 (3 - 2 xi) with xi = V t / L from 0 to 3, so the path passes
    y = -d at x = L and +d at x = 2L with zero y, slope and curvature at both ends. The
    heading follows the path, psi = atan(dy/dx); straight trim flight before and after."""
    V, d, L = s.speed_mps, s.offset_m, s.length_m
    duration = 3.0 * L / V
    t = np.arange(0.0, s.lead_s * 2 + duration + 1e-9, step_s)
    xi = np.clip(V * (t - s.lead_s) / L, 0.0, 3.0)
    y = -(d / 8.0) * xi**3 * (3 - xi) ** 3 * (3 - 2 * xi)
    eta = (d / 8.0) * (-243 * xi**2 + 540 * xi**3 - 405 * xi**4 + 126 * xi**5 - 14 * xi**6)  # dy/dxi
    x = V * (t - s.lead_s)
    pos = np.column_stack((x, y, np.full_like(t, ALTITUDE_M)))
    vel = np.column_stack((np.full_like(t, V), (V / L) * eta, np.zeros_like(t)))
    psi = np.arctan2(eta, L)
    start = int(np.searchsorted(t, s.lead_s - 1e-9))
    end = int(np.searchsorted(t, s.lead_s + duration + 1e-9)) - 1
    return Trajectory("slalom", t, pos, vel, psi, start, end)


def pirouette(s: PirouetteSettings, step_s: float) -> Trajectory:
    """The pirouette of eqs. 10 and 11 (corrected): from hover on a circle of radius R with
    the nose on its centre, a lateral flight once round at speed V with smooth-step
    acceleration and deceleration, V s(xi) and V (1 - s(xi)), xi = t / t_trans, and back to
    hover. The angle round the circle grows at V / R and the nose stays on the centre,
    psi = -gamma alpha; gamma = +1 is clockwise seen from above."""
    R, V, tt, g = s.radius_m, s.speed_mps, s.transition_s, s.direction
    circle = 2.0 * math.pi * R
    if V * tt > circle:
        raise ValueError(f"pirouette: speed x transition time ({V * tt:.2f} m) exceeds the circle ({circle:.2f} m)")
    duration = tt + circle / V  # both transitions cover V tt / 2 each
    t = np.arange(0.0, s.lead_s * 2 + duration + 1e-9, step_s)
    tau = np.clip(t - s.lead_s, 0.0, duration)
    decel = duration - tt
    arc = np.where(tau < tt, V * tt * smooth_step_integral(np.clip(tau / tt, 0, 1)),
                   V * tt / 2 + V * (np.minimum(tau, decel) - tt))
    late = np.clip((tau - decel) / tt, 0.0, 1.0)
    arc = np.where(tau > decel, V * tt / 2 + V * (decel - tt) + V * tt * (late - smooth_step_integral(late)), arc)
    speed = np.where(tau < tt, V * smooth_step(np.clip(tau / tt, 0, 1)), V)
    speed = np.where(tau > decel, V * (1 - smooth_step(late)), speed)
    alpha = arc / R
    pos = np.column_stack((R - R * np.cos(alpha), g * R * np.sin(alpha), np.full_like(t, ALTITUDE_M)))
    vel = np.column_stack((speed * np.sin(alpha), g * speed * np.cos(alpha), np.zeros_like(t)))
    start = int(np.searchsorted(t, s.lead_s - 1e-9))
    end = int(np.searchsorted(t, s.lead_s + duration + 1e-9)) - 1
    return Trajectory("pirouette", t, pos, vel, -g * alpha, start, end, center=(R, 0.0))


def trajectory(name: str, settings: Settings) -> Trajectory:
    """The desired trajectory of a manoeuvre by name, sampled at the command step."""
    if name == "slalom":
        return slalom(settings.maneuver.slalom, settings.control.step_s)
    if name == "pirouette":
        return pirouette(settings.maneuver.pirouette, settings.control.step_s)
    raise ValueError(f"unknown manoeuvre {name!r}; choose from {', '.join(MANEUVERS)}")


@dataclass
class Flight:
    """A flown manoeuvre: per command step k (n samples), the model state at t_k, the
    controls computed for [t_k, t_k+1] and those applied after noise and the limiter (rad),
    and the wind (rotornav frame, m/s). The last sample has no controls (NaN)."""

    trajectory: Trajectory
    states: np.ndarray
    commanded: np.ndarray
    applied: np.ndarray
    wind: np.ndarray
    saturation: list[tuple[float, str]] = field(default_factory=list)  # (time, control) held at a limit
    iterations: np.ndarray | None = None
    stopped: str | None = None  # why the flight ended early, if it did

    def table(self) -> dict[str, np.ndarray]:  # units: MANEUVER_UNITS
        """The flight as the columns of maneuver.csv: time; desired and obtained position,
        velocity and heading (rotornav frame); computed and applied commands; attitudes
        (roll phi > 0 right side down, pitch theta > 0 nose up); flapping; wind. SI, rad."""
        n, traj, s = len(self.states), self.trajectory, self.states
        pos = np.array([position(x) for x in s])
        vel = np.array([velocity(x) for x in s])
        cols = {"t": traj.t[:n]}
        for i, axis in enumerate("xyz"):
            cols[f"{axis}_des"] = traj.position[:n, i]
        cols["psi_des"] = traj.heading[:n]
        for i, axis in enumerate("xyz"):
            cols[axis] = pos[:, i]
        cols["psi"] = np.array([heading(x) for x in s])
        for i, axis in enumerate("xyz"):
            cols[f"v{axis}_des"] = traj.velocity[:n, i]
        for i, axis in enumerate("xyz"):
            cols[f"v{axis}"] = vel[:, i]
        for j, name in enumerate(CONTROL_NAMES):
            cols[name] = self.commanded[:n, j]
        for j, name in enumerate(CONTROL_NAMES):
            cols[f"{name}_applied"] = self.applied[:n, j]
        cols["phi"], cols["theta"] = s[:, 8], s[:, 7]
        cols["beta0"], cols["beta1c"], cols["beta1s"] = s[:, 9], s[:, 10], s[:, 11]
        for i, axis in enumerate("xyz"):
            cols[f"wind_{axis}"] = self.wind[:n, i]
        return cols


# The unit of each maneuver.csv column (angles, the blade pitches and flapping included, in rad).
MANEUVER_UNITS: dict[str, str] = {
    "t": "s", **{f"{a}{s}": "m" for a in "xyz" for s in ("", "_des")}, **{f"v{a}{s}": "mps" for a in "xyz" for s in ("", "_des")},
    **{n: "rad" for n in ("psi", "psi_des", "phi", "theta", "beta0", "beta1c", "beta1s", *CONTROL_NAMES,
                          *(f"{c}_applied" for c in CONTROL_NAMES))},
    **{f"wind_{a}": "mps" for a in "xyz"},
}


def fly(traj: Trajectory, settings: Settings, rng: np.random.Generator | None = None,
        controller: InverseSimulation | None = None, progress=None, abort_error_m: float = 2.0) -> Flight:
    """Flies ``traj``: at each command step the inverse simulation computes the controls from
    the current state, the limiter and the disturbances act, and the nonlinear model flies
    them for one step (the Simulator in free space, RK4 at ``vehicle.sim_dt_s``). The flight stops early, saying why in
    ``Flight.stopped``, when it strays ``abort_error_m`` from the trajectory or its state
    stops being finite: the manoeuvre is beyond the vehicle."""
    rng = rng or np.random.default_rng(0)
    cs, ms = settings.control, settings.maneuver
    ivs = controller or InverseSimulation(settings.vehicle, cs)
    ivs.reset()
    n = len(traj.t)
    x0, y0, z0 = traj.position[0]
    # The flight starts trimmed at the trajectory's speed, in the manoeuvre's disturbances.
    sim = Simulator(None, settings, Pose2(float(x0), float(y0), float(traj.heading[0])), rng,
                    Disturbances(ms.wind_sigma_mps, ms.command_noise, ms.command_noise_deg),
                    speed_mps=float(np.hypot(*traj.velocity[0, :2])), altitude_m=float(z0))
    state = sim.state
    states = np.empty((n, len(state)))
    commanded, applied = np.full((n, 4), np.nan), np.full((n, 4), np.nan)
    wind, iterations = np.zeros((n, 3)), np.zeros(n, dtype=int)
    saturation: list[tuple[float, str]] = []
    previous = sim.start_trim.controls.copy()
    stopped = None
    for k in range(n):
        states[k] = state
        if k == n - 1:
            break
        miss = float(np.linalg.norm(position(state) - traj.position[k])) if np.all(np.isfinite(state)) else math.inf
        if miss > abort_error_m:
            held = sorted({c for _, c in saturation})
            stopped = (f"at t = {traj.t[k]:.1f} s the vehicle is {miss:.2f} m off the trajectory"
                       + (f" after {', '.join(held)} saturated (first at t = {saturation[0][0]:.1f} s)" if held else ""))
            n = k + 1
            break
        # The outputs are matched at the horizon's end; past the trajectory, it goes on straight.
        ahead, beyond = min(k + cs.horizon_steps, n - 1), max(0, k + cs.horizon_steps - (n - 1))
        desired = traj.position[ahead] + traj.velocity[ahead] * beyond * cs.step_s
        target = tracking_target(position(state), velocity(state), desired, traj.velocity[ahead],
                                 traj.heading[ahead], cs.step_s * cs.horizon_steps, cs.position_time_s)
        target[3] = heading(state) + wrap_angle(target[3] - heading(state))
        result = ivs.step(state, previous, target)
        saturation += [(float(traj.t[k]), name) for name in result.saturated]
        commanded[k], iterations[k] = result.controls, result.iterations
        step = sim.step(result.controls, cs.step_s)
        applied[k], wind[k], state, previous = step.applied, step.wind, sim.state, result.controls
        if progress:
            progress(k + 1, n - 1)
    return Flight(traj, states[:n], commanded[:n], applied[:n], wind[:n], saturation, iterations[:n], stopped)


def _zigzag_deg(u: np.ndarray) -> float:
    """Largest step-to-step alternation of a control, deg: min(|du_k|, |du_k+1|) where the
    change reverses sign. A smooth command turning round scores near 0; one flipping
    between two values by a scores a."""
    du = np.diff(u)
    rev = du[:-1] * du[1:] < 0
    if not np.any(rev):
        return 0.0
    return float(np.degrees(np.max(np.minimum(np.abs(du[:-1]), np.abs(du[1:]))[rev])))


def _alternations(u: np.ndarray, floor_deg: float = 0.05) -> int:
    """Longest run of consecutive step-to-step reversals of a control, counting only changes
    of at least ``floor_deg``: an oscillating control (up, down, up, ...) scores its length;
    a smooth one, however fast, 0 or 1."""
    du = np.diff(u)
    big = np.abs(du) >= np.radians(floor_deg)
    rev = (du[:-1] * du[1:] < 0) & big[:-1] & big[1:]
    best = run = 0
    for r in rev:
        run = run + 1 if r else 0
        best = max(best, run)
    return best


def tolerance_bands(traj: Trajectory, settings: Settings) -> dict:
    """The ADS-33 desired-performance tolerances a figure draws around ``traj`` (Froude-scaled,
    m and deg): slalom ``track_m`` and ``altitude_m``; pirouette ``circle_m`` about
    ``radius_m`` round ``center``, ``altitude_m`` and ``heading_deg``."""
    if traj.name == "slalom":
        s = settings.maneuver.slalom
        return {"track_m": s.track_tolerance_m, "altitude_m": s.altitude_tolerance_m}
    p = settings.maneuver.pirouette
    return {"circle_m": p.circle_tolerance_m, "radius_m": p.radius_m, "center": traj.center,
            "altitude_m": p.altitude_tolerance_m, "heading_deg": p.heading_tolerance_deg}


def metrics(flight: Flight, settings: Settings) -> dict:
    """Tracking errors against the desired trajectory and the ADS-33 desired-performance
    checks (Froude-scaled), over every sample of the flight."""
    traj, states = flight.trajectory, flight.states
    n = len(states)
    if n < len(traj.t):  # stopped early: score what was flown
        traj = Trajectory(traj.name, traj.t[:n], traj.position[:n], traj.velocity[:n], traj.heading[:n],
                          min(traj.start, n - 1), min(traj.end, n - 1), traj.center)
    pos = np.array([position(s) for s in states])
    vel = np.array([velocity(s) for s in states])
    psi = np.array([heading(s) for s in states])
    err = np.linalg.norm(pos - traj.position, axis=1)
    head = np.degrees(np.abs(wrap_angle(psi - traj.heading)))
    rms = lambda v: float(np.sqrt(np.mean(np.square(v))))  # noqa: E731
    controls = flight.commanded[:-1]
    out = {
        "maneuver": traj.name,
        "duration_s": float(traj.t[traj.end] - traj.t[traj.start]),
        "flight_time_s": float(traj.t[-1]),
        "position_rms_m": rms(err), "position_max_m": float(err.max()),
        "heading_rms_deg": rms(head), "heading_max_deg": float(head.max()),
        "altitude_max_error_m": float(np.abs(pos[:, 2] - traj.position[:, 2]).max()),
        "control_zigzag_deg": {n: _zigzag_deg(controls[:, j]) for j, n in enumerate(CONTROL_NAMES)},
        "control_alternations": {n: _alternations(controls[:, j]) for j, n in enumerate(CONTROL_NAMES)},
        "control_range_deg": {n: [float(np.degrees(controls[:, j].min())), float(np.degrees(controls[:, j].max()))]
                              for j, n in enumerate(CONTROL_NAMES)},
        "saturated": [{"t_s": t, "control": c} for t, c in flight.saturation],
        "wind_sigma_mps": settings.maneuver.wind_sigma_mps,
        "command_noise": settings.maneuver.command_noise,
        "inverse_model": settings.control.model,
        "completed": flight.stopped is None,
        "stopped": flight.stopped,
    }
    if traj.name == "slalom":
        s = settings.maneuver.slalom
        lateral = np.abs(pos[:, 1] - traj.position[:, 1])
        along = vel[traj.start:traj.end + 1, 0] if traj.end > traj.start else np.array([s.speed_mps])
        checks = {
            "altitude": (out["altitude_max_error_m"], s.altitude_tolerance_m, "m"),
            "track": (float(lateral.max()), s.track_tolerance_m, "m"),
            "speed_deficit": (float(max(0.0, s.speed_mps - along.min())), s.speed_tolerance_mps, "m/s"),
        }
    else:
        s = settings.maneuver.pirouette
        cx, cy = traj.center
        radial = np.abs(np.hypot(pos[:, 0] - cx, pos[:, 1] - cy) - s.radius_m)
        nose = np.degrees(np.abs(wrap_angle(psi - np.arctan2(cy - pos[:, 1], cx - pos[:, 0]))))
        settle = traj.t[traj.start] + s.time_limit_s
        at = min(int(np.searchsorted(traj.t, settle)), len(traj.t) - 1)
        checks = {
            "circle": (float(radial.max()), s.circle_tolerance_m, "m"),
            "altitude": (out["altitude_max_error_m"], s.altitude_tolerance_m, "m"),
            "heading": (float(nose.max()), s.heading_tolerance_deg, "deg"),
            "time_s": (out["duration_s"], s.time_limit_s, "s"),
            "end_over_start": (float(np.linalg.norm(pos[at, :2] - traj.position[0, :2])), s.circle_tolerance_m, "m"),
        }
    out["ads33"] = {k: {"value": v, "limit": lim, "unit": unit, "met": bool(v <= lim + 1e-12)}
                    for k, (v, lim, unit) in checks.items()}
    out["ads33_met"] = flight.stopped is None and all(c["met"] for c in out["ads33"].values())
    return out


__all__ = ["Flight", "MANEUVER_UNITS", "MANEUVERS", "Trajectory", "fly", "metrics", "pirouette", "slalom", "tolerance_bands", "trajectory"]
