"""The onboard estimate of the state: what the controller flies from.

The laser sees the plane only, so the estimate joins three sources (the paper's stage IV
and its stabilisation system): the onboard model's prediction over each command step; the
stabiliser's own sensing of roll, pitch, body rates and height (the paper assumes that
system; a 2D laser cannot see them); and SLAM's pose. Two ways to take the pose in: a
Kalman filter on the position and ground velocity (the default), whose covariance weighs each
match by what its scan can tell, so that along an aisle the prediction holds the position
and across it the scan does; or an alpha-beta filter, in which the pose sets the position and
its innovation corrects the velocity by a fixed gain.
"""

from __future__ import annotations

import numpy as np

from rotornav.geometry import Pose2, wrap_angle
from rotornav.vehicle.model import Helicopter, flip_frame, heading, position, velocity, with_velocity

# The state entries the stabiliser senses, by name (model frames).
_SENSED = {"p": 3, "q": 4, "r": 5, "theta": 7, "phi": 8, "w": 2, "z": 14}


class OnboardEstimate:
    """The controller's estimate of the full model state (15 values, model frames)."""

    def __init__(self, helicopter: Helicopter, state, substeps: int = 10, velocity_gain: float = 0.3,
                 kalman: tuple[float, float, float, float] | None = None):
        self.helicopter = helicopter
        self.state = np.array(state, dtype=float)
        self.substeps = substeps
        self.velocity_gain = velocity_gain
        # Kalman: (position noise m, velocity noise m/s per command step, match floor m, prior floor m)
        self.position_noise_m, self.velocity_noise_mps, self.match_floor_m, self.prior_floor_m = kalman or (0, 0, 0, 0)
        self.cov = np.diag([1e-6, 1e-6, 1e-6, 1e-6]) if kalman else None  # x, y, vx, vy, global frame

    @property
    def pose(self) -> Pose2:
        p = position(self.state)
        return Pose2(float(p[0]), float(p[1]), heading(self.state))

    @property
    def velocity(self) -> np.ndarray:
        """Ground velocity, rotornav frame, m/s."""
        return velocity(self.state)

    def predict(self, controls, dt_s: float) -> None:
        """The onboard model (still air) flies the commanded controls for ``dt_s``; with the
        Kalman filter the position and velocity covariance grows as a constant-velocity
        model's with the process noise."""
        self.state = self.helicopter.simulate(self.state, controls, dt_s, self.substeps)[-1]
        if self.cov is not None:
            qp, qv = self.position_noise_m, self.velocity_noise_mps
            f = np.eye(4)
            f[0, 2] = f[1, 3] = dt_s
            self.cov = f @ self.cov @ f.T + np.diag([qp * qp, qp * qp, qv * qv, qv * qv])

    def prior_cov(self) -> np.ndarray:
        """Kalman: the predicted position covariance, m^2, with the prior floor."""
        return self.cov[:2, :2] + self.prior_floor_m ** 2 * np.eye(2)

    def correct_kalman(self, pose: Pose2, scan_information) -> Pose2:
        """Kalman: ``pose`` is a match and ``scan_information`` its scan's 2 x 2 information
        about the position (1/m^2, global frame). The match's position is a measurement of
        that information, with the match floor squared added to its covariance;
        position and velocity take the Kalman gain's share of the innovation, the heading is
        the match's. Returns the fused pose."""
        here = position(self.state)
        innovation = np.array([pose.x - here[0], pose.y - here[1]])
        # A curvature that could not be taken (too few points a step away) says nothing; one
        # that is infinite, that the position is pinned.
        j = np.nan_to_num(np.asarray(scan_information, dtype=float), nan=0.0, posinf=1e12, neginf=-1e12)
        w, vec = np.linalg.eigh(0.5 * (j + j.T))
        r = (vec * (1.0 / np.maximum(w, 1e-9) + self.match_floor_m ** 2)) @ vec.T  # inv(J) + floor^2 I
        p = self.cov
        gain = p[:, :2] @ np.linalg.inv(p[:2, :2] + r)
        step = gain @ innovation
        self.cov = p - gain @ p[:2, :]
        self.cov = 0.5 * (self.cov + self.cov.T)
        v = velocity(self.state)
        v[:2] = v[:2] + step[2:]
        fused = Pose2(float(here[0] + step[0]), float(here[1] + step[1]), pose.psi)
        self._set(fused, v)
        return fused

    def _set(self, pose: Pose2, velocity_enu) -> None:
        """The plane position and heading become ``pose``, the ground velocity ``velocity_enu``."""
        self.state[6] = self.state[6] + wrap_angle(-pose.psi - self.state[6])  # model heading is -psi
        self.state = with_velocity(self.state, velocity_enu)
        self.state[12:14] = flip_frame([pose.x, pose.y, 0.0])[:2]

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
        self._set(pose, velocity(self.state) + self.velocity_gain * innovation / dt_s)
