"""Replays a recorded laser log through Slam: the guess of each scan is the last estimate
moved on by the last estimated motion (no odometry is used), the first scan seeds the map
at the log's first reference pose (or the origin)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rotornav.config import Settings
from rotornav.geometry import Pose2
from rotornav.io.logs import LaserLog
from rotornav.slam.global_slam import GlobalSlam
from rotornav.slam.pose_graph import IllPosedGraph
from rotornav.slam.slam import Estimate, Slam


@dataclass
class ReplayResult:
    """Estimates of every scan (global SLAM: at their optimised poses), the reference poses
    where the log has them, and the wall time of each scan's step (s)."""

    slam: Slam | GlobalSlam
    estimates: list[Estimate]
    references: list[Pose2] | None
    times_s: list[float]
    stamps_usable: bool = True  # the log's times say how long it ran
    failed: str | None = None  # why the run stopped early (an ill-posed graph); the estimates are the last good ones

    def summary(self) -> dict:
        times = np.array(self.times_s) * 1e3
        matched = sum(e.matched for e in self.estimates)
        local = self.slam.local if isinstance(self.slam, GlobalSlam) else self.slam
        out = {
            "scans": len(self.estimates),
            "matched": matched,
            "rejected": len(self.estimates) - matched,
            "matched_fraction": matched / max(1, len(self.estimates)),
            "map_updates": sum(e.map_updated for e in self.estimates),
            "restarts": len(local.submaps),
            "time_per_scan_ms": {"median": float(np.median(times)), "p95": float(np.percentile(times, 95))},
            "slam_time_s": float(times.sum() / 1e3),
            "log_duration_s": self.estimates[-1].stamp - self.estimates[0].stamp if self.stamps_usable else None,
        }
        if isinstance(self.slam, GlobalSlam):
            out.update(self.slam.summary())
        return out


def preset_for(log: LaserLog) -> tuple[str | None, str]:
    """The preset a log's own data call for, and why (one line): ``recorded-log`` for sparse,
    key-framed logs (beams 0.5 deg or more apart, scans 0.2 s or more apart, or reference poses
    0.2 m or more apart: the shared CARMEN logs are 1 deg, 1 to 3 s and about 1 m), else None,
    the defaults, which are made for a dense sensor (the simulator's 40 Hz UTM-30LX): laid on
    a 40 Hz bag, the recorded-log choices shrank a straight 9.9 m path by 11 %."""
    increment_deg = float(np.degrees(np.median([abs(r.scan.angle_increment) for r in log.records])))
    dt_s = float(np.median(np.diff([r.scan.stamp for r in log.records]))) if log.stamps_usable and len(log) > 1 else math.nan
    step_m = math.nan
    if log.has_reference and len(log) > 1:
        step_m = float(np.median([math.hypot(b.reference.x - a.reference.x, b.reference.y - a.reference.y)
                                  for a, b in zip(log.records, log.records[1:])]))
    seen = f"{increment_deg:.2f} deg beams" + (f", {dt_s:.3f} s" if math.isfinite(dt_s) else "") \
        + (f", {step_m:.2f} m" if math.isfinite(step_m) else "") + " between scans (medians)"
    sparse = increment_deg >= 0.5 or dt_s >= 0.2 or step_m >= 0.2  # NaN compares False: unknown is not sparse
    return ("recorded-log", f"{seen}: sparse, key-framed") if sparse else (None, f"{seen}: dense, the defaults")


def replay(log: LaserLog, settings: Settings, progress: Callable[[int, Estimate], None] | None = None,
           motion: str = "velocity") -> ReplayResult:
    """Runs the SLAM over every scan of ``log``: global SLAM (submaps, closures, the pose
    graph) when ``slam.graph.submap_scans`` > 0, else the local Slam, which starts a new map
    after ``restart_after`` unmatched scans. ``motion`` is the guess's motion model (see
    Slam.predict); the first scan seeds the map at the log's first reference pose."""
    start = log[0].reference or Pose2()
    stamps = log.stamps_usable
    times: list[float] = []
    if settings.slam.graph.submap_scans > 0:
        g, failed = GlobalSlam(settings.slam, settings.grid), None
        for k, record in enumerate(log):
            t0 = time.perf_counter()
            try:
                estimate = g.add(record.scan, start if k == 0 else g.predict(record.scan.stamp if stamps else None, motion))
            except IllPosedGraph as error:
                failed = f"scan {k}: {error}"
                break
            times.append(time.perf_counter() - t0)
            if progress:
                progress(k, estimate)
        estimates = g.estimates()  # after a failure, the last good trajectory: the scans before it
        refs = [r.reference for r in log.records[: len(estimates)]] if log.has_reference else None
        return ReplayResult(g, estimates, refs, times[: len(estimates)], log.stamps_usable, failed)
    slam = Slam(settings.slam, settings.grid)
    unmatched = 0  # scans in a row
    for k, record in enumerate(log):
        t0 = time.perf_counter()
        guess = start if k == 0 else slam.predict(record.scan.stamp if stamps else None, motion)
        if 0 < settings.slam.restart_after <= unmatched:
            estimate, unmatched = slam.restart(record.scan, guess), 0  # lost: a new map from here
        else:
            estimate = slam.update(record.scan, guess)
            unmatched = 0 if estimate.matched else unmatched + 1
        times.append(time.perf_counter() - t0)
        if progress:
            progress(k, estimate)
    refs = [r.reference for r in log] if log.has_reference else None
    return ReplayResult(slam, slam.estimates, refs, times, log.stamps_usable)
