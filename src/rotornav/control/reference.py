"""What the controller is asked to fly between planning cycles: a reference of positions,
velocities and headings at the command rate, one per flight regime, and the smoothing
polynomial that takes the velocity and heading from the current estimate to the plan's
(the paper's section on the modules' rates).

Frames: rotornav's earth frame (x east, y north, z up); m, m/s, rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotornav.geometry import wrap_angle


def smooth_step(xi):
    """s(xi) = 35 xi^4 - 84 xi^5 + 70 xi^6 - 20 xi^7 on [0, 1] (clipped outside): from 0 to 1
    with its first three derivatives zero at both ends."""
    xi = np.clip(xi, 0.0, 1.0)
    return xi**4 * (35 - 84 * xi + 70 * xi**2 - 20 * xi**3)


def smooth_step_integral(xi):
    """The integral of s from 0 to xi, for xi in [0, 1]; 1/2 at xi = 1."""
    return xi**5 * (7 - 14 * xi + 10 * xi**2 - 2.5 * xi**3)


@dataclass
class Reference:
    """Samples at t0 + k step_s: positions (n, 3), velocities (n, 3), headings (n,). Past its
    end it holds the last position and heading at rest."""

    regime: str
    t0: float
    step_s: float
    position: np.ndarray
    velocity: np.ndarray
    heading: np.ndarray

    @property
    def end_s(self) -> float:
        return self.t0 + (len(self.heading) - 1) * self.step_s

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, float]:
        """(position, velocity, heading) at time t."""
        k = (t - self.t0) / self.step_s
        n = len(self.heading)
        if k >= n - 1:
            return self.position[-1], np.zeros(3), float(self.heading[-1])
        k = max(k, 0.0)
        i = int(k)
        f = k - i
        lerp = lambda a: a[i] + f * (a[i + 1] - a[i])  # noqa: E731
        return lerp(self.position), lerp(self.velocity), float(lerp(self.heading))

    def remaining_xy(self, t: float) -> np.ndarray:
        """The positions still ahead at time t (x, y), for the obstacle checks."""
        k = int(max(0.0, (t - self.t0) / self.step_s))
        return self.position[k:, :2]


def _integrate(start: np.ndarray, velocity: np.ndarray, step_s: float) -> np.ndarray:
    """Positions from ``start`` along the sampled velocities (trapezoids)."""
    steps = 0.5 * (velocity[1:] + velocity[:-1]) * step_s
    return start + np.vstack((np.zeros(3), np.cumsum(steps, axis=0)))


def follow_path(t0: float, step_s: float, path: np.ndarray, path_dt_s: float, position, velocity,
                heading: float, blend_s: float, altitude_m: float, stop_decel_mps2: float = 2.5) -> Reference:
    """Regime 1 (and 5, resuming): along the planner's trajectory ``path`` (rows x, y, psi,
    speed every ``path_dt_s``, its first row at the estimate). The reference keeps the path's
    geometry, which the planner checked clear; the smoothing polynomial s takes the speed
    along it and the heading from the estimate's to the path's over ``blend_s``:
    (1 - s) estimate + s path. The speed is capped at sqrt(2 a d), d the path still ahead,
    so that the vehicle can always stop at its end, where the plan may turn sharply."""
    seg = np.hypot(*np.diff(path[:, :2], axis=0).T)
    arc = np.concatenate(([0.0], np.cumsum(seg)))
    total = float(arc[-1])
    times = np.arange(len(path)) * path_dt_s
    plan_speed = np.gradient(arc, path_dt_s) if len(arc) > 1 else np.zeros(1)
    duration = times[-1] + 4.0 * blend_s  # room to finish a path flown slower than planned
    t = np.arange(0.0, duration + 1e-9, step_s)
    fade = 1.0 - smooth_step(t / blend_s)
    speed0 = float(np.hypot(velocity[0], velocity[1]))
    s_path = np.interp(t, times, plan_speed)
    along = np.zeros(len(t))
    for k in range(1, len(t)):  # distance along the path, with the speed blended and capped
        want = fade[k] * speed0 + (1.0 - fade[k]) * s_path[k]
        cap = math.sqrt(2.0 * stop_decel_mps2 * max(0.0, total - along[k - 1]))
        along[k] = min(total, along[k - 1] + min(want, cap) * step_s)
    xy = np.column_stack((np.interp(along, arc, path[:, 0]), np.interp(along, arc, path[:, 1])))
    psi_path = np.interp(along, arc, np.unwrap(path[:, 2]))
    psi = psi_path + fade * wrap_angle(heading - psi_path)
    pos = np.column_stack((xy, np.full(len(t), altitude_m)))
    vel = np.zeros((len(t), 3))
    if len(t) > 1:
        vel[:, :2] = np.gradient(xy, step_s, axis=0)
    # Past the path's end the reference would hold still: keep only what moves, plus the stop.
    last = int(np.searchsorted(along, total - 1e-9)) + 1
    pos, vel, psi = pos[: last + 1], vel[: last + 1], psi[: last + 1]
    vel[-1] = 0.0
    regime = "flight" if speed0 > 0.1 else "resume"
    return Reference(regime, t0, step_s, pos, vel, psi)


def stop(t0: float, step_s: float, position, velocity, heading: float, decel_mps2: float, altitude_m: float) -> Reference:
    """Regime 2: from the estimated velocity to rest along a smooth step, heading held."""
    v0 = np.array([velocity[0], velocity[1], 0.0])
    duration = max(0.5, 1.875 * np.linalg.norm(v0) / decel_mps2)  # peak of s' is 1.875
    t = np.arange(0.0, duration + 1e-9, step_s)
    vel = v0 * (1.0 - smooth_step(t / duration))[:, None]
    pos = _integrate(np.array([position[0], position[1], altitude_m]), vel, step_s)
    return Reference("to-hover", t0, step_s, pos, vel, np.full(len(t), heading))


def hover(t0: float, step_s: float, position, heading: float, altitude_m: float, duration_s: float = 1.0) -> Reference:
    """Regime 3: at rest over ``position``."""
    n = max(2, round(duration_s / step_s) + 1)
    pos = np.tile([position[0], position[1], altitude_m], (n, 1))
    return Reference("hover", t0, step_s, pos, np.zeros((n, 3)), np.full(n, heading))


def turn(t0: float, step_s: float, position, heading: float, to: float, rate_rad_s: float, altitude_m: float) -> Reference:
    """Regime 4: in hover, the heading from ``heading`` to ``to`` the short way round along a
    smooth step, its peak rate ``rate_rad_s``."""
    change = wrap_angle(to - heading)
    duration = max(0.5, 1.875 * abs(change) / rate_rad_s)
    t = np.arange(0.0, duration + 1e-9, step_s)
    n = len(t)
    pos = np.tile([position[0], position[1], altitude_m], (n, 1))
    return Reference("turn", t0, step_s, pos, np.zeros((n, 3)), heading + change * smooth_step(t / duration))


REGIMES: tuple[str, ...] = ("flight", "to-hover", "hover", "turn", "resume")
