"""The disturbances of the paper's setup: wind gusts and noise on the commands."""

from __future__ import annotations

import math

import numpy as np


class Disturbances:
    """Draws, once per command step, a gust (each earth axis N(0, wind_sigma_mps), rotornav
    frame, m/s) and the noise on each command: N(0, command_noise x |command| +
    command_noise_deg), rad; both from the generator passed in."""

    def __init__(self, wind_sigma_mps: float = 0.0, command_noise: float = 0.0, command_noise_deg: float = 0.0):
        for name, value in (("wind_sigma_mps", wind_sigma_mps), ("command_noise", command_noise),
                            ("command_noise_deg", command_noise_deg)):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite value >= 0, got {value}")
        self.wind_sigma_mps = wind_sigma_mps
        self.command_noise = command_noise
        self.command_noise_rad = math.radians(command_noise_deg)

    def wind(self, rng: np.random.Generator) -> np.ndarray:
        return rng.normal(0.0, self.wind_sigma_mps, 3) if self.wind_sigma_mps > 0 else np.zeros(3)

    def noisy(self, command, rng: np.random.Generator) -> np.ndarray:
        command = np.asarray(command, dtype=float)
        if self.command_noise == 0 and self.command_noise_rad == 0:
            return command
        sigma = self.command_noise * np.abs(command) + self.command_noise_rad
        return command + rng.normal(0.0, 1.0, command.shape) * sigma
