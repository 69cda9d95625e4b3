"""The outside world of a mission: the true helicopter, flown by the commands through the
limiter, command noise and gusts; the laser in the true world; the rotor disc against the
walls. Only this module knows the truth; the mission hands its readings to the onboard side."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotornav.config import Settings
from rotornav.control.limiter import Limiter
from rotornav.geometry import Pose2
from rotornav.sensors.laser import LaserRangeFinder, LaserScan
from rotornav.sim.disturbances import Disturbances
from rotornav.vehicle.model import Helicopter, flip_frame, heading, position
from rotornav.vehicle.trim import trim


@dataclass
class SimStep:
    """What one command step did: the controls the vehicle received (rad), the wind
    (rotornav frame, m/s), and where the rotor disc first touched a wall (None: it did not)."""

    applied: np.ndarray
    wind: np.ndarray
    collision: tuple[float, float] | None


class Simulator:
    """The true vehicle starts trimmed at ``start`` (z = ``altitude_m``, default
    ``mission.altitude_m``), in hover or, with ``speed_mps``, in forward flight along its
    heading. ``world`` None is free space: no walls to touch and no laser. The disturbances
    are the mission's unless given (the manoeuvres bring their own)."""

    def __init__(self, world, settings: Settings, start: Pose2, rng: np.random.Generator,
                 disturbances: Disturbances | None = None, speed_mps: float = 0.0, altitude_m: float | None = None):
        self.world, self.settings, self.rng = world, settings, rng
        self.helicopter = Helicopter(settings.vehicle)
        self.start_trim = trim(self.helicopter, speed_mps)
        self.state = self.start_trim.state.copy()
        self.state[6] = -start.psi
        z = settings.mission.altitude_m if altitude_m is None else altitude_m
        self.state[12:15] = flip_frame([start.x, start.y, z])
        self.applied = self.start_trim.controls.copy()
        self.limiter = Limiter(settings.control)
        m = settings.mission
        self.disturbances = disturbances or Disturbances(m.wind_sigma_mps, m.command_noise, m.command_noise_deg)
        self.laser = LaserRangeFinder(settings.laser)
        self.radius_m = settings.vehicle.radius_m
        self.t = 0.0
        self._stuck: np.ndarray | None = None  # the ranges a stuck laser repeats

    @property
    def pose(self) -> Pose2:
        """The true pose in the plane (rotornav frame)."""
        p = position(self.state)
        return Pose2(float(p[0]), float(p[1]), heading(self.state))

    def _fault(self, start_s: float, length_s: float = math.inf) -> bool:
        """Whether a fault that begins at ``start_s`` (negative: never) is on now."""
        return 0 <= start_s <= self.t < start_s + length_s

    def _wind(self) -> np.ndarray:
        m = self.settings.mission
        if self._fault(m.gust_burst_start_s, m.gust_burst_s):
            wind = self.rng.normal(0.0, m.gust_burst_sigma_mps, 3)
        else:
            wind = self.disturbances.wind(self.rng)
        if self._fault(m.wind_step_start_s):  # a steady wind on top of the gusts, from then on
            a = math.radians(m.wind_step_deg)
            wind = wind + m.wind_step_mps * np.array([math.cos(a), math.sin(a), 0.0])
        return wind

    def step(self, command, dt_s: float) -> SimStep:
        """Flies ``command`` (rad) for ``dt_s``: noise, then the limiter, then the model (RK4
        at about ``vehicle.sim_dt_s``) in this step's gust; the disc is checked against the
        walls at each laser period within the step (in free space: one stretch, no check)."""
        applied = self.limiter(self.disturbances.noisy(command, self.rng), self.applied, dt_s)
        wind = self._wind()
        n = 1 if self.world is None else max(1, round(dt_s * self.settings.laser.rate_hz))
        substeps = max(1, math.ceil(dt_s / n / self.settings.vehicle.sim_dt_s))
        states = self.helicopter.simulate(self.state, np.tile(applied, (n, 1)), dt_s / n, substeps,
                                          wind=np.tile(flip_frame(wind), (n, 1)))
        collision = None
        if self.world is not None:
            xy = np.array([position(s)[:2] for s in states[1:]])
            free = self.world.disc_free(xy[:, 0], xy[:, 1], self.radius_m)
            if not np.all(free):
                k = int(np.argmin(free))
                collision = (float(xy[k, 0]), float(xy[k, 1]))
        self.state, self.applied = states[-1], applied
        self.t += dt_s
        return SimStep(applied, wind, collision)

    def scan(self) -> LaserScan:
        """A scan from the true pose (the laser kept level); during a fault, nothing (a
        blackout), random ranges (garbage) or the scan taken when it began (a stuck laser)."""
        scan = self.laser.scan(self.world, self.pose, self.rng, stamp=self.t)
        m = self.settings.mission
        if self._fault(m.blackout_start_s, m.blackout_s):
            ranges = np.full(len(scan.ranges), np.nan)
        elif self._fault(m.garbage_start_s, m.garbage_s):
            ranges = self.rng.uniform(scan.range_min, min(scan.range_max, 30.0), len(scan.ranges))
        elif self._fault(m.stuck_start_s, m.stuck_s):
            self._stuck = self._stuck if self._stuck is not None else scan.ranges
            ranges = self._stuck
        else:
            self._stuck = None
            return scan
        return LaserScan(ranges, scan.angle_min, scan.angle_increment, scan.range_min, scan.range_max, scan.stamp)

    def inertial(self) -> dict[str, float]:
        """The stabiliser's own sensing (model frames): roll, pitch, body rates, body heave
        velocity and height (z down), each with its noise."""
        m, s, rng = self.settings.mission, self.state, self.rng
        att, rate = math.radians(m.attitude_noise_deg), math.radians(m.rate_noise_deg_s)
        return {
            "phi": s[8] + rng.normal(0, att), "theta": s[7] + rng.normal(0, att),
            "p": s[3] + rng.normal(0, rate), "q": s[4] + rng.normal(0, rate), "r": s[5] + rng.normal(0, rate),
            "w": s[2] + rng.normal(0, m.altitude_noise_m), "z": s[14] + rng.normal(0, m.altitude_noise_m),
        }
