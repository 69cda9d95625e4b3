"""The grid's straight-surface evidence and the heading refinement that reads it, against
analytic answers, a brute-force reference and the simulator's truth."""

import math

import numpy as np
import pytest

from rotornav import LaserRangeFinder, LaserScan, OccupancyGrid, Pose2
from rotornav.config import GridSettings, MatcherSettings
from rotornav.slam.matcher import ScanMatcher
from rotornav.world import generate

LASER = LaserRangeFinder()
WALL_Y = 2.0


def wall_scan(rng, noise_rel=0.015) -> LaserScan:
    """A Hokuyo scan from the origin (heading 0) of the single wall y = WALL_Y, noisy by
    noise_rel of the range along each beam."""
    angles = LASER.settings.angle_min_rad + LASER.settings.increment_rad * np.arange(LASER.settings.n_beams)
    s = np.sin(angles)
    with np.errstate(divide="ignore"):
        r = np.where(s > 0.05, WALL_Y / s, np.inf)
    r = np.where(r < LASER.settings.range_max_m, r, np.inf)
    r = r * (1.0 + noise_rel * rng.standard_normal(r.size))
    return LaserScan(r, LASER.settings.angle_min_rad, LASER.settings.increment_rad,
                     LASER.settings.range_min_m, LASER.settings.range_max_m)


def tilt_deg(fit) -> float:
    """How far a fit's normal is from the wall's, (0, 1), deg."""
    nx, ny = fit[2], fit[3]
    return math.degrees(math.atan2(abs(nx), abs(ny)))


def test_surfaces_seen_from_one_place_keep_their_direction():
    # Twenty scans of one wall from one place: the range noise spreads the hits along the
    # beams, so the band's raw scatter leans towards them (at 1 m along the wall, 63 deg of
    # incidence, by several degrees). With the noise's share taken out the fit's normal is
    # the wall's within 1 deg (measured: 0.5 deg at most, at 0 to 6 m along the wall).
    rng = np.random.default_rng(1)
    scans = [wall_scan(rng) for _ in range(20)]
    corrected = OccupancyGrid(GridSettings(surface_block_m=0.04))
    raw = OccupancyGrid(GridSettings(surface_block_m=0.04, range_noise_rel=0.0))
    for s in scans:
        corrected.integrate(s, Pose2(0, 0, 0))
        raw.integrate(s, Pose2(0, 0, 0))
    along = (0.0, 1.0, 2.0, 3.0, 4.0, 6.0)
    fits = [corrected.surface_fit(x, WALL_Y, 0.15) for x in along]
    assert all(tilt_deg(f) < 1.0 for f in fits)
    assert all(f[5] < 0.01 for f in fits)  # a straight surface: no scatter across it
    assert all(abs(f[1] - WALL_Y) < 0.005 for f in fits)  # the hits' mean lies on it
    assert max(tilt_deg(raw.surface_fit(x, WALL_Y, 0.15)) for x in along) > 2.0


def surface_window(qx, qy, radius_m, block_m=0.04, levels=5, span=5):
    """The blocks a fit reads, as SurfaceMap documents them: k = round(radius / side - 1/2)
    (at least 1) either way of the point's block, on the finest of the levels (sides
    block_m, twice, four times ...) where 2 k + 1 <= span."""
    for level in range(levels):
        side = block_m * 2**level
        k = max(1, math.floor(radius_m / side - 0.5 + 0.5))
        if 2 * k + 1 <= span:
            break
    k = min(k, (span - 1) // 2)
    return side, math.floor(qx / side), math.floor(qy / side), k


@pytest.mark.parametrize("radius_m", [0.05, 0.15, 0.4, 1.5])
def test_surface_fit_sums_the_hits_of_its_blocks(radius_m):
    # The fit's hit count and mean against the scan's own end points that lie in the blocks
    # of its window: the block sums, their offsets and the choice of level.
    rng = np.random.default_rng(2)
    world = two_rooms()
    pose = Pose2(world.start.x, world.start.y, 0.3)
    grid = OccupancyGrid(GridSettings(surface_block_m=0.04))
    scan = LASER.scan(world, pose, rng)
    grid.integrate(scan, pose)
    ok = scan.valid
    a = pose.psi + scan.angles[ok]
    hx, hy = pose.x + scan.ranges[ok] * np.cos(a), pose.y + scan.ranges[ok] * np.sin(a)
    for q in (100, 400, 700):
        side, bqx, bqy, k = surface_window(hx[q], hy[q], radius_m)
        inside = (np.abs(np.floor(hx / side) - bqx) <= k) & (np.abs(np.floor(hy / side) - bqy) <= k)
        mx, my, _, _, hits, _ = grid.surface_fit(hx[q], hy[q], radius_m)
        # A hit enters the evidence when at least 5 returns of its surface lie around it
        # along the scan; along the walls of a room that is every hit.
        assert hits == inside.sum()
        assert mx == pytest.approx(hx[inside].mean(), abs=1e-9) and my == pytest.approx(hy[inside].mean(), abs=1e-9)


def two_rooms():
    """Two rooms of walls 0.15 m thick (every wall with two faces), 6 x 4.5 m, split at x = 3.5
    by a wall with a 1 m door: straight surfaces only (the generators' rooms hold furniture,
    whose small posts have none); start at (1.7, 2.3)."""
    from rotornav.world.generators import _Builder

    b = _Builder(np.random.default_rng(0), (0.15, 0.15))
    b.outline(0.0, 0.0, 6.0, 4.5)
    b.wall_with_doors(3.5, 0.0, 4.5, [(2.8, 3.8)], horizontal=False)
    return b.world(Pose2(1.7, 2.3, math.pi / 2), (5.0, 2.0), "two-rooms")


def refine(grid, scan, pose, steps=2):
    s, g = MatcherSettings(), grid.settings
    psi, used = grid._surfaces.refine_heading(
        pose.x, pose.y, pose.psi, scan.angle_min, scan.angle_increment, scan.ranges, scan.range_min, scan.range_max,
        s.map_sigma_m + g.range_noise_m, g.range_noise_rel, s.surface_sigma_m, s.gate, steps, s.surface_radius_m, s.surface_radius_sigmas,
        s.surface_max_ratio, s.surface_min_hits, s.min_points)
    return psi, used


def test_heading_refinement_recovers_a_turned_heading():
    # Maps of 20 noisy scans at the true pose (three draws), five noisy scans from there
    # each, the heading handed over 0.3 deg off: the Gauss-Newton steps take it back to the
    # truth within the scan's own noise. Measured: 0.047 deg RMS over the 15 (the search
    # alone: 0.07), 0.094 at most, and within 0.008 deg of the refinement from the truth
    # (the surfaces are looked up at the heading handed over).
    world = two_rooms()
    truth = Pose2(world.start.x + 0.2, world.start.y + 0.3, 0.7)
    turned = Pose2(truth.x, truth.y, truth.psi + math.radians(0.3))
    errors = []
    for seed in range(3):
        rng = np.random.default_rng(seed)
        grid = OccupancyGrid(GridSettings(surface_block_m=0.04))
        for _ in range(20):
            grid.integrate(LASER.scan(world, truth, rng), truth)
        for _ in range(5):
            scan = LASER.scan(world, truth, rng)
            psi, used = refine(grid, scan, turned)
            assert used > 300
            assert abs(psi - refine(grid, scan, truth)[0]) < math.radians(0.02)
            errors.append(math.degrees(psi - truth.psi))
    assert np.sqrt(np.mean(np.square(errors))) < 0.08 and np.max(np.abs(errors)) < 0.2


def test_matcher_refines_the_heading_only_with_surfaces():
    # The heading refinement leaves the search's position as it is and changes the heading
    # by little (the search already lands within about 0.1 deg); without surface evidence in
    # the grid it is refused with a message naming both settings.
    world = generate("office", 3)
    truth = Pose2(world.start.x + 0.3, world.start.y + 0.5, 1.2)
    rng = np.random.default_rng(4)
    grid = OccupancyGrid(GridSettings(surface_block_m=0.04))
    for _ in range(10):
        grid.integrate(LASER.scan(world, truth, rng), truth)
    scan = LASER.scan(world, truth, rng)
    guess = Pose2(truth.x + 0.1, truth.y - 0.1, truth.psi + math.radians(3))
    plain = ScanMatcher(MatcherSettings(surface_heading_steps=0)).match(scan, guess, grid)  # the search alone
    refined = ScanMatcher(MatcherSettings(surface_heading_steps=3, surface_heading_weight=1.0)).match(scan, guess, grid)
    assert (refined.pose.x, refined.pose.y) == (plain.pose.x, plain.pose.y)
    assert abs(math.degrees(refined.pose.psi - plain.pose.psi)) < 0.2
    assert abs(math.degrees(truth.between(refined.pose).psi)) < 0.05
    # A share of the way: the heading lies that share from the search's to the refined one.
    half = ScanMatcher(MatcherSettings(surface_heading_steps=3, surface_heading_weight=0.5)).match(scan, guess, grid)
    assert half.pose.psi == pytest.approx(0.5 * (plain.pose.psi + refined.pose.psi), abs=1e-12)
    assert (half.pose.x, half.pose.y) == (plain.pose.x, plain.pose.y)
    with pytest.raises(ValueError, match="surface_block_m"):
        ScanMatcher(MatcherSettings(surface_heading_steps=3)).match(scan, guess, OccupancyGrid(GridSettings(surface_block_m=0.0)))
