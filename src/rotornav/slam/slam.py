"""Slam: model-free localisation and mapping from laser scans alone (no vehicle model, no odometry)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from rotornav.config import GridSettings, SlamSettings
from rotornav.geometry import Pose2, wrap_angle
from rotornav.sensors.laser import LaserScan
from rotornav.slam.grid import OccupancyGrid
from rotornav.slam.matcher import MatchResult, ScanMatcher


@dataclass(frozen=True)
class ScanMatch:
    """A scan matched against the map (Slam.match), before the map takes it."""

    guess: Pose2                 # where the match started, global frame
    result: MatchResult | None   # the matcher's; None: the map was empty and the scan seeds it
    good: bool                   # error, inlier share and count within the settings, inside the gate
    time_s: float                # wall time of the match

    @property
    def pose(self) -> Pose2:
        """The matched pose when the match is good; else the guess (a bad match says nothing better)."""
        return self.result.pose if self.good and self.result is not None else self.guess


@dataclass(frozen=True)
class Estimate:
    """The outcome of one SLAM update. Velocities are NaN until two stamped estimates exist."""

    pose: Pose2                  # estimated sensor pose, global frame
    stamp: float                 # time of the scan, s
    matched: bool                # the match was good (or this scan seeded the map)
    map_updated: bool            # the scan was added to the map
    error: float                 # the match's mean inlier error, in sigmas of the range noise
    inlier_fraction: float       # share of the common points within the gate
    points: int                  # points common to the real and the virtual scan
    iterations: int              # objective evaluations of the search
    time_s: float                # wall time of the update
    velocity_global: tuple[float, float]  # (xdot, ydot) in the global frame, m/s
    velocity_body: tuple[float, float]    # (u forward, v left) in the body frame, m/s
    yaw_rate: float              # rad/s
    match: MatchResult | None    # the matcher's full result; None for the seeding scan


class Slam:
    """Scan matching against the paper's hit-count grid.

    ``match`` matches a scan from a guess and leaves the map alone; ``integrate`` adds a scan
    at a pose the caller settled on (the match's, or the match fused with the caller's own
    estimate); ``update`` is the two in one. The first scan seeds the map at the known start
    pose given as its guess. Every later scan is matched from its guess; a good match (inlier
    error, inlier share and count within the settings) updates the map, as the paper requires. With ``key_distance_m``
    or ``key_angle_deg`` set, only scans that moved that far from the last added one are
    added, which keeps a stable map between key scans.

    The start pose is the only absolute knowledge. While the map is young (``anchor_scans``),
    the seeding scans (the first, and with ``anchor_rest_scans`` those added at rest at the
    start pose by ``add_seed_scan``) are matched again, now and then, against the map of the
    scans added since, and the map is moved so that their mean match sits at the start pose
    again (``anchor_corrections`` lists each move): the first matches, made against a young
    map, would otherwise set the heading of everything mapped after them, and each match
    drawn into new ground bends the map a little more. Without ``anchor_rest_scans`` the
    scans at rest end the anchoring: they hold the heading themselves.
    """

    def __init__(self, settings: SlamSettings | None = None, grid: GridSettings | None = None) -> None:
        self.settings = settings if settings is not None else SlamSettings()
        self.grid = OccupancyGrid(grid)
        self.matcher = ScanMatcher(self.settings.matcher)
        self.matcher.check_grid(self.grid)  # at once, not at the first match
        self.estimates: list[Estimate] = []
        self.submaps: list[OccupancyGrid] = []  # maps given up by restart, oldest first
        self.anchor_corrections: list[Pose2] = []  # each move of the map by re-anchoring, oldest first
        self._last_key: Pose2 | None = None
        self._seed_pose: Pose2 | None = None  # the known start pose, while anchoring is on
        self._seed_scans: list[tuple[LaserScan, LaserScan]] | None = None  # the seeds, as taken and as mapped
        self._since_seed: list[tuple[LaserScan, Pose2]] | None = None  # scans mapped after them, as mapped
        self._next_anchor = 0  # re-anchor when _since_seed holds this many
        self._last_ranges: np.ndarray | None = None  # the last scan matched, to tell a stuck laser by

    @property
    def last(self) -> Estimate | None:
        return self.estimates[-1] if self.estimates else None

    def predict(self, stamp: float | None = None, model: str = "velocity") -> Pose2:
        """A guess with no odometry, from the last matched (or map-seeding) estimates.

        ``velocity``: the last of them moved on by the motion between the last two (scaled
        by the time step when the stamps allow it, at most ``predict_max_scale`` times);
        ``translation``: the same displacement (in the global frame) with the heading kept;
        ``previous``: the last of them. A restart's seed counts as one of them: the new map
        hangs on it. The last pose when there is only one; raises when there is none.
        """
        if model not in ("velocity", "translation", "previous"):
            raise ValueError(f"unknown motion model {model!r}; use velocity, translation or previous")
        good = [e for e in self.estimates[-50:] if e.matched or e.map_updated]  # a restart's seed anchors too
        if not good:
            if not self.estimates:
                raise ValueError("Slam.predict needs at least one estimate (the start pose)")
            return self.estimates[-1].pose
        last = good[-1]
        if len(good) < 2 or model == "previous":
            return last.pose
        prev = good[-2]
        step = prev.pose.between(last.pose)
        dt_last = last.stamp - prev.stamp
        scale = 1.0
        if stamp is not None and dt_last > 0 and stamp - last.stamp > 0:
            scale = min((stamp - last.stamp) / dt_last, self.settings.predict_max_scale)
        if model == "translation":
            p, q = prev.pose, last.pose
            return Pose2(q.x + scale * (q.x - p.x), q.y + scale * (q.y - p.y), q.psi)
        return last.pose.compose(Pose2(step.x * scale, step.y * scale, step.psi * scale))

    def _is_key(self, pose: Pose2) -> bool:
        """Whether a good scan at ``pose`` enters the map: it moved key_distance_m or turned
        key_angle_deg since the last one that did (a criterion set to 0 is not used; both 0:
        every good scan)."""
        s = self.settings
        if self._last_key is None or (s.key_distance_m <= 0 and s.key_angle_deg <= 0):
            return True
        d = self._last_key.between(pose)
        moved = s.key_distance_m > 0 and math.hypot(d.x, d.y) >= s.key_distance_m
        turned = s.key_angle_deg > 0 and abs(math.degrees(d.psi)) >= s.key_angle_deg
        return moved or turned

    def match(self, scan: LaserScan, guess: Pose2, max_shift_m: float | None = None, guess_cov=None) -> ScanMatch:
        """Algorithm 1: ``scan`` matched against the map from ``guess``; the map is not
        changed. On an empty map there is nothing to match: the scan will seed it at the
        guess (the known start pose), if it holds matcher.min_points returns. With
        ``max_shift_m``, a match that moves the pose farther than that from the guess is no
        match (an innovation gate, for guesses known to be good: a predicted pose). With ``guess_cov`` (the guess's 2 x 2 position
        covariance, m^2, from a caller that predicts it, such as the mission's onboard model),
        the guess is a prior of the match (ScanMatcher.match): where the scan cannot tell
        positions apart, the guess decides. A scan equal to the one before, to the bit, is
        no match (``repeat_is_stuck``): a stuck laser repeats itself, a live one never does."""
        t0 = time.perf_counter()
        # A live laser never repeats a scan to the bit (its noise alone tells two apart): a repeat is a stuck sensor.
        stale = self.settings.repeat_is_stuck and self._last_ranges is not None \
            and np.array_equal(scan.ranges, self._last_ranges, equal_nan=True) and bool(scan.valid.any())
        self._last_ranges = scan.ranges
        if stale:
            return ScanMatch(guess, None, False, time.perf_counter() - t0)
        if self.grid.empty:  # the scan seeds the map, unless it saw too little to (a blackout): no match then
            seeds = int(scan.valid.sum()) >= self.settings.matcher.min_points
            return ScanMatch(guess, None, seeds, time.perf_counter() - t0)
        result = self.matcher.match(scan, guess, self.grid, guess_cov)
        good = self._good(result) and (
            max_shift_m is None or math.hypot(result.pose.x - guess.x, result.pose.y - guess.y) <= max_shift_m)
        return ScanMatch(guess, result, good, time.perf_counter() - t0)

    def integrate(self, scan: LaserScan, pose: Pose2, match: ScanMatch | None = None) -> Estimate:
        """The map update: ``scan`` taken at ``pose`` enters the map, and the estimate is
        recorded. ``pose`` is the caller's: a good match's own pose, or that match fused with
        the caller's prediction (the mission's Kalman filter). With ``match``, a bad one keeps
        the scan out of the map; without, the pose is trusted (mapping at known poses). Only
        key scans enter a map that has one (``key_distance_m``, ``key_angle_deg``)."""
        t0 = time.perf_counter()
        result = match.result if match is not None else None
        matched = match.good if match is not None else True
        seeding = self.grid.empty
        if result is None:
            error, fraction, points, iterations = 0.0, 1.0, int(scan.valid.sum()), 0
        else:
            error, fraction, points, iterations = result.inlier_error, result.inlier_fraction, result.points, result.iterations
        updated = False
        vg, vb, yaw_rate = self._velocities(pose, scan.stamp)  # in the frame of the last estimate
        if matched and self._is_key(pose):
            mapped = self._as_mapped(scan)
            updated = self.grid.integrate(mapped, pose) > 0
            if updated:
                self._last_key = pose
                move = self._record_for_anchor(scan, mapped, pose, seeding=seeding)
                if move is not None:
                    pose = move.compose(pose)  # the estimate in the re-anchored map's frame
        spent = time.perf_counter() - t0 + (match.time_s if match is not None else 0.0)
        estimate = Estimate(pose, scan.stamp, matched, updated, error, fraction, points, iterations,
                            spent, vg, vb, yaw_rate, result)
        self.estimates.append(estimate)
        return estimate

    def update(self, scan: LaserScan, guess: Pose2, max_shift_m: float | None = None, guess_cov=None) -> Estimate:
        """``match`` and ``integrate`` in one, for a caller with no estimate of its own: a good
        match's pose is the estimate and where the scan enters the map; after a bad one the
        estimate is the guess, and the map is left alone."""
        match = self.match(scan, guess, max_shift_m, guess_cov)
        return self.integrate(scan, match.pose, match)

    def restart(self, scan: LaserScan, pose: Pose2) -> Estimate:
        """Gives up the map (kept in ``submaps``) and starts a new one, seeded with ``scan``
        at ``pose``: after the pose was lost, matching against the old map from a wrong guess
        only adds wrong matches to it. The estimate is not a match (``matched`` False); the
        velocities still come from the estimates before it."""
        t0 = time.perf_counter()
        self.submaps.append(self.grid)
        self.grid = OccupancyGrid(self.grid.settings)
        self.matcher = ScanMatcher(self.settings.matcher)  # its likelihood field belongs to the old map
        self._end_anchoring()  # a guessed seed is nothing to anchor to
        updated = self.grid.integrate(scan, pose) > 0
        self._last_key = pose if updated else None
        vg, vb, yaw_rate = self._velocities(pose, scan.stamp)
        estimate = Estimate(pose, scan.stamp, False, updated, math.nan, math.nan, int(scan.valid.sum()), 0,
                            time.perf_counter() - t0, vg, vb, yaw_rate, None)
        self.estimates.append(estimate)
        return estimate

    def add_seed_scan(self, scan: LaserScan) -> None:
        """Adds a scan taken at rest at the start pose to the map the first scan seeded; only
        before any other scan. With ``anchor_rest_scans`` re-anchoring then matches it too (the
        mean match of twenty seeds is far less noisy than one: one seed matched against the
        map of 160 scans is 0.07 deg off, one sigma); without, it ends the anchoring."""
        if self.grid.empty or len(self.estimates) != 1:
            raise ValueError("add_seed_scan needs the seeding scan first and no other scan since")
        mapped = self._as_mapped(scan)
        self.grid.integrate(mapped, self.estimates[0].pose)
        if not self.settings.anchor_rest_scans:
            self._end_anchoring()
        elif self._seed_scans is not None:
            self._seed_scans.append((scan, mapped))

    def _as_mapped(self, scan: LaserScan) -> LaserScan:
        """The scan as it enters the map: its beams cut at map_range_max_m when that is set."""
        s = self.settings
        if s.map_range_max_m > 0 and s.map_range_max_m < scan.range_max:
            return LaserScan(scan.ranges, scan.angle_min, scan.angle_increment, scan.range_min,
                             max(s.map_range_max_m, scan.range_min * 1.001), scan.stamp)
        return scan

    def _good(self, match: MatchResult) -> bool:
        """Whether a match is good enough to trust and to map: its inliers' error, share and count."""
        s = self.settings
        return (math.isfinite(match.error) and match.inlier_error <= s.max_error
                and match.inlier_fraction >= s.min_inlier_fraction and match.inliers >= s.min_inliers)

    def _record_for_anchor(self, scan: LaserScan, mapped: LaserScan, pose: Pose2, seeding: bool) -> Pose2 | None:
        """Keeps what re-anchoring needs: the seed, then the scans mapped after it. Returns the
        move of the map when this scan set off a re-anchoring that moved it."""
        n = self.settings.anchor_scans
        if seeding:
            if n > 0 and not self.submaps:
                self._seed_pose, self._seed_scans, self._since_seed = pose, [(scan, mapped)], []
                self._next_anchor = min(10, n)
            return None
        if self._since_seed is None:
            return None
        self._since_seed.append((mapped, pose))
        move = None
        if len(self._since_seed) == self._next_anchor:
            move = self._reanchor()
            if self._next_anchor >= n:
                self._end_anchoring()  # the map is grown
            else:
                self._next_anchor = min(2 * self._next_anchor, n)
        return move

    def _end_anchoring(self) -> None:
        """No more re-anchoring: what it kept is let go."""
        self._seed_pose, self._seed_scans, self._since_seed = None, None, None

    def _reanchor(self) -> Pose2 | None:
        """Matches each seed against the map of the scans added since them and moves the map
        (and those scans' poses) so that the seeds' mean match sits at the start pose again; no
        move when no seed matches well."""
        since = OccupancyGrid(self.grid.settings)
        for mapped, pose in self._since_seed:
            since.integrate(mapped, pose)
        matcher = ScanMatcher(self.settings.matcher)
        found = [m.pose for m in (matcher.match(seed, self._seed_pose, since) for seed, _ in self._seed_scans)
                 if self._good(m)]
        if not found:
            return None
        # Their mean, taken relative to the start pose so that no heading wraps.
        mean = self._seed_pose.compose(Pose2.from_array(np.mean([self._seed_pose.between(p).as_array() for p in found], axis=0)))
        move = self._seed_pose.compose(mean.inverse())  # old map frame -> the start pose's frame
        grid = OccupancyGrid(self.grid.settings)
        for _, seed_mapped in self._seed_scans:
            grid.integrate(seed_mapped, self._seed_pose)
        self._since_seed = [(mapped, move.compose(pose)) for mapped, pose in self._since_seed]
        for mapped, pose in self._since_seed:
            grid.integrate(mapped, pose)
        self.grid = grid  # the matcher rebuilds its coarse field for a new grid
        self._last_key = move.compose(self._last_key) if self._last_key is not None else None
        self.anchor_corrections.append(move)
        return move

    def whole_map(self) -> OccupancyGrid:
        """The map with every given-up submap merged in (each where its estimates put it: with
        no loop closure they need not line up); the map itself when there was no restart."""
        if not self.submaps:
            return self.grid
        whole = OccupancyGrid(self.grid.settings)
        for g in [*self.submaps, self.grid]:
            whole.merge(g)
        return whole

    def _velocities(self, pose: Pose2, stamp: float):
        """Velocities from the displacement since the last estimate: global, body, yaw rate."""
        nan2 = (math.nan, math.nan)
        if not self.estimates:
            return nan2, nan2, math.nan
        last = self.estimates[-1]
        dt = stamp - last.stamp
        if not dt > 0:
            return nan2, nan2, math.nan
        vx, vy = (pose.x - last.pose.x) / dt, (pose.y - last.pose.y) / dt
        c, s = math.cos(pose.psi), math.sin(pose.psi)
        return (vx, vy), (c * vx + s * vy, -s * vx + c * vy), wrap_angle(pose.psi - last.pose.psi) / dt
