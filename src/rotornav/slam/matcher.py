"""ScanMatcher: the paper's Algorithm 1 (scan against virtual scans of the hit grid), in C++."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotornav import _core
from rotornav.config import MatcherSettings
from rotornav.geometry import Pose2
from rotornav.sensors.laser import LaserScan
from rotornav.slam.grid import OccupancyGrid


@dataclass(frozen=True)
class MatchResult:
    """What a match found. Errors are range errors in m; counts are beams."""

    pose: Pose2            # estimated sensor pose, global frame
    error: float           # mean truncated range error in sigmas (the objective) at the estimate; inf: no match
    inlier_rms_m: float    # RMS range error of the common points within the gate, m
    inlier_error: float    # mean error of the common points within the gate, in sigmas
    points: int            # points common to the real and the virtual scan
    inliers: int           # of which within the gate
    valid_points: int      # valid beams of the real scan
    iterations: int        # objective evaluations, all passes
    passes: int            # search passes: 1 + re-casts done
    coarse_score: float    # mean likelihood at the coarse start's best pose; -1 when not run
    scan_hessian: np.ndarray | None = None  # with a prior: the objective's 2 x 2 Hessian in x, y at the estimate, per m^2
    prior_hessian: np.ndarray | None = None  # ... and the prior's, in the same units
    profile: tuple[np.ndarray, float, float] | None = None  # with a prior and profile_half_m: the weakest direction (unit, global), the likelihood's mean offset along it (m) and variance (m^2)

    def scan_share(self) -> np.ndarray | None:
        """With a prior: the 2 x 2 share of the estimate's move from the guess that the scan
        made, H_scan (H_scan + H_prior)^-1 (the scan's Hessian clipped to positive
        semi-definite): near the identity where the scan fixes the position, near zero
        along an aisle where the guess did. None without a prior."""
        if self.scan_hessian is None or not np.all(np.isfinite(self.scan_hessian)):
            return None
        w, v = np.linalg.eigh(0.5 * (self.scan_hessian + self.scan_hessian.T))
        hs = (v * np.maximum(w, 0.0)) @ v.T
        return hs @ np.linalg.inv(hs + self.prior_hessian)

    def scan_measurement(self, points: float) -> tuple[Pose2, np.ndarray]:
        """With a prior: what the scan alone says of the position, as a pose and a 2 x 2
        information (1/m^2, global frame) for a filter that fuses it with the prior's source.

        The information is ``points`` times the objective's Hessian (the objective is a mean
        over the scan's points, which the map correlates: it counts as ``points`` independent
        ones). With the likelihood profile (``profile``), along the weakest direction the pose
        moves to the profile's mean, where the match held by the prior stops at the minimum
        nearest the guess, and the information there is at most one over the profile's
        variance: where the objective has several minima along an aisle, its curvature at one
        of them overstates what the scan knows. Raises without a prior."""
        if self.scan_hessian is None:
            raise ValueError("scan_measurement needs a match made with a prior (guess_cov)")
        information = points * self.scan_hessian
        pose = self.pose
        if self.profile is not None:
            w, mean, var = self.profile
            along = float(w @ information @ w)
            information = information + (min(along, 1.0 / var) - along) * np.outer(w, w)
            pose = Pose2(pose.x + mean * w[0], pose.y + mean * w[1], pose.psi)
        return pose, information

    @property
    def inlier_fraction(self) -> float:
        return self.inliers / self.points if self.points else 0.0


def core_settings(s: MatcherSettings, threshold: int, max_range_m: float, noise: tuple[float, float]) -> _core.MatchSettings:
    """The C++ settings struct from the pydantic model (degrees become radians); ``noise`` is
    the believed range noise (m, fraction of the range: the grid's range_noise_m and _rel)."""
    c = _core.MatchSettings()
    c.step_xy_m, c.step_psi_rad = s.step_xy_m, math.radians(s.step_psi_deg)
    c.max_step_xy_m, c.max_step_psi_rad = s.max_step_xy_m, math.radians(s.max_step_psi_deg)
    c.tol_xy_m, c.tol_psi_rad = s.tol_xy_m, math.radians(s.tol_psi_deg)
    c.grow, c.shrink, c.max_evaluations = s.grow, s.shrink, s.max_evaluations
    c.sigma_m, c.sigma_rel, c.gate = s.map_sigma_m + noise[0], noise[1], s.gate
    c.jump_m, c.norm, c.min_points = s.jump_m, 1 if s.norm == "l1" else 2, s.min_points
    c.threshold, c.virtual_window_m, c.max_range_m, c.recasts = threshold, s.virtual_window_m, max_range_m, s.recasts
    c.virtual_window_rel, c.virtual_recentre, c.first_stride = s.virtual_window_rel, s.virtual_recentre, s.first_stride
    c.recast_xy_m, c.recast_psi_rad = s.recast_xy_m, math.radians(s.recast_psi_deg)
    c.coarse_xy_m, c.coarse_psi_rad = s.coarse_xy_m, math.radians(s.coarse_psi_deg)
    c.coarse_res_psi_rad = math.radians(s.coarse_res_psi_deg)
    c.coarse_max_range_m, c.coarse_stride, c.coarse_candidates = s.coarse_max_range_m, s.coarse_stride, s.coarse_candidates
    c.coarse_skip_error, c.coarse_if_moved_m = s.coarse_skip_error, s.coarse_if_moved_m
    c.coarse_retry_error, c.coarse_retry_candidates = s.coarse_retry_error, s.coarse_retry_candidates
    c.refine_radius_xy_m, c.refine_radius_psi_rad = s.refine_radius_xy_m, math.radians(s.refine_radius_psi_deg)
    c.coarse_prior_xy, c.coarse_prior_psi = s.coarse_prior_xy, s.coarse_prior_psi / math.radians(1.0) ** 2
    c.profile_half_m, c.profile_steps, c.profile_points = s.profile_half_m, s.profile_steps, s.prior_points
    return c


def bnb_levels(window_m: float, res_m: float) -> int:
    """Pooled levels the branch and bound needs: one block of the top level spans the window."""
    cells = 2 * math.ceil(window_m / res_m) + 1
    return max(0, math.ceil(math.log2(cells)))


class ScanMatcher:
    """Finds the pose at which a real scan best fits virtual scans of the grid.

    Starting from a guess it casts a virtual scan, roto-translates the real scan by a
    candidate shift into the guess's polar frame, keeps the points both scans cover,
    scores the truncated range error, and searches the shift by an adaptive pattern
    search; with ``recasts`` > 0 it re-casts at the improved estimate and searches again,
    and with a coarse window it first runs a correlative search around the guess.
    """

    def __init__(self, settings: MatcherSettings | None = None, **fields) -> None:
        if settings is not None and fields:
            raise TypeError("pass either a MatcherSettings or its fields, not both")
        self.settings = settings if settings is not None else MatcherSettings(**fields)
        self._field = _core.LikelihoodField()
        self._field_grid = None  # the grid the field was built from ...
        self._field_hits = 0  # ... and how many hits it held then
        self._field_whole = False  # the field covers its whole grid, which no longer changes (freeze)

    @property
    def coarse(self) -> bool:
        """True when the correlative coarse start runs before the pattern search."""
        return self.settings.coarse_xy_m > 0 or self.settings.coarse_psi_deg > 0

    def _likelihood_field(self, grid: OccupancyGrid, guess: Pose2):
        """The coarse start's field, rebuilt when the guess left its area or the map grew."""
        s = self.settings
        if self._field_whole and self._field_grid is grid:
            return self._field
        cx, cy = self._field.center if not self._field.empty else (math.inf, math.inf)
        stale = (
            self._field_grid is not grid
            or math.hypot(guess.x - cx, guess.y - cy) > s.coarse_refresh_m
            or grid._grid.hits_added - self._field_hits > s.coarse_refresh_hits
        )
        if stale:
            reach = s.coarse_max_range_m + s.coarse_xy_m + s.coarse_refresh_m
            self._field.build(grid._grid, guess.x, guess.y, reach, s.coarse_res_m, grid.hit_threshold,
                              bnb_levels(s.coarse_xy_m, s.coarse_res_m))
            self._field_grid, self._field_hits = grid, grid._grid.hits_added
        return self._field

    def freeze(self, grid: OccupancyGrid) -> None:
        """For a grid that will not change (a finished submap): the coarse start's field is
        built once over all of it, and every later match against it reuses that field."""
        b = grid.bounds
        if b is None or not self.coarse:
            return
        s = self.settings
        reach = 0.5 * max(b[2] - b[0], b[3] - b[1]) + s.coarse_xy_m + s.coarse_res_m
        self._field.build(grid._grid, 0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3]), reach, s.coarse_res_m, grid.hit_threshold,
                          bnb_levels(s.coarse_xy_m, s.coarse_res_m))
        self._field_grid, self._field_hits, self._field_whole = grid, grid._grid.hits_added, True

    def check_grid(self, grid: OccupancyGrid) -> None:
        """Raises ValueError when these settings read what ``grid`` does not keep: the heading
        refinement reads the grid's surface evidence."""
        if self.settings.surface_heading_steps > 0 and grid._surfaces is None:
            raise ValueError("matcher.surface_heading_steps > 0 reads the grid's surface evidence: "
                             "set grid.surface_block_m > 0 too, or the steps to 0")

    def match(self, scan: LaserScan, guess: Pose2, grid: OccupancyGrid, guess_cov=None) -> MatchResult:
        """Matches ``scan`` against ``grid`` from ``guess`` (global frame). With ``guess_cov``,
        the guess's 2 x 2 position covariance (m^2, global frame), the guess is also a prior:
        the search minimises the objective plus d' inv(guess_cov) d / (2 prior_points) for a
        position d away from the guess, the objective being a mean over the scan's points
        that counts as ``prior_points`` independent ones."""
        self.check_grid(grid)
        noise = (grid.settings.range_noise_m, grid.settings.range_noise_rel)
        c = core_settings(self.settings, grid.hit_threshold, scan.range_max, noise)
        if guess_cov is not None:
            cov = np.asarray(guess_cov, dtype=float)
            if cov.shape != (2, 2) or not np.all(np.isfinite(cov)) or not np.allclose(cov, cov.T) \
                    or np.linalg.eigvalsh(cov)[0] <= 0:
                raise ValueError(f"guess_cov must be a symmetric positive-definite 2 x 2 covariance in m^2, got {guess_cov!r}")
            a = np.linalg.inv(cov) / (2.0 * self.settings.prior_points)
            c.prior_xx, c.prior_xy, c.prior_yy = float(a[0, 0]), float(a[0, 1]), float(a[1, 1])
        field = self._likelihood_field(grid, guess) if self.coarse else None
        r = _core.match_scan(grid._grid, field, scan.ranges, scan.angle_min, scan.angle_increment,
                             scan.range_min, scan.range_max, guess.x, guess.y, guess.psi, c)
        hessians = (None, None)
        if guess_cov is not None:
            hessians = (np.array([[r.hxx, r.hxy], [r.hxy, r.hyy]]),
                        2.0 * np.array([[c.prior_xx, c.prior_xy], [c.prior_xy, c.prior_yy]]))
        profile = None
        if math.isfinite(r.profile_var_m2):
            profile = (np.array([r.profile_wx, r.profile_wy]), r.profile_mean_m, r.profile_var_m2)
        psi = r.psi
        s = self.settings
        if s.surface_heading_steps > 0 and math.isfinite(r.error):
            refined, _ = grid._surfaces.refine_heading(
                r.x, r.y, r.psi, scan.angle_min, scan.angle_increment, scan.ranges, scan.range_min, scan.range_max,
                c.sigma_m, c.sigma_rel, s.surface_sigma_m, s.gate, s.surface_heading_steps, s.surface_radius_m,
                s.surface_radius_sigmas, s.surface_max_ratio, s.surface_min_hits, s.min_points)
            psi = r.psi + s.surface_heading_weight * (refined - r.psi)  # a share of the way: both err
        return MatchResult(Pose2(r.x, r.y, psi), r.error, r.inlier_rms_m, r.inlier_error, r.points, r.inliers,
                           r.valid_points, r.iterations, r.passes, r.coarse_score, *hessians, profile)
