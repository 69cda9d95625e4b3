"""What a mission keeps besides flying: the 10 Hz telemetry, the SLAM estimates against the
truth, the wall time of each part, the map and plan snapshots; and the MissionResult they make."""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from rotornav.config import CONTROL_NAMES
from rotornav.geometry import Pose2, polyline_length, wrap_angle
from rotornav.vehicle.model import heading, position, velocity

OUTCOMES: tuple[str, ...] = ("reached", "collision", "unreachable", "timeout", "lost")
TIMING_FIELDS: tuple[str, ...] = ("wall_time_s", "real_time_factor", "time_share", "time_s")
PARTS_TIMED: tuple[str, ...] = ("slam", "planning", "control", "sim")

TELEMETRY_COLUMNS: tuple[str, ...] = (
    "t", "x", "y", "z", "psi", "vx", "vy", "vz", "phi", "theta",
    "x_est", "y_est", "z_est", "psi_est", "vx_est", "vy_est",
    *CONTROL_NAMES, *(f"{n}_applied" for n in CONTROL_NAMES),
    "regime", "slam_matched", "wind_x", "wind_y", "wind_z", "clearance_m",
    "vx_ref", "vy_ref", "vz_ref", "psi_ref",
)
# The unit of each telemetry column (SI; angles in rad; controls are blade pitch angles).
TELEMETRY_UNITS: dict[str, str] = {
    "t": "s", **{n: "m" for n in ("x", "y", "z", "x_est", "y_est", "z_est")},
    **{n: "rad" for n in ("psi", "phi", "theta", "psi_est", "psi_ref", *CONTROL_NAMES, *(f"{c}_applied" for c in CONTROL_NAMES))},
    **{n: "mps" for n in ("vx", "vy", "vz", "vx_est", "vy_est", "wind_x", "wind_y", "wind_z", "vx_ref", "vy_ref", "vz_ref")},
    "clearance_m": "m",
}


@dataclass
class Snapshot:
    """The map and the plan at one planning cycle, for the figures (the map max-pooled to
    ``cell_m``)."""

    time_s: float
    counts: np.ndarray
    x0: float
    y0: float
    cell_m: float
    waypoints: np.ndarray
    field_xy: np.ndarray
    true_xy: np.ndarray
    estimated_xy: np.ndarray
    status: str


@dataclass
class MissionResult:
    """What a mission did: outcome and reason, the 10 Hz telemetry (rotornav frame, SI, rad),
    the SLAM estimates against the truth, counts, timing, the map, snapshots."""

    outcome: str
    reason: str
    world_name: str
    start: Pose2
    goal: tuple[float, float]
    telemetry: dict[str, np.ndarray]
    slam_t: np.ndarray
    slam_estimated: np.ndarray   # rows x, y, psi at each SLAM update (start included)
    slam_true: np.ndarray        # rows x, y, psi: the truth then
    slam_matched: np.ndarray
    replans: int
    replans_blocked: int         # of them, those forced by new obstacles across the path
    hovers: int
    time_s: dict[str, float]     # wall time per part: slam, planning, control, sim
    wall_time_s: float
    optimal_length_m: float
    grid: object
    explored_m2: float
    snapshots: list[Snapshot] = field(default_factory=list)
    slam_graph: dict | None = None  # global SLAM's submaps, map moves and closures (GlobalSlam.summary); None: one map
    scans: list = field(default_factory=list)  # the scan of each SLAM update after the seeding, when kept (Recorder keep_scans)

    @property
    def flight_time_s(self) -> float:
        return float(self.telemetry["t"][-1]) if len(self.telemetry["t"]) else 0.0

    @property
    def flown_length_m(self) -> float:
        xy = np.column_stack((self.telemetry["x"], self.telemetry["y"]))
        return polyline_length(xy)

    def slam_errors(self) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and heading (deg) errors of each SLAM estimate after the seeding scan."""
        d = self.slam_estimated[1:] - self.slam_true[1:]
        return np.hypot(d[:, 0], d[:, 1]), np.degrees(np.abs(wrap_angle(d[:, 2])))

    def summary(self) -> dict:
        pos, head = self.slam_errors()
        rms = lambda v: float(np.sqrt(np.mean(np.square(v)))) if len(v) else math.nan  # noqa: E731
        quarter = max(1, len(pos) // 4)
        total = sum(self.time_s.values())
        ratio = self.flown_length_m / self.optimal_length_m if self.optimal_length_m > 0 else math.nan
        return {
            "outcome": self.outcome, "reason": self.reason, "world": self.world_name,
            "start": [self.start.x, self.start.y, self.start.psi], "goal": list(self.goal),
            "flight_time_s": self.flight_time_s, "flown_length_m": self.flown_length_m,
            "optimal_length_m": self.optimal_length_m, "length_ratio": ratio,
            "slam_position_rms_m": rms(pos), "slam_position_max_m": float(pos.max()) if len(pos) else math.nan,
            "slam_heading_rms_deg": rms(head), "slam_heading_max_deg": float(head.max()) if len(head) else math.nan,
            "slam_position_rms_first_quarter_m": rms(pos[:quarter]), "slam_position_rms_last_quarter_m": rms(pos[-quarter:]),
            "slam_updates": int(len(self.slam_matched) - 1), "slam_failed": int((~self.slam_matched[1:]).sum()),
            "replans": self.replans, "replans_blocked": self.replans_blocked, "hovers": self.hovers, "explored_m2": self.explored_m2,
            "min_wall_clearance_m": float(np.min(self.telemetry["clearance_m"])) if len(self.telemetry["t"]) else math.nan,
            "time_share": {k: (v / total if total > 0 else 0.0) for k, v in self.time_s.items()},
            "time_s": dict(self.time_s),
            "wall_time_s": self.wall_time_s,
            "real_time_factor": self.flight_time_s / self.wall_time_s if self.wall_time_s > 0 else math.nan,
            **({"slam_graph": self.slam_graph} if self.slam_graph is not None else {}),
        }


class Recorder:
    """Keeps a mission's record as it flies; the truth it reads (``world``, the simulator's
    state) is only recorded, never handed to the onboard parts."""

    def __init__(self, world, start: Pose2, radius_m: float, keep_scans: bool = False) -> None:
        self.world, self.start, self.radius_m, self.keep_scans = world, start, radius_m, keep_scans
        self.scans: list = []
        self.wall0 = time.perf_counter()
        self.time_s = {part: 0.0 for part in PARTS_TIMED}
        self.rows: list[tuple] = []
        self.snapshots: list[Snapshot] = []
        first = (start.x, start.y, start.psi)
        self.slam_t, self.slam_estimated, self.slam_true, self.slam_matched = [0.0], [first], [first], [True]
        self.true_xy: list[tuple[float, float]] = [(start.x, start.y)]
        self.estimated_xy: list[tuple[float, float]] = [(start.x, start.y)]

    @contextmanager
    def timed(self, part: str, sign: float = 1.0):
        """Adds the wall time of the block to ``part``'s; ``sign`` -1 takes it back out (the
        record's own work inside a timed block)."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.time_s[part] += sign * (time.perf_counter() - t0)

    def slam(self, t: float, estimated: Pose2, truth: Pose2, matched: bool, scan=None) -> None:
        """One SLAM update: the estimate and the truth at ``t`` (and its scan, when kept)."""
        if self.keep_scans and scan is not None:
            self.scans.append(scan)
        self.slam_t.append(t)
        self.slam_estimated.append((estimated.x, estimated.y, estimated.psi))
        self.slam_true.append((truth.x, truth.y, truth.psi))
        self.slam_matched.append(matched)

    def track(self, truth: Pose2, estimated: Pose2) -> None:
        """The true and estimated positions after a command step, for the snapshots."""
        self.true_xy.append((truth.x, truth.y))
        self.estimated_xy.append((estimated.x, estimated.y))

    def snapshot(self, t: float, grid, plan, every_s: float = 2.0, cell_m: float = 0.05, force: bool = False) -> None:
        """The map and ``plan`` at ``t``: the first, any plan not simply flying, and one every
        ``every_s`` (flight.png picks three of them); every one when scans are kept (the bag's /map)."""
        if not (force or self.keep_scans or not self.snapshots or plan.status != "flying" or t - self.snapshots[-1].time_s >= every_s):
            return
        pooled, x0, y0, cell = grid.pooled_counts(cell_m)
        field_xy = plan.field.states[:, :2].copy() if plan.field is not None else np.zeros((0, 2))
        self.snapshots.append(Snapshot(t, pooled, x0, y0, cell, plan.waypoints.copy(), field_xy,
                                       np.array(self.true_xy), np.array(self.estimated_xy), plan.status))

    def row(self, t: float, true_state, estimated_state, command, step, regime: str, matched: bool | None,
            reference: tuple[np.ndarray, float]) -> None:
        """One telemetry row: the truth, the estimate, the command and what the vehicle got,
        the flight regime, the SLAM flag (-1: no update this step), the gust, the clearance,
        the reference's velocity (m/s, map frame) and heading (rad) then."""
        s, e = true_state, estimated_state
        p, v = position(s), velocity(s)
        clearance = float(self.world.nearest_distance(np.array([p[0]]), np.array([p[1]]))[0]) - self.radius_m
        flag = -1 if matched is None else int(matched)
        ve = velocity(e)
        self.rows.append((t, *p, heading(s), *v, s[8], s[7], *position(e), heading(e), ve[0], ve[1],
                          *command, *step.applied, regime, flag, *step.wind, clearance, *reference[0], reference[1]))

    def telemetry(self) -> dict[str, np.ndarray]:
        """The rows as columns (TELEMETRY_COLUMNS)."""
        if not self.rows:
            return {c: np.zeros(0) for c in TELEMETRY_COLUMNS}
        out = {}
        for name, values in zip(TELEMETRY_COLUMNS, zip(*self.rows)):
            out[name] = np.array(values, dtype=object if name == "regime" else float)
        out["slam_matched"] = out["slam_matched"].astype(int)
        return out

    def result(self, outcome: str, reason: str, goal, replans: int, replans_blocked: int, hovers: int,
               optimal_length_m: float, grid, slam_graph: dict | None = None) -> MissionResult:
        """The mission's result, the wall time taken up to now."""
        return MissionResult(outcome, reason, self.world.name, self.start, goal, self.telemetry(), np.array(self.slam_t),
                             np.array(self.slam_estimated), np.array(self.slam_true),
                             np.array(self.slam_matched, dtype=bool), replans, replans_blocked, hovers,
                             dict(self.time_s), time.perf_counter() - self.wall0, optimal_length_m, grid,
                             explored_m2(grid), self.snapshots, slam_graph, self.scans)


def explored_m2(grid) -> float:
    """Area of the map's hit cells' bounding box, m^2: how much of the building was seen."""
    b = grid.bounds
    return 0.0 if b is None else float((b[2] - b[0]) * (b[3] - b[1]))


__all__ = ["MissionResult", "OUTCOMES", "PARTS_TIMED", "Recorder", "Snapshot", "TELEMETRY_COLUMNS",
           "TELEMETRY_UNITS", "TIMING_FIELDS", "explored_m2"]
