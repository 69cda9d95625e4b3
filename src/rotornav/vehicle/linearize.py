"""The linear model of the paper's eq. (7) about a trim point, by numerical differentiation.

The flapping is quasi-steady: at each perturbed state the three flapping angles are set to
the values at which their rates vanish (the tip-path plane settles in about 16 / (gamma
Omega) = 11 ms, far faster than the body modes), which leaves the paper's nine states
u, v, w, p, q, r, psi, theta, phi. Frames: the model's (see :mod:`rotornav.vehicle.model`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotornav import _core
from rotornav.vehicle.model import N_STATES, Helicopter, outputs
from rotornav.vehicle.trim import Trim

LINEAR_STATES: tuple[str, ...] = ("u", "v", "w", "p", "q", "r", "psi", "theta", "phi")
OUTPUTS: tuple[str, ...] = ("xdot_e", "ydot_e", "zdot_e", "psi")


@dataclass
class LinearModel:
    """d(ds)/dt = A ds + B du, h = C s about a trim; ds over :data:`LINEAR_STATES`."""

    a: np.ndarray        # (9, 9)
    b: np.ndarray        # (9, 4)
    c: np.ndarray        # (4, 9): the outputs' Jacobian at the trim
    s_trim: np.ndarray   # (9,)
    c_trim: np.ndarray   # (4,)
    speed_mps: float
    gravity: float = 9.80665
    inertia: tuple[float, float, float] = (1.0, 1.0, 1.0)  # Ixx, Iyy, Izz, kg m^2

    @property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A, sorted by real part then imaginary part, 1/s."""
        ev = np.linalg.eigvals(self.a)
        return ev[np.lexsort((ev.imag, ev.real))]

    def rigid_body_rates(self, s9) -> np.ndarray:
        """The rigid-body part of the nine rates (gravity, Coriolis, gyroscopic, kinematics)."""
        return _core.heli_rigid_body_rates(self.gravity, *self.inertia, np.ascontiguousarray(s9, dtype=float))

    def core(self, aero_only: bool = False) -> _core.HeliLinear:
        """The compiled model; ``aero_only``: only the forces and moments linear, the rigid-body
        motion exact (A less the rigid-body terms' Jacobian at the trim)."""
        m = _core.HeliLinear(np.ascontiguousarray(self.a), np.ascontiguousarray(self.b),
                             np.ascontiguousarray(self.s_trim), np.ascontiguousarray(self.c_trim))
        if aero_only:
            a_rb = np.zeros((9, 9))
            for j in range(9):
                d = np.zeros(9)
                d[j] = 1e-6
                a_rb[:, j] = (self.rigid_body_rates(self.s_trim + d) - self.rigid_body_rates(self.s_trim - d)) / 2e-6
            m.set_aero_only(np.ascontiguousarray(self.a - a_rb), -self.rigid_body_rates(self.s_trim),
                            self.gravity, *self.inertia)
        return m

    def simulate(self, state9, controls, dt_s: float, substeps: int = 1) -> np.ndarray:
        """The nine states after each of the (n, 4) controls held for dt_s (RK4). (n+1, 9)."""
        controls = np.ascontiguousarray(np.atleast_2d(controls), dtype=float)
        return self.core().simulate(np.ascontiguousarray(state9, dtype=float), controls, float(dt_s), int(substeps))


def settle_flapping(heli: Helicopter, state: np.ndarray, controls: np.ndarray) -> np.ndarray:
    """``state`` with its flapping angles where their rates vanish (fixed-point iteration)."""
    s = np.array(state, dtype=float)
    tau = 16.0 / (heli.settings.lock_number * heli.settings.omega_rad_s)
    for _ in range(60):
        ds, _ = heli.derivatives(s, controls)
        step = tau * ds[9:12]  # beta + tau dbeta/dt is the quasi-steady value
        s[9:12] += step
        if np.abs(step).max() < 1e-14:
            break
    return s


def _rates9(heli: Helicopter, s9: np.ndarray, controls: np.ndarray, flapping: np.ndarray) -> np.ndarray:
    s = np.zeros(N_STATES)
    s[:9] = s9
    s[9:12] = flapping
    s = settle_flapping(heli, s, controls)
    ds, _ = heli.derivatives(s, controls)
    return ds[:9]


def linearize(heli: Helicopter, trim_point: Trim, step: float = 1e-5) -> LinearModel:
    """A, B by central differences of the nine state rates about the trim, C of the outputs."""
    s9, c0, flap = trim_point.state[:9].copy(), trim_point.controls.copy(), trim_point.state[9:12]
    a, b, c = np.zeros((9, 9)), np.zeros((9, 4)), np.zeros((4, 9))
    for j in range(9):
        d = np.zeros(9)
        d[j] = step
        a[:, j] = (_rates9(heli, s9 + d, c0, flap) - _rates9(heli, s9 - d, c0, flap)) / (2 * step)
        c[:, j] = (outputs(s9 + d) - outputs(s9 - d)) / (2 * step)
    for j in range(4):
        d = np.zeros(4)
        d[j] = step
        b[:, j] = (_rates9(heli, s9, c0 + d, flap) - _rates9(heli, s9, c0 - d, flap)) / (2 * step)
    vs = heli.settings
    return LinearModel(a, b, c, s9, c0, trim_point.speed_mps, vs.gravity, tuple(vs.inertia_kg_m2))
