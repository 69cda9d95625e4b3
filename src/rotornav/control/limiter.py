"""The limiter filter: commands brought within the controls' ranges and rates before they
reach the vehicle (the paper's "limiter filter")."""

from __future__ import annotations

import math

import numpy as np

from rotornav.config import CONTROL_NAMES, ControlSettings


class Limiter:
    """Clips each control's change per step to its rate, then its value to its range."""

    def __init__(self, settings: ControlSettings | None = None):
        s = settings or ControlSettings()
        self.low = np.radians([s.limits_deg[n][0] for n in CONTROL_NAMES])
        self.high = np.radians([s.limits_deg[n][1] for n in CONTROL_NAMES])
        self.rate = np.radians([s.rates_deg_s[n] for n in CONTROL_NAMES])

    def __call__(self, command, previous, dt_s: float) -> np.ndarray:
        """The command (rad) the vehicle may receive ``dt_s`` after receiving ``previous``."""
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"dt_s must be > 0, got {dt_s}")
        command = np.asarray(command, dtype=float)
        if not np.all(np.isfinite(command)):
            raise ValueError(f"command has NaN or inf values: {command.tolist()}")
        step = np.clip(command - previous, -self.rate * dt_s, self.rate * dt_s)
        return np.clip(np.asarray(previous, dtype=float) + step, self.low, self.high)

    def clipped(self, command, applied) -> list[str]:
        """Names of the controls the limiter changed."""
        return [n for n, c, a in zip(CONTROL_NAMES, command, applied) if abs(c - a) > 1e-12]
