"""What the controller is asked to fly between planning cycles: a reference of positions,
velocities and headings at the command rate, one per flight regime, and the smoothing
polynomial that takes the velocity and heading from the current estimate to the plan's
(the paper's section on the modules' rates).

Frames: rotornav's earth frame (x east, y north, z up); m, m/s, rad.
"""

from __future__ import annotations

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
                heading: float, blend_s: float, altitude_m: float) -> Reference:
    """Regime 1 (and 5, resuming): along the planner's trajectory ``path`` (rows x, y, psi,
    speed every ``path_dt_s``). The smoothing polynomial s takes the velocity and heading
    from the estimate's to the path's over ``blend_s``: (1 - s) estimate + s path; the
    positions follow from the blended velocities, starting at the estimate."""
    times = np.arange(len(path)) * path_dt_s
    t = np.arange(0.0, times[-1] + 1e-9, step_s)
    xy = np.column_stack((np.interp(t, times, path[:, 0]), np.interp(t, times, path[:, 1])))
    psi = np.interp(t, times, np.unwrap(path[:, 2]))
    vel = np.zeros((len(t), 3))
    if len(t) > 1:
        vel[:, :2] = np.gradient(xy, step_s, axis=0)
    fade = 1.0 - smooth_step(t / blend_s)
    estimated = np.array([velocity[0], velocity[1], 0.0])
    vel = fade[:, None] * estimated + (1.0 - fade[:, None]) * vel  # from the estimate to the plan's
    psi = psi + fade * wrap_angle(heading - psi)
    start = np.array([position[0], position[1], altitude_m])
    pos = _integrate(start, vel, step_s)
    return Reference("flight" if np.hypot(*velocity[:2]) > 0.1 else "resume", t0, step_s, pos, vel, psi)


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
