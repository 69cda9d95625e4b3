"""Replays a recorded laser log through Slam: the guess of each scan is the last estimate
moved on by the last estimated motion (no odometry is used), the first scan seeds the map
at the log's first reference pose (or the origin)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rotornav.config import Settings
from rotornav.geometry import Pose2
from rotornav.io.logs import LaserLog
from rotornav.slam.slam import Estimate, Slam

@dataclass
class ReplayResult:
    """Estimates of every scan, and the reference poses where the log has them."""

    slam: Slam
    estimates: list[Estimate]
    references: list[Pose2] | None

    def summary(self) -> dict:
        times = np.array([e.time_s for e in self.estimates]) * 1e3
        matched = sum(e.matched for e in self.estimates)
        return {
            "scans": len(self.estimates),
            "matched": matched,
            "rejected": len(self.estimates) - matched,
            "matched_fraction": matched / max(1, len(self.estimates)),
            "map_updates": sum(e.map_updated for e in self.estimates),
            "restarts": len(self.slam.submaps),
            "time_per_scan_ms": {"median": float(np.median(times)), "p95": float(np.percentile(times, 95))},
        }


def replay(log: LaserLog, settings: Settings, progress: Callable[[int, Estimate], None] | None = None,
           motion: str = "velocity") -> ReplayResult:
    """Runs Slam over every scan of ``log``; ``motion`` is the guess's motion model (see
    Slam.predict)."""
    slam = Slam(settings.slam, settings.grid)
    start = log[0].reference or Pose2()
    unmatched = 0  # scans in a row
    for k, record in enumerate(log):
        guess = start if k == 0 else slam.predict(record.scan.stamp if log.stamps_usable else None, motion)
        if 0 < settings.slam.restart_after <= unmatched:
            estimate, unmatched = slam.restart(record.scan, guess), 0  # lost: a new map from here
        else:
            estimate = slam.update(record.scan, guess)
            unmatched = 0 if estimate.matched else unmatched + 1
        if progress:
            progress(k, estimate)
    refs = [r.reference for r in log] if log.has_reference else None
    return ReplayResult(slam, slam.estimates, refs)
