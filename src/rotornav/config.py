"""Every setting of rotornav as pydantic models; the defaults are the seed paper's setup.

Load a YAML file with :func:`load_settings`, print the defaults with ``rotornav config``.
A wrong value is refused with a :class:`ConfigError` naming the setting, the value and
what is allowed.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

WorldKind = Literal["office", "maze", "warehouse", "pillars", "dead-end"]
WORLD_KINDS: tuple[str, ...] = ("office", "maze", "warehouse", "pillars", "dead-end")
# The helicopter's controls in the order of every control vector.
CONTROL_NAMES: tuple[str, ...] = ("theta0", "theta1c", "theta1s", "theta_tr")


class ConfigError(ValueError):
    """A setting was refused; the message names the setting, its value and what is allowed."""


class _Settings(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)  # NaN or inf is never a setting


class LaserSettings(_Settings):
    """The 2D laser range finder; defaults: Hokuyo UTM-30LX as in the paper's setup."""

    range_min_m: float = Field(0.1, gt=0, description="closest range the sensor reports, m")
    range_max_m: float = Field(30.0, gt=0, le=1000, description="farthest range the sensor reports, m")
    fov_deg: float = Field(270.0, gt=0, le=360, description="field of view, centred on the body x axis, deg")
    increment_deg: float = Field(0.25, gt=0, le=10, description="angle between consecutive beams, deg")
    rate_hz: float = Field(40.0, gt=0, le=1000, description="scans per second")
    range_noise: float = Field(0.015, ge=0, le=0.5, description="range noise, one sigma, as a fraction of the range (paper: 1.5 %)")
    range_noise_steps_m: list[tuple[float, float]] = Field(default_factory=list, description="noise by range added to the proportional one: [[up to m, sigma m], ...] increasing, the last beyond; utm30lx")
    dropout: float = Field(0.0, ge=0, lt=1, description="probability that a beam reads NaN, to simulate faults")

    @model_validator(mode="after")
    def _check_ranges(self) -> LaserSettings:
        if self.range_min_m >= self.range_max_m:
            raise ValueError(
                f"range_min_m ({self.range_min_m}) must be below range_max_m ({self.range_max_m})"
            )
        steps = self.range_noise_steps_m
        if any(not (r > 0 and 0 <= sg <= 10) for r, sg in steps) or any(a[0] >= b[0] for a, b in zip(steps, steps[1:])):
            raise ValueError(f"range_noise_steps_m must be [[range m > 0, sigma m in 0..10], ...] with ranges increasing, got {steps}")
        if self.fov_deg / self.increment_deg > 100000:
            raise ValueError(
                f"fov_deg / increment_deg = {self.fov_deg / self.increment_deg:.0f} beams; at most 100000 allowed"
            )
        return self

    @property
    def n_beams(self) -> int:
        """Beams per scan: both ends of the field of view are included, unless it is a full turn."""
        steps = round(self.fov_deg / self.increment_deg)
        return steps if self.fov_deg >= 360.0 else steps + 1

    @property
    def angle_min_rad(self) -> float:
        """Angle of the first beam from the body x axis, rad (counter-clockwise positive)."""
        return -math.radians(self.fov_deg) / 2.0

    @property
    def increment_rad(self) -> float:
        return math.radians(self.increment_deg)


class GridSettings(_Settings):
    """The SLAM occupancy grid of hit counts."""

    cell_m: float = Field(0.01, ge=0.001, le=1.0, description="side of a grid cell, m (paper: 10 mm)")
    hit_threshold: int = Field(1, ge=1, le=65535, description="hits a cell needs to count as an obstacle in virtual scans and coarse grids")
    range_noise_m: float = Field(0.0, ge=0, le=1, description="the laser's range noise as the SLAM believes it, one sigma: a constant part, m ...")
    range_noise_rel: float = Field(0.015, ge=0, le=0.5, description="... plus this fraction of the range (the paper's 1.5 %); the matcher, surfaces and margins use it")
    free_ratio: float = Field(0.15, ge=0, le=100, description="> 0: the matcher reads a cell as free when its hits are at most this times the beams that crossed it; 0: hits alone")
    free_margin_m: float = Field(0.1, ge=0, le=1, description="a beam crosses the cells up to this short of its return, m ...")
    free_margin_sigmas: float = Field(8.0, ge=0, le=100, description="... plus this many sigmas of the believed range noise: a wall's own noisy band is not worn away")
    free_min_incidence_deg: float = Field(20.0, ge=0, lt=90, description="a beam meeting its surface at less than this angle frees no cell (it runs along the noisy band), deg")
    sided_hits: bool = Field(True, description="each hit counts for the side of its surface it faces, a virtual ray reads the side facing it; false: the paper's")
    join_points: int = Field(0, ge=0, le=64, description="> 0: this many hits interpolated between two consecutive returns of one surface; 0: one hit per return")
    join_max_step_rel: float = Field(0.05, ge=0, le=10, description="two consecutive returns are one surface when their ranges differ by at most this fraction of the nearer ...")
    join_max_step_m: float = Field(0.05, ge=0, le=10, description="... plus this, m")
    surface_block_m: float = Field(0.04, ge=0, le=1, description="> 0: straight-surface evidence in blocks of this side (and 2 to 16 times it) for the heading refinement, m; 0: none")
    surface_window_m: float = Field(0.3, gt=0, le=5, description="a surface neighbourhood spans about this across the beams (range times bearing), m")


class MatcherSettings(_Settings):
    """The scan matcher (the paper's Algorithm 1) and what rotornav adds to it."""

    step_xy_m: float = Field(0.05, gt=0, le=5, description="first pattern-search step in x and y, m")
    step_psi_deg: float = Field(1.0, gt=0, le=45, description="first pattern-search step in heading, deg")
    max_step_xy_m: float = Field(0.4, gt=0, le=10, description="largest step in x and y after growing, m")
    max_step_psi_deg: float = Field(6.0, gt=0, le=90, description="largest heading step after growing, deg")
    tol_xy_m: float = Field(0.0005, gt=0, le=0.5, description="the search ends when the x and y steps are below this, m")
    tol_psi_deg: float = Field(0.01, gt=0, le=5, description="... and the heading step below this, deg")
    grow: float = Field(2.0, ge=1, le=10, description="step factor after a successful move")
    shrink: float = Field(0.5, gt=0, lt=1, description="step factor after a failed move")
    max_evaluations: int = Field(400, ge=10, le=100000, description="objective evaluations per search pass")
    map_sigma_m: float = Field(0.01, gt=0, le=1, description="the map's own range error, one sigma, m, added to grid.range_noise_*: errors are scored in their sigmas")
    gate: float = Field(3.0, gt=0, le=100, description="errors beyond this many sigmas count as this: outliers and occlusions")
    jump_m: float = Field(0.1, gt=0, le=10, description="no interpolation across a virtual-scan jump larger than this, m")
    norm: Literal["l1", "l2"] = Field("l1", description="error norm: l1 (mean absolute) or l2 (mean squared)")
    first_stride: int = Field(2, ge=1, le=64, description="the first search pass uses every k-th beam; each re-cast halves k, and the last pass uses all")
    min_points: int = Field(20, ge=3, le=100000, description="fewer points common to both scans: no match")
    virtual_window_m: float = Field(0.06, ge=0, le=1, description="> 0: a virtual ray ends at the hit-weighted middle of the cells within this depth, m; 0 (and _rel 0): the first hit")
    virtual_window_rel: float = Field(0.15, ge=0, le=1, description="... plus this fraction of the range: a wall thickened by range noise is crossed whole (0.25 without virtual_recentre)")
    virtual_recentre: int = Field(3, ge=0, le=20, description="the depth window is centred again on its middle this often (a mean shift); 0: the window past the first hit")
    recasts: int = Field(1, ge=0, le=10, description="the virtual scan is cast again at the improved pose and searched this often; 0: the paper's Algorithm 1")
    recast_xy_m: float = Field(0.002, ge=0, le=1, description="no re-cast after a pass that moved less than this, m ...")
    recast_psi_deg: float = Field(0.03, ge=0, le=10, description="... and turned less than this, deg")
    coarse_xy_m: float = Field(0.3, ge=0, le=10, description="half-width of the correlative coarse start in x and y, m; 0 turns it off")
    coarse_psi_deg: float = Field(7.0, ge=0, le=180, description="half-width of the coarse start in heading, deg")
    coarse_res_m: float = Field(0.05, gt=0, le=1, description="lattice step (and likelihood-field cell) of the coarse start, m; rounded to a multiple of the grid cell")
    coarse_res_psi_deg: float = Field(1.0, gt=0, le=10, description="heading step of the coarse start, deg")
    coarse_max_range_m: float = Field(20.0, gt=0, le=1000, description="beams longer than this are left out of the coarse start, m")
    coarse_stride: int = Field(2, ge=1, le=64, description="the coarse start uses every k-th beam")
    coarse_candidates: int = Field(1, ge=1, le=50, description="the pattern search refines this many distinct best poses of the coarse start and keeps the lowest error")
    coarse_retry_error: float = Field(0.8, ge=0, le=100, description="> 0: above this error (sigmas) the coarse start's runners-up are refined too (not with a guess covariance); 0: never")
    coarse_retry_candidates: int = Field(3, ge=1, le=50, description="... up to this many in all")
    coarse_prior_xy: float = Field(0.0, ge=0, le=1000, description="the coarse start's score (0 to 1) loses this per m^2 of distance from the guess; 0: no prior")
    coarse_prior_psi: float = Field(0.0, ge=0, le=1000, description="... and this per deg^2 of turn from the guess")
    refine_radius_xy_m: float = Field(0.0, ge=0, le=10, description="> 0: the pattern search from a coarse pose stays within this of it, m; 0: unbounded")
    refine_radius_psi_deg: float = Field(0.0, ge=0, le=180, description="... and turns at most this from it, deg")
    coarse_skip_error: float = Field(0.0, ge=0, le=100, description="> 0: search from the guess first and skip the coarse start below this error (sigmas); 0: the coarse start always")
    coarse_if_moved_m: float = Field(0.3, ge=0, le=100, description="... unless that search moved farther than this from the guess, m; 0: no such check")
    coarse_refresh_m: float = Field(2.0, gt=0, le=100, description="rebuild the coarse start's likelihood field when the guess is this far from where it was built, m")
    coarse_refresh_hits: int = Field(20000, ge=1, description="... or when this many hits were added to the grid since")
    profile_half_m: float = Field(0.3, ge=0, le=5, description="> 0, with a prior: the objective's profile within this of the estimate, along the scan's weakest axis, m; 0: none")
    profile_steps: int = Field(31, ge=2, le=201, description="... at this many evenly spaced positions")
    prior_points: float = Field(500.0, gt=0, le=1e6, description="with a guess covariance P the search adds d' inv(P) d / (2 prior_points): the objective counts as this many points")
    surface_heading_steps: int = Field(2, ge=0, le=20, description="> 0: Gauss-Newton steps on the heading alone against the map's straight surfaces, after the search; 0: none")
    surface_heading_weight: float = Field(0.5, gt=0, le=1, description="the share of the way from the search's heading to the surface-refined one that the estimate moves")
    surface_radius_m: float = Field(0.15, gt=0, le=2, description="a point's surface is fitted over the blocks within this of it, m ...")
    surface_radius_sigmas: float = Field(3.0, ge=0, le=20, description="... or this many of its range sigmas, if more")
    surface_max_ratio: float = Field(0.05, gt=0, le=1, description="a fit counts as a surface when its scatter across is at most this times its scatter along")
    surface_min_hits: float = Field(10.0, ge=1, description="... and it holds at least this many hits")
    surface_sigma_m: float = Field(0.005, gt=0, le=1, description="the surface's own error, added in quadrature to the noise along its normal, m")


class GraphSettings(_Settings):
    """Global SLAM: submaps, loop closures and the pose graph (GTSAM iSAM2)."""

    submap_scans: int = Field(0, ge=0, le=100000, description="> 0: scans mapped into each submap (the next begins at half of them); 0: one map, no graph")
    scan_sigma_m: float = Field(0.002, gt=0, le=10, description="a match's relation to the node before it, one sigma along each axis, m ...")
    scan_sigma_per_m: float = Field(0.024, ge=0, le=10, description="... plus this per m between the two (the shared logs' RPE: 2.4 cm a 1 m step) ...")
    scan_sigma_deg: float = Field(0.02, gt=0, le=90, description="... and in heading, deg ...")
    scan_sigma_deg_per_m: float = Field(0.35, ge=0, le=90, description="... plus this per m between the two, deg (the shared logs: 0.37 deg a 1 m step)")
    motion_sigma_m: float = Field(0.5, gt=0, le=100, description="after unmatched scans, the motion guess's relation, one sigma, m ...")
    motion_sigma_deg: float = Field(10.0, gt=0, le=180, description="... and in heading, deg")
    closure_every: int = Field(5, ge=0, le=100000, description="a loop closure is tried every this many scans; 0: never")
    closure_sigmas: float = Field(4.0, gt=0, le=100, description="the graph's one-sigma doubt of scan and submap (iSAM2's marginals) times this widens the next four")
    closure_radius_m: float = Field(5.0, ge=0, le=1000, description="finished submaps whose middle lies within this (and the doubt) of the scan are searched, m")
    closure_window_m: float = Field(1.0, gt=0, le=50, description="half-width of a closure's branch-and-bound search in x and y, m, and the doubt ...")
    closure_window_max_m: float = Field(8.0, gt=0, le=100, description="... up to this, m")
    closure_window_deg: float = Field(10.0, gt=0, le=180, description="... and in heading, deg, and the doubt in heading")
    closure_max_error: float = Field(1.0, gt=0, le=100, description="a closure's inliers' mean error at most this (sigmas) ...")
    closure_min_inlier_fraction: float = Field(0.5, ge=0, le=1, description="... and at least this share of its points within the gate")
    closure_gate_m: float = Field(0.3, ge=0, le=100, description="a closure moves the scan at most this far from the graph's pose, and the doubt, m")
    closure_pair_nodes: int = Field(20, ge=1, le=100000, description="a closure joins only with another of the last this many nodes that agrees with it ...")
    closure_agree_m: float = Field(0.2, gt=0, le=100, description="... putting the two nodes within this of where the graph has them to each other, m ...")
    closure_agree_deg: float = Field(2.0, gt=0, le=180, description="... and within this in heading, deg")
    closure_sigma_m: float = Field(0.05, gt=0, le=10, description="a closure's relation, one sigma along each axis, m ...")
    closure_sigma_deg: float = Field(1.0, gt=0, le=90, description="... and in heading, deg")
    reconnect_scans: int = Field(10, ge=0, le=10000, description="after a restart, this many scans try to join the submap it left; 0: none")
    reconnect_window_m: float = Field(1.5, gt=0, le=50, description="half-width of their search in x and y, m ...")
    reconnect_window_deg: float = Field(90.0, gt=0, le=180, description="... and in heading, deg")
    robust_kernel: Literal["huber", "cauchy", "dcs", "geman-mcclure"] = Field("huber", description="the closures' robust kernel (GTSAM's m-estimators)")
    robust_k: float = Field(3.0, gt=0, le=100, description="... and its scale, in sigmas of the closure's relation")
    closure_iterations: int = Field(30, ge=0, le=1000, description="after a closure, iSAM2 updates at most this many more times ...")
    closure_settled_m: float = Field(0.001, ge=0, le=10, description="... until no node moves more than this in one, m: a long drift's closure settles over several")


class SlamSettings(_Settings):
    """Model-free SLAM: when a match counts, and the matcher's settings."""

    max_error: float = Field(1.1, gt=0, le=100, description="a match is good, and may update the map, when the mean error of its inliers is at most this many sigmas ...")
    min_inlier_fraction: float = Field(0.3, ge=0, le=1, description="... at least this share of its common points lie within the gate ...")
    min_inliers: int = Field(50, ge=1, description="... and at least this many")
    key_distance_m: float = Field(0.0, ge=0, le=100, description="a good scan is added to the map when the pose moved this far since the last one added, m ...")
    map_range_max_m: float = Field(0.0, ge=0, le=1000, description="> 0: only beams shorter than this enter the map (all are matched), m; 0: all")
    key_angle_deg: float = Field(0.0, ge=0, le=360, description="... or turned this much, deg; 0: not used (both 0: every good scan enters the map, as in the paper)")
    anchor_scans: int = Field(640, ge=0, le=100000, description="> 0: the seeds are matched again at 10, 20, 40, ... scans, up to this many, and the map moved back to them; 0: never")
    anchor_rest_scans: bool = Field(False, description="true: the scans taken at rest at the start join the seeds matched again; false: they end the anchoring")
    restart_after: int = Field(0, ge=0, le=1000, description="recorded logs: after this many unmatched scans in a row a new map is started at the guess; 0: never")
    predict_max_scale: float = Field(1.5, gt=0, le=1000, description="the velocity guess moves on by the last step times the ratio of the times, at most this")
    repeat_is_stuck: bool = Field(True, description="a scan equal to the last, to the bit, is a stuck laser's: no match (false for noise-free simulation)")
    matcher: MatcherSettings = Field(default_factory=MatcherSettings)
    graph: GraphSettings = Field(default_factory=GraphSettings)


class PlannerSettings(_Settings):
    """A* on a coarse grid, the potential field and the particle that flies it."""

    astar_cell_m: float = Field(0.1, gt=0, le=5, description="A* cell, m (the paper's 0.5 closes the 0.9 m doors the rotor fits through); a multiple of the SLAM cell")
    obstacle_hits: int = Field(2, ge=1, le=65535, description="for A*, a SLAM cell is an obstacle once hit this often (far, noisy hits seldom land twice in one cell)")
    astar_free_space: bool = Field(True, description="A* reads the cells the beams' crossings freed (grid.free_ratio) as free; the sight and clearance checks do not")
    heuristic: Literal["euclidean", "octile"] = Field("euclidean", description="A* heuristic")
    jump_points: bool = Field(False, description="A* by jump point search (the same lengths from fewer expansions, paths hugging walls); false: plain A*")
    inflation_margin_m: float = Field(0.05, ge=0, le=5, description="obstacles are inflated by the vehicle's radius plus this, m; with no path so, by the radius alone")
    unknown_padding_m: float = Field(3.0, ge=0, le=100, description="the A* grid reaches this far past the known map, start and goal; unknown cells are free, m")
    goal_tolerance_m: float = Field(0.3, gt=0, le=10, description="the goal counts as reached this close, m")
    map_noise_m: float = Field(0.05, ge=0, le=1, description="line-of-sight checks on the fine grid use the vehicle's radius less this (noisy hits lie before a wall), m")
    goal_intensity: float = Field(1.0, gt=0, le=1000, description="I_goal of the field: the attraction, N (fictitious)")
    obstacle_intensity: float = Field(0.2, ge=0, le=1000, description="I_obst of the field: repulsion per hit and metre of wall at 1 m, N")
    field_radius_m: float = Field(2.0, gt=0, le=50, description="obstacle cells farther than this exert no force, m")
    field_half_angle_deg: float = Field(60.0, gt=0, le=180, description="only cells within this angle of the heading push (paper: 60)")
    hit_cap: float = Field(5.0, gt=0, le=65535, description="a cell's hit count weighs at most this in the field")
    mass_kg: float = Field(1.0, gt=0, le=1000, description="fictitious mass of the particle")
    max_speed_mps: float = Field(1.0, gt=0, le=20, description="speed limit of the planned trajectory, m/s")
    min_turn_radius_m: float = Field(0.5, gt=0, le=50, description="minimum turning radius of the planned trajectory, m")
    dt_s: float = Field(0.05, gt=0, le=1, description="integration step of the particle, s")
    max_field_steps: int = Field(1500, ge=10, le=100000, description="a field trajectory ends after this many steps")
    turn_in_hover_deg: float = Field(60.0, gt=0, le=180, description="when the way on lies more than this off the heading, stop and turn in hover (the paper's regime 4)")
    squeeze_ratio: float = Field(0.7, ge=0, le=1, description="the rotor-alone path is taken when shorter than this times the path with the margin; 0: only when no other")


class VehicleSettings(_Settings):
    """The helicopter: Blade SR class (the paper's four numbers), the rest from the X-Cell
    model of Gavrilets et al. (2001) Froude-scaled by the rotor radii, 0.276 / 0.775 m
    (lengths x 0.356, masses x 0.045, inertias x 0.0057, speeds and times x 0.597)."""

    main_rotor_diameter_m: float = Field(0.552, gt=0, le=20, description="main rotor diameter, m (Blade SR)")
    tail_rotor_diameter_m: float = Field(0.082, gt=0, le=5, description="tail rotor diameter, m (Blade SR)")
    mass_kg: float = Field(0.340, gt=0, le=10000, description="take-off mass, kg (Blade SR)")
    length_m: float = Field(0.485, gt=0, le=30, description="fuselage length, m (Blade SR)")
    rotor_speed_rpm: float = Field(2674.0, gt=0, le=100000, description="main rotor speed, rpm (X-Cell 1600 rpm Froude-scaled; a Blade SR spins about 2700)")
    blades: int = Field(2, ge=2, le=8, description="main rotor blades (Blade SR)")
    chord_m: float = Field(0.0206, gt=0, le=2, description="main blade chord, m (X-Cell 58 mm scaled)")
    lift_slope: float = Field(5.5, gt=0, le=7, description="blade lift-curve slope, per rad (X-Cell)")
    profile_drag: float = Field(0.024, ge=0, le=0.2, description="blade profile drag coefficient (X-Cell)")
    induced_factor: float = Field(1.15, ge=1, le=2, description="induced power over ideal momentum theory (usual value for a real rotor)")
    lock_number: float = Field(5.0, gt=0, le=20, description="rho a c R^4 / I_b; 5.3 for a 6 g blade of this size (assumption); flapping time constant 16 / (gamma Omega)")
    hub_stiffness_nm_rad: float = Field(0.87, ge=0, le=1e5, description="flapping spring of the hub, N m/rad (X-Cell 54 scaled by length^4)")
    hub_height_m: float = Field(0.084, ge=0, le=5, description="rotor hub above the centre of gravity, m (X-Cell 0.235 m scaled)")
    inertia_kg_m2: tuple[float, float, float] = Field((0.00103, 0.00195, 0.0016), description="Ixx, Iyy, Izz about the centre of gravity, kg m^2 (X-Cell 0.18, 0.34, 0.28 scaled)")
    drag_area_m2: tuple[float, float, float] = Field((0.0127, 0.028, 0.019), description="fuselage flat-plate drag areas along x, y, z, m^2 (X-Cell 0.1, 0.22, 0.15 scaled)")
    tail_gear_ratio: float = Field(4.66, gt=0, le=20, description="tail rotor speed over main rotor speed (X-Cell)")
    tail_blades: int = Field(2, ge=2, le=8, description="tail rotor blades (Blade SR)")
    tail_chord_m: float = Field(0.012, gt=0, le=1, description="tail blade chord, m (assumption: usual for a 82 mm tail rotor; X-Cell scaled gives 10 mm)")
    tail_arm_m: float = Field(0.324, gt=0, le=10, description="tail rotor hub behind the centre of gravity, m (X-Cell 0.91 m scaled; fits the 485 mm length)")
    tail_height_m: float = Field(0.028, ge=-5, le=5, description="tail rotor hub above the centre of gravity, m (X-Cell 0.08 m scaled)")
    air_density: float = Field(1.225, gt=0, le=2, description="air density, kg/m^3 (sea level, ISA)")
    gravity: float = Field(9.80665, gt=0, le=30, description="gravitational acceleration, m/s^2")
    stabilizer: Literal["off", "damping", "hold"] = Field("hold", description="the attitude stabiliser the paper assumes: off, damping (rate gyros) or hold (rate and attitude feedback)")
    stab_rate_gain: tuple[float, float, float] = Field((0.02, 0.04, 0.08), description="rad of lateral cyclic, longitudinal cyclic and tail collective per rad/s of roll, pitch and yaw rate")
    stab_attitude_gain: tuple[float, float] = Field((0.15, 0.25), description="hold: rad of lateral and longitudinal cyclic per rad of roll and pitch")
    sim_dt_s: float = Field(0.01, gt=0, le=0.1, description="RK4 step of the nonlinear model that flies the true vehicle (sim), s")

    @property
    def radius_m(self) -> float:
        """Radius of the disc that stands for the vehicle in collision checks: the main rotor's."""
        return self.main_rotor_diameter_m / 2.0

    @property
    def omega_rad_s(self) -> float:
        """Main rotor speed, rad/s."""
        return self.rotor_speed_rpm * math.pi / 30.0


class ControlSettings(_Settings):
    """The inverse simulation and the limiter filter between it and the vehicle."""

    step_s: float = Field(0.1, gt=0, le=2, description="commands are computed and held this long: 10 Hz as in the paper, s")
    substeps: int = Field(10, ge=1, le=1000, description="integration steps of the model inside one command step")
    horizon_steps: int = Field(2, ge=1, le=50, description="the inverse simulation's controls, held this many steps, reach the outputs desired then; 1: the paper's")
    model: Literal["linear-aero", "linear", "nonlinear"] = Field("linear-aero", description="the model the inverse simulation integrates: linear-aero, linear (the paper's eq. 7) or nonlinear")
    trim_speeds_mps: tuple[float, ...] = Field((0.0, 2.0, 4.0, 6.0), min_length=1, description="forward speeds of the trim points the linear models are taken about (the nearest is used), m/s")
    bias_gain: float = Field(0.5, ge=0, le=1, description="linear models: this share of the last step's misprediction is added to their rates as a bias; 0: the paper's")
    max_iterations: int = Field(12, ge=1, le=100, description="Newton iterations per step")
    tolerance: float = Field(1e-6, gt=0, le=1, description="Newton ends when every weighted output residual is below this")
    fd_step_rad: float = Field(1e-4, gt=0, le=0.1, description="finite-difference step on the controls, rad")
    smoothing: float = Field(0.1, ge=0, le=1e6, description="penalty on each control's change between steps, per rad^2 (outputs weighted per m/s and rad); 0: exact")
    position_time_s: float = Field(0.5, gt=0, le=100, description="a position error is corrected by a velocity of error / this, s")
    limits_deg: dict[str, tuple[float, float]] = Field(
        default_factory=lambda: {"theta0": (-5.0, 15.0), "theta1c": (-8.0, 8.0), "theta1s": (-8.0, 8.0), "theta_tr": (-10.0, 30.0)},
        description="control limits, deg (usual RC helicopter blade-pitch ranges)")
    rates_deg_s: dict[str, float] = Field(
        default_factory=lambda: {"theta0": 200.0, "theta1c": 200.0, "theta1s": 200.0, "theta_tr": 400.0},
        description="control rate limits, deg/s (servos of 0.1 s per 60 deg through the linkage)")

    @model_validator(mode="after")
    def _check_controls(self) -> ControlSettings:
        for what in ("limits_deg", "rates_deg_s"):
            given = getattr(self, what)
            if set(given) != set(CONTROL_NAMES):
                raise ValueError(f"{what} needs exactly the controls {', '.join(CONTROL_NAMES)}; got {', '.join(given) or 'none'}")
        for name, (lo, hi) in self.limits_deg.items():
            if not lo < hi:
                raise ValueError(f"limits_deg.{name} = ({lo}, {hi}): the lower limit must be below the upper")
        for name, rate in self.rates_deg_s.items():
            if not rate > 0:
                raise ValueError(f"rates_deg_s.{name} = {rate}: must be > 0")
        return self


class SlalomSettings(_Settings):
    """ADS-33 slalom (the paper's eq. 9), Froude-scaled from the full-size course."""

    speed_mps: float = Field(5.67, gt=0, le=20, description="forward speed, m/s (ADS-33: 60 kn, x 0.184)")
    offset_m: float = Field(0.51, gt=0, le=50, description="lateral offset d of the gates from the centreline, m (ADS-33: 50 ft, x 0.0337)")
    length_m: float = Field(5.14, gt=0, le=500, description="distance L between gates along the centreline, m (ADS-33: 500 ft, x 0.0337)")
    lead_s: float = Field(1.0, ge=0, le=60, description="straight trim flight before and after the manoeuvre, s")
    altitude_tolerance_m: float = Field(0.103, gt=0, description="desired performance: altitude within this, m (ADS-33: 10 ft)")
    speed_tolerance_mps: float = Field(0.1, ge=0, description="desired performance: the speed along the course never below speed_mps less this, m/s (an assumption)")
    track_tolerance_m: float = Field(0.103, gt=0, description="desired performance: the lateral error from the track at most this, m (an assumption)")


class PirouetteSettings(_Settings):
    """ADS-33 pirouette (the paper's eqs. 10 and 11), Froude-scaled."""

    radius_m: float = Field(1.03, gt=0, le=100, description="circle radius R, m (ADS-33: 100 ft, x 0.0337)")
    speed_mps: float = Field(1.0, gt=0, le=10, description="lateral speed V round the circle, m/s (the circle and both transitions in 7.5 s, within the scaled 45 s x 0.184 = 8.3 s)")
    transition_s: float = Field(0.8, gt=0, le=60, description="acceleration and deceleration time t_trans, s")
    direction: Literal[1, -1] = Field(1, description="gamma: +1 clockwise, -1 counter-clockwise seen from above")
    lead_s: float = Field(1.0, ge=0, le=60, description="stabilised hover before and after, s")
    circle_tolerance_m: float = Field(0.103, gt=0, description="desired performance: within this of the circle, m (ADS-33: 10 ft)")
    altitude_tolerance_m: float = Field(0.031, gt=0, description="desired performance: altitude within this, m (ADS-33: 3 ft)")
    heading_tolerance_deg: float = Field(10.0, gt=0, description="desired performance: nose within this of the centre, deg (ADS-33: 10 deg)")
    time_limit_s: float = Field(8.3, gt=0, description="desired performance: circle and stabilised hover within this, s (ADS-33: 45 s, x 0.184)")


class ManeuverSettings(_Settings):
    """The ADS-33 manoeuvres and the disturbances they are flown in."""

    slalom: SlalomSettings = Field(default_factory=SlalomSettings)
    pirouette: PirouetteSettings = Field(default_factory=PirouetteSettings)
    wind_sigma_mps: float = Field(0.0, ge=0, le=20, description="wind gusts: a fresh N(0, sigma) on each earth axis every command step, m/s (paper: 0.2)")
    command_noise: float = Field(0.0, ge=0, le=1, description="command noise, one sigma, as a fraction of each command (paper: 2 %)")
    command_noise_deg: float = Field(0.0, ge=0, le=10, description="... plus this much, one sigma, on each command, deg (the paper's closed-loop figure: 0.5)")


class WorldSettings(_Settings):
    """Where the flight happens: a generated building or a map file."""

    kind: WorldKind = Field("office", description="generator: office, maze, warehouse, pillars or dead-end")
    seed: int = Field(0, ge=0, description="generator seed; one seed gives one building, bit for bit")
    wall_thickness_m: tuple[float, float] = Field((0.10, 0.25), description="generated walls are this thick, each drawn uniform in the range, m; (0, 0): walls of one face")
    movingai_cell_m: float = Field(0.5, gt=0, le=100, description="side of a Moving AI .map cell, m")
    map_resolution_m: float = Field(0.05, ge=0.001, le=10, description="pixel size of written map images, m")
    map_straighten_px: float = Field(1.0, ge=0, le=10, description="a map_server image's wall outlines are simplified to within this many pixels; 0: the pixel edges")
    log_cell_m: float = Field(0.03, ge=0.005, le=1, description="a world from a recorded log: its walls are the cells of this side, m")
    log_min_hits: int = Field(3, ge=1, le=10000, description="... that the log's returns hit at least this often at its reference poses (fewer: people, noise)")

    @model_validator(mode="after")
    def _thickness_range(self):
        lo, hi = self.wall_thickness_m
        if not (0.0 <= lo <= hi <= 1.0):
            raise ValueError(f"wall_thickness_m must be [low, high] with 0 <= low <= high <= 1 m, got {list(self.wall_thickness_m)}")
        return self


class MissionSettings(_Settings):
    """The closed loop: rates, flight regimes, what the simulator disturbs, when to give up."""

    slam_rate_hz: float = Field(5.0, gt=0, le=10, description="SLAM updates per second (the paper: 0.5 to 1), a divisor of the 10 Hz command rate")
    planner_rate_hz: float = Field(1.0, gt=0, le=10, description="planning cycles per second (the paper: 0.5 to 1); the plan is also renewed at once when new obstacles block it")
    max_time_s: float = Field(300.0, gt=0, le=1e5, description="the flight ends as a timeout after this, s")
    preflight_scans: int = Field(20, ge=0, le=10000, description="scans taken at rest at the known start before take-off, added to the map with the first")
    altitude_m: float = Field(1.0, gt=0, le=100, description="flight height above the floor, m")
    innovation_gate_m: float = Field(0.25, ge=0, le=10, description="> 0: a match farther than this from the onboard prediction is no match and stays out of the map, m; 0: none")
    innovation_gate_growth_mps: float = Field(1.0, ge=0, le=100, description="... widened by this per second since the last accepted match, m/s")
    safety_margin_m: float = Field(0.08, ge=0, le=1, description="the planner plans for the rotor's radius plus this: room for the tracking and SLAM errors, m")
    blend_s: float = Field(1.0, gt=0, le=10, description="the smoothing polynomial takes the velocity and heading from the estimate to the plan's over this, s")
    stop_decel_mps2: float = Field(2.0, gt=0, le=10, description="deceleration of the transition to hover, m/s^2; the flight is never faster than stopping at the end of the plan allows")
    turn_rate_deg_s: float = Field(90.0, gt=0, le=720, description="yaw rate of a turn in hover, deg/s")
    hover_speed_mps: float = Field(0.1, gt=0, le=2, description="the vehicle counts as hovering below this speed (estimated), m/s")
    recover_matches: int = Field(3, ge=1, le=100, description="after a failed match: good matches in a row, in hover, before the flight resumes")
    lost_after_s: float = Field(10.0, gt=0, le=600, description="outcome lost when SLAM has not matched for this long, s")
    position_filter: Literal["kalman", "alpha-beta"] = Field("kalman", description="how a match corrects the onboard estimate: kalman (weighed by the scan's information) or alpha-beta")
    kalman_position_noise_m: float = Field(0.0003, ge=0, le=1, description="kalman: the prediction's position noise per command step, one sigma, m")
    kalman_velocity_noise_mps: float = Field(0.004, ge=0, le=1, description="kalman: the prediction's velocity noise per command step, one sigma, m/s")
    kalman_match_floor_m: float = Field(0.003, ge=0, le=1, description="kalman: a match is never surer than this on any axis, one sigma, m (the map's own error)")
    kalman_prior_floor_m: float = Field(0.003, ge=0, le=1, description="kalman: the match's prior is never surer than this, one sigma, m")
    prediction_std_m: float = Field(0.01, ge=0, le=10, description="alpha-beta, > 0: the prediction is the match's prior, off by this per axis after a SLAM period, m; 0: no prior")
    velocity_gain: float = Field(0.3, gt=0, le=1, description="alpha-beta: share of a SLAM position innovation, per step, that corrects the onboard velocity estimate")
    attitude_noise_deg: float = Field(0.1, ge=0, le=10, description="the stabiliser's attitude sensing, one sigma, deg (an assumption)")
    rate_noise_deg_s: float = Field(0.5, ge=0, le=100, description="... and its rate sensing, one sigma, deg/s")
    altitude_noise_m: float = Field(0.01, ge=0, le=1, description="the stabiliser's height and climb-rate sensing, one sigma, m and m/s (an assumption)")
    wind_sigma_mps: float = Field(0.2, ge=0, le=20, description="wind gusts: a fresh N(0, sigma) on each earth axis every command step, m/s (paper: 0.2)")
    command_noise: float = Field(0.02, ge=0, le=1, description="command noise, one sigma, as a fraction of each command (paper: 2 %)")
    command_noise_deg: float = Field(0.0, ge=0, le=10, description="... plus this much on each command, deg (the paper's closed-loop figure: 0.5)")
    gust_burst_start_s: float = Field(-1.0, description="fault: a burst of stronger gusts starts at this time, s; negative: none")
    gust_burst_s: float = Field(2.0, gt=0, le=600, description="... lasting this long, s")
    gust_burst_sigma_mps: float = Field(1.0, ge=0, le=20, description="... with this sigma per axis, m/s")
    blackout_start_s: float = Field(-1.0, description="fault: every laser beam drops out from this time, s; negative: none")
    blackout_s: float = Field(2.0, gt=0, le=600, description="... for this long, s")
    garbage_start_s: float = Field(-1.0, description="fault: the laser reads random ranges from this time, s; negative: none")
    garbage_s: float = Field(2.0, gt=0, le=600, description="... for this long, s")
    stuck_start_s: float = Field(-1.0, description="fault: the laser repeats the scan it took at this time, s; negative: none")
    stuck_s: float = Field(2.0, gt=0, le=600, description="... for this long, s")
    wind_step_start_s: float = Field(-1.0, description="fault: a steady wind blows from this time on, s; negative: none")
    wind_step_mps: float = Field(1.5, ge=0, le=20, description="... at this speed, m/s")
    wind_step_deg: float = Field(90.0, ge=-360, le=360, description="... towards this heading (rotornav frame, from +x), deg")


class Settings(_Settings):
    """All settings of a run."""

    laser: LaserSettings = Field(default_factory=LaserSettings)
    grid: GridSettings = Field(default_factory=GridSettings)
    slam: SlamSettings = Field(default_factory=SlamSettings)
    planner: PlannerSettings = Field(default_factory=PlannerSettings)
    vehicle: VehicleSettings = Field(default_factory=VehicleSettings)
    control: ControlSettings = Field(default_factory=ControlSettings)
    maneuver: ManeuverSettings = Field(default_factory=ManeuverSettings)
    mission: MissionSettings = Field(default_factory=MissionSettings)
    world: WorldSettings = Field(default_factory=WorldSettings)

    @model_validator(mode="after")
    def _check_together(self) -> Settings:
        ratio = self.planner.astar_cell_m / self.grid.cell_m
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"planner.astar_cell_m ({self.planner.astar_cell_m}) must be a whole multiple of "
                             f"grid.cell_m ({self.grid.cell_m})")
        if self.slam.matcher.surface_heading_steps > 0 and self.grid.surface_block_m <= 0:
            raise ValueError(f"slam.matcher.surface_heading_steps ({self.slam.matcher.surface_heading_steps}) reads the "
                             "grid's surface evidence: set grid.surface_block_m > 0 too, or the steps to 0")
        return self

    def to_yaml(self, comments: bool = True) -> str:
        """The settings as YAML, each value followed by its description when ``comments``."""
        if not comments:
            return yaml.safe_dump(self.model_dump(), sort_keys=False)
        return "".join(_yaml_lines(self, 0))


class _FlowDumper(yaml.SafeDumper):
    """Writes repeated values in full: no &anchors and *aliases in a settings file."""

    def ignore_aliases(self, data) -> bool:
        return True


def _yaml_lines(model: BaseModel, depth: int):
    pad = "  " * depth
    for name, field in type(model).model_fields.items():
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            doc = (type(value).__doc__ or "").strip().splitlines()[0]
            yield f"{pad}{name}:  # {doc}\n"
            yield from _yaml_lines(value, depth + 1)
        else:
            text = yaml.dump(value, Dumper=_FlowDumper, default_flow_style=True, width=10000).strip()
            if text.endswith("\n..."):
                text = text[: -len("\n...")]
            text = text.removesuffix("...").strip()
            note = f"  # {field.description}" if field.description else ""
            yield f"{pad}{name}: {text}{note}\n"


def format_validation_error(error: ValidationError, source: str | None = None) -> str:
    """One line per refused setting: where, the dotted name, the value and what is allowed."""
    lines = []
    for item in error.errors():
        name = ".".join(str(p) for p in item["loc"]) or "(settings)"
        value = item.get("input")
        shown = "" if isinstance(value, dict) else f" = {value!r}"
        message = item["msg"].removeprefix("Value error, ")
        lines.append(f"{name}{shown}: {message}")
    head = f"invalid settings in {source}" if source else "invalid settings"
    return head + ":\n  " + "\n  ".join(lines)


def settings_from_dict(data: dict[str, Any], source: str | None = None) -> Settings:
    """Validates a nested dict of settings; missing ones take their defaults."""
    try:
        return Settings.model_validate(data)
    except ValidationError as error:
        raise ConfigError(format_validation_error(error, source)) from None


def merged(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``override`` laid over it, nested mappings merged key by key."""
    out = dict(base)
    for key, value in override.items():
        out[key] = merged(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


PRESETS = Path(__file__).parent / "presets"  # named settings files, chosen with --preset NAME


def preset_names() -> list[str]:
    """The named presets of rotornav/presets (paper, recorded-log, utm30lx, ...)."""
    return sorted(p.stem for p in PRESETS.glob("*.yaml"))


def preset_summary(name: str) -> str:
    """A preset's first comment line: what it is for."""
    first = next((line for line in _preset_path(name).read_text().splitlines() if line.startswith("#")), "#")
    return first.lstrip("# ").strip()


def _preset_path(name: str) -> Path:
    path = PRESETS / f"{name}.yaml"
    if not path.is_file():
        raise ConfigError(f"unknown preset {name!r}; the presets are {', '.join(preset_names())} (rotornav config --presets)")
    return path


def read_settings_file(path: str | Path) -> dict[str, Any]:
    """The mapping of settings a YAML file holds (unvalidated); errors name the file and line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise ConfigError(f"cannot read settings file {path}: {error.strerror}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text file of YAML settings") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
        raise ConfigError(f"{where}: not valid YAML ({getattr(error, 'problem', error)})") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of settings at the top level, got {type(data).__name__}")
    return data


def read_preset(name: str) -> dict[str, Any]:
    """A named preset's settings (unvalidated), as laid over the defaults."""
    return read_settings_file(_preset_path(name))


def load_settings(path: str | Path | None = None, preset: str | None = None) -> Settings:
    """The defaults, with the named ``preset`` over them and the YAML file ``path`` over that."""
    data: dict[str, Any] = read_preset(preset) if preset else {}
    if path is not None:
        data = merged(data, read_settings_file(path))
    source = " over ".join(str(x) for x in (path, preset and f"the preset {preset}") if x)
    return settings_from_dict(data, source or None) if data else Settings()


def planner_margin_m(settings: Settings) -> float:
    """What the mission's planner keeps from the walls beyond the rotor's radius, m: the
    safety margin it plans with and the inflation margin on top."""
    return settings.mission.safety_margin_m + settings.planner.inflation_margin_m
