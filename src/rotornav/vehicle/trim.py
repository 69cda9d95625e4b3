"""Trim: the controls, attitude and flapping of steady level flight (hover at speed 0)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotornav.config import CONTROL_NAMES
from rotornav.vehicle.model import N_STATES, Helicopter

# The trim unknowns, in order: four controls, pitch and roll, three flapping angles.
_UNKNOWNS = ("theta0", "theta1c", "theta1s", "theta_tr", "theta", "phi", "beta0", "beta1c", "beta1s")
# The equations: body accelerations (u, v, w, p, q, r) and flapping rates vanish.
_EQUATIONS = (0, 1, 2, 3, 4, 5, 9, 10, 11)


class TrimError(RuntimeError):
    """Trim did not converge; the message gives the condition and the residual."""


@dataclass
class Trim:
    """A trim point: model state (15, model frames) and controls (4, rad)."""

    speed_mps: float
    state: np.ndarray
    controls: np.ndarray
    rotor: dict
    residual: float
    iterations: int

    def summary(self, heli: Helicopter) -> dict:
        """The trim as plain numbers for people and JSON: controls and angles in degrees."""
        s, vs = self.state, heli.settings
        thrust = self.rotor["thrust_n"]
        return {
            "speed_mps": self.speed_mps,
            "controls_deg": {n: math.degrees(c) for n, c in zip(CONTROL_NAMES, self.controls)},
            "pitch_deg": math.degrees(s[7]),
            "roll_deg": math.degrees(s[8]),
            "flapping_deg": {"beta0": math.degrees(s[9]), "beta1c": math.degrees(s[10]), "beta1s": math.degrees(s[11])},
            "thrust_N": thrust,
            "weight_N": heli.weight_n,
            "induced_velocity_mps": self.rotor["induced_mps"],
            "momentum_induced_velocity_mps": momentum_induced_velocity(thrust, vs.air_density, heli.disc_area_m2, self.speed_mps),
            "rotor_torque_Nm": self.rotor["torque_nm"],
            "rotor_power_W": self.rotor["power_w"],
            "tail_thrust_N": self.rotor["tr_thrust_n"],
            "tail_induced_velocity_mps": self.rotor["tr_induced_mps"],
            "mass_kg": vs.mass_kg,
            "rotor_radius_m": vs.main_rotor_diameter_m / 2.0,
            "air_density": vs.air_density,
            "residual": self.residual,
            "iterations": self.iterations,
        }


def momentum_induced_velocity(thrust_n: float, air_density: float, disc_area_m2: float, speed_mps: float = 0.0) -> float:
    """Glauert's momentum theory: the induced velocity v (m/s) of a disc of ``disc_area_m2``
    giving ``thrust_n`` while moving edgewise at ``speed_mps``, from v = v_h^2 / sqrt(V^2 + v^2)
    with v_h the hover value sqrt(T / (2 rho A)); solved in closed form (a quadratic in v^2)."""
    vh2 = thrust_n / (2.0 * air_density * disc_area_m2)
    v2 = speed_mps**2
    return math.sqrt((math.sqrt(v2 * v2 + 4.0 * vh2 * vh2) - v2) / 2.0)


def _state(speed_mps: float, x: np.ndarray) -> np.ndarray:
    """The full state for unknowns x: level flight at speed along the earth x axis."""
    s = np.zeros(N_STATES)
    theta, phi = x[4], x[5]
    # Body velocity = R^T (V, 0, 0) for heading 0.
    s[0] = speed_mps * math.cos(theta)
    s[1] = speed_mps * math.sin(phi) * math.sin(theta)
    s[2] = speed_mps * math.cos(phi) * math.sin(theta)
    s[7], s[8] = theta, phi
    s[9:12] = x[6:9]
    return s


def trim(heli: Helicopter, speed_mps: float = 0.0, tolerance: float = 1e-10, max_iterations: int = 50) -> Trim:
    """Trim in steady level flight at ``speed_mps`` (0: hover), heading along earth x, still
    air: Newton's method with a finite-difference Jacobian on the nine unknowns.
    Raises TrimError naming the speed and the residual when it does not converge."""
    if not (math.isfinite(speed_mps) and speed_mps >= 0):
        raise ValueError(f"trim speed must be a finite speed >= 0 m/s, got {speed_mps}")

    def residual(x: np.ndarray) -> np.ndarray:
        ds, _ = heli.derivatives(_state(speed_mps, x), x[:4])
        return ds[list(_EQUATIONS)]

    x = np.radians([5.0, 0.0, 0.0, 12.0, 0.0, 0.0, 2.0, 0.0, 0.0])
    r = residual(x)
    for it in range(1, max_iterations + 1):
        jac = np.empty((9, 9))
        for j in range(9):
            dx = np.zeros(9)
            dx[j] = 1e-7
            jac[:, j] = (residual(x + dx) - residual(x - dx)) / 2e-7
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            raise TrimError(f"trim at {speed_mps} m/s: singular Jacobian after {it} iterations, residual {np.abs(r).max():.3g}") from None
        # Halve the step until the residual falls: Newton from a poor start can overshoot.
        for _ in range(30):
            trial = residual(x + step)
            if np.abs(trial).max() < np.abs(r).max() or np.abs(step).max() < 1e-14:
                break
            step *= 0.5
        x, r = x + step, trial
        if np.abs(r).max() < tolerance:
            state = _state(speed_mps, x)
            _, rotor = heli.derivatives(state, x[:4])
            return Trim(speed_mps, state, x[:4].copy(), rotor, float(np.abs(r).max()), it)
    worst = _EQUATIONS[int(np.argmax(np.abs(r)))]
    raise TrimError(
        f"trim at {speed_mps} m/s did not converge in {max_iterations} iterations: largest residual "
        f"{np.abs(r).max():.3g} in d{('u','v','w','p','q','r','psi','theta','phi','beta0','beta1c','beta1s')[worst]}/dt")
