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

# Settings that suit recorded SICK-class logs (1 deg beams, about 1 cm noise, key-framed with
# up to 1.5 m and 90 deg between scans) better than the simulated Hokuyo's defaults.
# `rotornav slam --config FILE` lays a file over these.
LOG_PRESET = {
    # No free-space evidence: with it mit-csail matched 53 % instead of 100 % (its 1 deg
    # beams, 2 cm cells and scans up to a metre apart leave few crossings to weigh).
    # Three joining hits between consecutive returns of one surface: 1 deg beams leave far
    # walls as dots. Measured with the map restarts: intel 98.5 -> 98.7 % matched, aces
    # 97.3 -> 99.1 % (RPE 4.2 -> 3.6 cm), mit-csail ATE 0.29 -> 0.12 m.
    # No surface evidence and no heading refinement on it: one-degree beams leave a
    # neighbourhood a few returns metres apart. With it (its noise set to 1 cm), aces matched
    # 96.8 % instead of 98.6 % (RPE 3.24 -> 3.66 cm) and mit-csail's ATE went from 0.13 to 9.5 m.
    # No sided hits: from a few returns a degree apart a neighbourhood's normal is poor, and
    # with them aces's RPE went from 3.24 to 3.53 cm (3.50 with the normals' noise set to 1 cm)
    # and each of its steps turned 0.3 cm sideways against the reference (0.01 cm without).
    "grid": {"cell_m": 0.02, "free_ratio": 0.0, "join_points": 3, "surface_block_m": 0.0, "sided_hits": False},
    "slam": {
        "max_error": 1.5,
        "min_inliers": 30,
        "key_distance_m": 0.0,
        "key_angle_deg": 0.0,
        "matcher": {
            "surface_heading_steps": 0,
            "sigma_m": 0.03,
            "sigma_rel": 0.0,
            "min_points": 20,
            "virtual_window_m": 0.1,
            "virtual_window_rel": 0.0,
            # No mean shift: with three steps aces matched 98.2 % (4 new maps) instead of 99.1 %
            # and mit-csail's ATE went from 0.12 to 0.21 m (intel gained: 98.7 -> 99.1 %). With
            # the window at 0.2 m as well: RPE aces 3.38 cm (99.1 %), intel 2.38 cm (99.1 %), but
            # mit-csail matched 99.5 %, and its one new map took the ATE to 3.1 m.
            "virtual_recentre": 0,
            "recasts": 2,  # key-framed scans move far: with one re-cast mit-csail matched 84 % instead of 100 %
            "coarse_xy_m": 1.5,
            "coarse_psi_deg": 100.0,
            "coarse_res_m": 0.05,
            "coarse_res_psi_deg": 0.25,  # about a field cell at 15 m: far points pin the heading
            "coarse_max_range_m": 80.0,  # the far end of a corridor fixes the position along it
            "coarse_candidates": 3,
            "coarse_prior_xy": 0.05,
            "coarse_prior_psi": 0.00002,
            "coarse_refresh_hits": 1,
            "refine_radius_xy_m": 0.1,
            "refine_radius_psi_deg": 1.5,
        },
        # A scan that does not match starts a new map: from a lost pose every later match
        # against the old map went wrong too. Measured (matched scans, median RPE): intel
        # 55 %, 14.5 cm without; with 1, 2, 3 unmatched in a row 98.5, 97.8, 96.4 %, 2.6 cm
        # (before the joined returns).
        "restart_after": 1,
        # No re-anchoring at the first pose: it is GMapping's, not a known truth, and scans a
        # metre apart leave the seed little overlap with the map grown since. With it: mit-csail
        # ATE 0.12 -> 0.22 m, intel 6.1 -> 9.5 m, aces 24.7 -> 27.1 m.
        "anchor_scans": 0,
    },
}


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
