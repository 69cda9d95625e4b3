"""A 2D laser scan (as ROS sensor_msgs/LaserScan) and the simulated range finder."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotornav.config import LaserSettings
from rotornav.geometry import Pose2


@dataclass(frozen=True, eq=False)
class LaserScan:
    """One sweep of a planar laser, in the sensor's frame (x forward, y left).

    Beam i points at ``angle_min + i * angle_increment`` rad and read ``ranges[i]`` m.
    A reading outside [range_min, range_max], NaN or inf means no return.
    """

    ranges: np.ndarray
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    stamp: float = 0.0  # s

    def __post_init__(self) -> None:
        r = np.asarray(self.ranges, dtype=np.float64)
        if r.ndim != 1:
            raise ValueError(f"LaserScan ranges must be one-dimensional, got shape {r.shape}")
        if not (math.isfinite(self.angle_increment) and self.angle_increment != 0.0):
            raise ValueError(f"LaserScan angle_increment must be finite and non-zero, got {self.angle_increment}")
        if not math.isfinite(self.angle_min):
            raise ValueError(f"LaserScan angle_min must be finite, got {self.angle_min}")
        if not (0.0 <= self.range_min < self.range_max):
            raise ValueError(
                f"LaserScan needs 0 <= range_min < range_max, got range_min={self.range_min}, range_max={self.range_max}"
            )
        r = np.ascontiguousarray(r)
        r.setflags(write=False)
        object.__setattr__(self, "ranges", r)

    def __len__(self) -> int:
        return len(self.ranges)

    @property
    def angles(self) -> np.ndarray:
        """Beam angles in the sensor frame, rad."""
        return self.angle_min + np.arange(len(self.ranges)) * self.angle_increment

    @property
    def valid(self) -> np.ndarray:
        """True for beams that saw a return within the sensor's limits."""
        with np.errstate(invalid="ignore"):
            return np.isfinite(self.ranges) & (self.ranges >= self.range_min) & (self.ranges <= self.range_max)

    def points(self) -> np.ndarray:
        """End points of the valid beams in the sensor frame, (N x 2) m."""
        ok = self.valid
        a, r = self.angles[ok], self.ranges[ok]
        return np.column_stack((r * np.cos(a), r * np.sin(a)))


class LaserRangeFinder:
    """The simulated laser: exact rays against the world's walls, then the sensor's noise.

    ``LaserRangeFinder()`` is a Hokuyo UTM-30LX (0.1 to 30 m, 270 deg, 0.25 deg steps,
    40 Hz, 1.5 % range noise); pass a :class:`LaserSettings` or any of its fields to change it.
    """

    def __init__(self, settings: LaserSettings | None = None, **fields) -> None:
        if settings is not None and fields:
            raise TypeError("pass either a LaserSettings or its fields, not both")
        self.settings = settings if settings is not None else LaserSettings(**fields)
        s = self.settings
        self.angles = s.angle_min_rad + np.arange(s.n_beams) * s.increment_rad  # sensor frame, rad

    def scan(self, world, pose: Pose2, rng: np.random.Generator | None = None, stamp: float = 0.0) -> LaserScan:
        """A scan of ``world`` from the sensor at ``pose`` (global frame).

        No return within range_max reads +inf. With ``rng`` the sensor's noise applies:
        a Gaussian error on real returns (relative, plus range_noise_steps_m by range), and NaN for beams that drop out; with
        ``rng`` None the ranges are exact.
        """
        s = self.settings
        ranges = world.cast(pose.x, pose.y, pose.psi + self.angles, s.range_max_m)
        if rng is not None:
            # Draw for every beam, hit or not, so one seed gives the same stream in any world.
            noise = rng.standard_normal(len(ranges))
            dropped = rng.random(len(ranges)) < s.dropout
            hit = np.isfinite(ranges)
            if s.range_noise_steps_m:  # plus the noise by range: each step's sigma up to its range, the last's beyond
                upto, step_sigma = np.array(s.range_noise_steps_m).T
                sigma = s.range_noise * ranges[hit] + step_sigma[np.minimum(np.searchsorted(upto, ranges[hit]), len(upto) - 1)]
                ranges[hit] += sigma * noise[hit]
            else:
                ranges[hit] *= 1.0 + s.range_noise * noise[hit]
            ranges[dropped] = np.nan
        return LaserScan(ranges, s.angle_min_rad, s.increment_rad, s.range_min_m, s.range_max_m, stamp)
