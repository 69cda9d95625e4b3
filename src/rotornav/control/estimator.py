"""The onboard estimate of the state: what the controller flies from.

The laser sees the plane only, so the estimate joins three sources (the paper's stage IV
and its stabilisation system): the onboard model's prediction over each command step; the
stabiliser's own sensing of roll, pitch, body rates and height (the paper assumes that
system; a 2D laser cannot see them); and SLAM's pose, which sets the position and heading
and, through the innovation of the position, corrects the ground velocity.
"""

from __future__ import annotations

import numpy as np

from rotornav.geometry import Pose2, wrap_angle
from rotornav.vehicle.model import Helicopter, flip_frame, heading, position, velocity, with_velocity

# The state entries the stabiliser senses, by name (model frames).
_SENSED = {"p": 3, "q": 4, "r": 5, "theta": 7, "phi": 8, "w": 2, "z": 14}


class OnboardEstimate:
    """The controller's estimate of the full model state (15 values, model frames)."""

    def __init__(self, helicopter: Helicopter, state, substeps: int = 10, velocity_gain: float = 0.3):
        self.helicopter = helicopter
        self.state = np.array(state, dtype=float)
        self.substeps = substeps
        self.velocity_gain = velocity_gain

    @property
    def pose(self) -> Pose2:
        p = position(self.state)
        return Pose2(float(p[0]), float(p[1]), heading(self.state))

    @property
    def velocity(self) -> np.ndarray:
        """Ground velocity, rotornav frame, m/s."""
        return velocity(self.state)

    def predict(self, controls, dt_s: float) -> None:
        """The onboard model (still air) flies the commanded controls for ``dt_s``."""
        self.state = self.helicopter.simulate(self.state, controls, dt_s, self.substeps)[-1]

    def sense(self, reading: dict[str, float]) -> None:
        """The stabiliser's attitude, rate and height readings replace the prediction's."""
        for name, value in reading.items():
            self.state[_SENSED[name]] = value

    def correct(self, pose: Pose2, dt_s: float, share=None) -> None:
        """A SLAM pose: the position and heading become it, and ``velocity_gain`` of the
        position innovation per ``dt_s`` is added to the ground velocity. With ``share`` (2 x
        2, MatchResult.scan_share) only the part of the innovation the scan made counts for
        the velocity: where a prior made the rest, the innovation is the scan's noise
        scaled down, and the velocity would walk on it (an alpha-beta filter's velocity gain
        goes with the square of its position gain)."""
        here = position(self.state)
        innovation = np.array([pose.x - here[0], pose.y - here[1], 0.0])
        if share is not None:
            innovation[:2] = np.asarray(share) @ innovation[:2]
        v = velocity(self.state) + self.velocity_gain * innovation / dt_s
        self.state[6] = self.state[6] + wrap_angle(-pose.psi - self.state[6])  # model heading is -psi
        self.state = with_velocity(self.state, v)
        self.state[12:14] = flip_frame([pose.x, pose.y, 0.0])[:2]
