"""Integration-based inverse simulation (the paper's eq. 6): the controls, held over one
step, that bring the outputs h = (xdot_e, ydot_e, zdot_e, psi) to their desired values at
the step's end.

Each step runs Newton's method on the four controls with a finite-difference Jacobian,
integrating the linear model about hover trim (the onboard default, eq. 7) or the full
nonlinear one; the loop runs in the compiled core. Two things make it hard and are handled
there: a control at its limit is held there while the others solve what they can, and an
optional penalty on the change of the controls from the previous step damps the
step-to-step ringing an exact inverse can show.

Outputs and targets here are in rotornav's earth frame (x east, y north, z up; heading
counter-clockwise from x); states are the model's (:mod:`rotornav.vehicle.model`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotornav import _core
from rotornav.config import CONTROL_NAMES, ControlSettings, VehicleSettings
from rotornav.control.limiter import Limiter
from rotornav.geometry import wrap_angle
from rotornav.vehicle.linearize import LinearModel, linearize
from rotornav.vehicle.model import Helicopter, flip_frame
from rotornav.vehicle.trim import Trim, trim


@dataclass
class IsStep:
    """One inverse-simulation step: controls (rad), the output residual at the step's end
    (desired minus reached; m/s and rad, rotornav frame), Newton iterations, and the names of
    the controls held at a limit."""

    controls: np.ndarray
    residual: np.ndarray
    iterations: int
    converged: bool
    saturated: tuple[str, ...]


class InverseSimulation:
    """The controller: ``step(state, previous_controls, target)`` once per command step."""

    def __init__(self, vehicle: VehicleSettings | None = None, control: ControlSettings | None = None,
                 helicopter: Helicopter | None = None):
        self.settings = control or ControlSettings()
        self.helicopter = helicopter or Helicopter(vehicle)
        s = self.settings
        if any(not (0 <= v <= 20) for v in s.trim_speeds_mps):
            raise ValueError(f"control.trim_speeds_mps must lie in 0..20 m/s, got {list(s.trim_speeds_mps)}")
        # One linear model per trim speed (gain scheduling); the first serves as "the" trim.
        self.trims: list[Trim] = [trim(self.helicopter, v) for v in sorted(s.trim_speeds_mps)]
        self.linears: list[LinearModel] = [linearize(self.helicopter, t) for t in self.trims]
        self._cores = [m.core(aero_only=s.model == "linear-aero") for m in self.linears] if s.model != "nonlinear" else []
        self.trim, self.linear = self.trims[0], self.linears[0]
        self._linear_core = self._cores[0] if self._cores else None
        limits = Limiter(s)  # the same control ranges the limiter filter holds the vehicle to
        self.low, self.high = limits.low, limits.high
        self._core_settings = _core.IsSettings()
        cs = self._core_settings
        cs.step_s, cs.substeps = s.step_s * s.horizon_steps, s.substeps * s.horizon_steps
        cs.max_iterations = s.max_iterations
        cs.tolerance, cs.fd_step = s.tolerance, s.fd_step_rad
        cs.set_vectors(np.full(4, s.smoothing), np.ones(4), self.low, self.high)
        self._last: tuple[np.ndarray, np.ndarray] | None = None
        self.bias = np.zeros(9)  # the linear model's estimated missing rates (model frames)

    def reset(self) -> None:
        """Forgets the previous step and the linear model's bias: call before a new flight."""
        self._last = None
        self.bias = np.zeros(9)
        for core in self._cores:
            core.set_bias(self.bias)

    def _update_bias(self, state: np.ndarray) -> None:
        """Adds to the linear model's bias a share of what it mispredicted over the last step."""
        if self._linear_core is None or self.settings.bias_gain == 0 or self._last is None:
            return
        last_state, last_controls = self._last
        s = self.settings
        predicted = self._linear_core.simulate(last_state, last_controls[None, :], s.step_s, s.substeps)[-1]
        miss = state[:9] - predicted
        miss[6] = wrap_angle(miss[6])
        self.bias = self.bias + s.bias_gain * miss / s.step_s
        self._linear_core.set_bias(self.bias)

    def step(self, state, previous_controls, target) -> IsStep:
        """Controls for the next step from the model state (15) and the previous controls
        (rad); ``target`` = (xdot, ydot, zdot, psi) at the step's end, rotornav frame."""
        target = np.asarray(target, dtype=float)
        if target.shape != (4,) or not np.all(np.isfinite(target)):
            raise ValueError(f"target must be 4 finite values (xdot, ydot, zdot m/s, psi rad), got {target.tolist()}")
        state = np.ascontiguousarray(state, dtype=float)
        if self._cores:  # the linear model of the trim speed nearest the forward speed
            pick = int(np.argmin([abs(state[0] - t.speed_mps) for t in self.trims]))
            self._linear_core = self._cores[pick]
            self._linear_core.set_bias(self.bias)
        self._update_bias(state)
        model_target = np.concatenate((flip_frame(target[:3]), [-target[3]]))
        controls, residual, iterations, converged, saturated = _core.inverse_step(
            self.helicopter.params, self._linear_core, state,
            np.ascontiguousarray(previous_controls, dtype=float), model_target, np.zeros(3), self._core_settings)
        self._last = (state[:9].copy(), controls)
        residual = np.concatenate((flip_frame(residual[:3]), [-residual[3]]))
        return IsStep(controls, residual, iterations, converged,
                      tuple(n for n, flag in zip(CONTROL_NAMES, saturated) if flag))


def tracking_target(position, velocity, desired_position, desired_velocity, desired_heading: float,
                    step_s: float, position_time_s: float) -> np.ndarray:
    """The output target for the end of the next step (rotornav frame): the desired velocity
    then, plus the velocity that removes, over ``position_time_s``, the position error left
    if the velocity moved linearly from now to the desired one over the step."""
    position, velocity = np.asarray(position, float), np.asarray(velocity, float)
    desired_velocity = np.asarray(desired_velocity, float)
    predicted = position + 0.5 * step_s * (velocity + desired_velocity)
    correction = (np.asarray(desired_position, float) - predicted) / position_time_s
    return np.concatenate((desired_velocity + correction, [desired_heading]))


__all__ = ["InverseSimulation", "IsStep", "tracking_target"]
