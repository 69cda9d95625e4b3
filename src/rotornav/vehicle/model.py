"""The nonlinear helicopter model of the compiled core, with its parameters from the settings.

The model works in the flight-dynamics frames of the literature, so its equations can be
checked against it: body x forward, y right, z down; earth x along rotornav's x, y along
rotornav's -y, z down; Euler angles psi, theta, phi (z-y-x), theta > 0 nose up, phi > 0
right side down. rotornav's earth frame (z up, heading counter-clockwise) is the model's
turned half a turn about x: :func:`flip_frame` converts either way.

State (15 values, :data:`STATE_NAMES`): body velocities u, v, w (m/s), rates p, q, r
(rad/s), Euler angles psi, theta, phi (rad), main-rotor flapping beta0 (coning), beta1c
(> 0: disc tilted forward), beta1s (> 0: to the right) (rad), position x, y, z (m).
Controls (rad, :data:`rotornav.config.CONTROL_NAMES`): collective theta0, lateral cyclic
theta1c (> 0 tilts the disc right), longitudinal cyclic theta1s (> 0 tilts it forward),
tail-rotor collective theta_tr (> 0 more tail thrust, nose left).
"""

from __future__ import annotations

import math

import numpy as np

from rotornav import _core
from rotornav.config import VehicleSettings

STATE_NAMES: tuple[str, ...] = (
    "u", "v", "w", "p", "q", "r", "psi", "theta", "phi", "beta0", "beta1c", "beta1s", "x", "y", "z",
)
N_STATES = len(STATE_NAMES)


def flip_frame(vector) -> np.ndarray:
    """(x, y, z) -> (x, -y, -z): rotornav's earth frame to the model's, and back (the map is
    its own inverse). Works on (..., 3) arrays."""
    v = np.array(vector, dtype=float)
    v[..., 1:3] *= -1.0
    return v


def outputs(s9: np.ndarray) -> np.ndarray:
    """h = (xdot_e, ydot_e, zdot_e, psi): earth velocity and heading (model frames)."""
    return np.concatenate((body_to_earth(s9) @ np.asarray(s9[:3], float), [s9[6]]))


def body_to_earth(s9) -> np.ndarray:
    """The rotation from the body frame to the earth frame (model frames) of a state."""
    psi, th, ph = s9[6], s9[7], s9[8]
    cps, sps, cth, sth, cph, sph = np.cos(psi), np.sin(psi), np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
    return np.array([
        [cth * cps, sph * sth * cps - cph * sps, cph * sth * cps + sph * sps],
        [cth * sps, sph * sth * sps + cph * cps, cph * sth * sps - sph * cps],
        [-sth, sph * cth, cph * cth],
    ])


def with_velocity(state, velocity_enu) -> np.ndarray:
    """``state`` with its body velocities set so that its ground velocity is ``velocity_enu``
    (rotornav frame, m/s)."""
    s = np.array(state, dtype=float)
    s[0:3] = body_to_earth(s).T @ flip_frame(velocity_enu)
    return s


def position(state) -> np.ndarray:
    """Position of a model state in rotornav's earth frame (z up), m."""
    return flip_frame(np.asarray(state, float)[12:15])


def velocity(state) -> np.ndarray:
    """Velocity over the ground of a model state in rotornav's earth frame, m/s."""
    return flip_frame(outputs(np.asarray(state, float)[:9])[:3])


def heading(state) -> float:
    """Heading of a model state in rotornav's convention (counter-clockwise from x), rad."""
    return -float(state[6])


def core_params(s: VehicleSettings) -> _core.HeliParams:
    """The compiled model's parameters from the vehicle settings."""
    p = _core.HeliParams()
    p.mass_kg, p.gravity, p.air_density = s.mass_kg, s.gravity, s.air_density
    p.radius_m, p.omega_rad_s = s.main_rotor_diameter_m / 2.0, s.omega_rad_s
    p.blades, p.chord_m, p.lift_slope = float(s.blades), s.chord_m, s.lift_slope
    p.profile_drag, p.induced_factor, p.lock_number = s.profile_drag, s.induced_factor, s.lock_number
    p.hub_stiffness, p.hub_height_m = s.hub_stiffness_nm_rad, s.hub_height_m
    p.ixx, p.iyy, p.izz = s.inertia_kg_m2
    p.area_x, p.area_y, p.area_z = s.drag_area_m2
    p.tr_radius_m, p.tr_omega_rad_s = s.tail_rotor_diameter_m / 2.0, s.omega_rad_s * s.tail_gear_ratio
    p.tr_blades, p.tr_chord_m = float(s.tail_blades), s.tail_chord_m
    p.tr_arm_m, p.tr_height_m = s.tail_arm_m, s.tail_height_m
    if s.stabilizer != "off":
        p.stab_kp, p.stab_kq, p.stab_kr = s.stab_rate_gain
    if s.stabilizer == "hold":
        p.stab_kphi, p.stab_ktheta = s.stab_attitude_gain
    return p


class Helicopter:
    """f(state, controls, wind) and its RK4 integration, in the model's frames."""

    def __init__(self, settings: VehicleSettings | None = None):
        self.settings = settings or VehicleSettings()
        self.params = core_params(self.settings)

    @property
    def weight_n(self) -> float:
        return self.settings.mass_kg * self.settings.gravity

    @property
    def disc_area_m2(self) -> float:
        return math.pi * (self.settings.main_rotor_diameter_m / 2.0) ** 2

    def derivatives(self, state, controls, wind=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, dict]:
        """ds/dt (15 values) and what the rotors did: thrust_n, induced_mps, torque_nm,
        power_w, tr_thrust_n, tr_induced_mps. Wind: earth frame of the model, m/s."""
        return _core.heli_derivatives(self.params, _vector(state, N_STATES, "state"),
                                      _vector(controls, 4, "controls"), _vector(wind, 3, "wind"))

    def simulate(self, state, controls, dt_s: float, substeps: int = 1, wind=None) -> np.ndarray:
        """States after each of the (n, 4) controls held for dt_s, integrated by ``substeps``
        RK4 steps each; wind (n, 3) per interval (model earth frame) or None. Returns (n+1, 15)."""
        controls = np.ascontiguousarray(np.atleast_2d(controls), dtype=float)
        wind = np.zeros((len(controls), 3)) if wind is None else np.ascontiguousarray(np.atleast_2d(wind), dtype=float)
        return _core.heli_simulate(self.params, _vector(state, N_STATES, "state"), controls, wind, float(dt_s), int(substeps))


def _vector(values, n: int, name: str) -> np.ndarray:
    v = np.ascontiguousarray(values, dtype=float).reshape(-1)
    if v.size != n:
        raise ValueError(f"{name} must have {n} values, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} has NaN or inf values: {v.tolist()}")
    return v
