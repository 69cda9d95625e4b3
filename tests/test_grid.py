"""The occupancy grid of hit counts, against analytic answers and numpy references."""

import math

import numpy as np
import pytest

from rotornav import LaserRangeFinder, LaserScan, OccupancyGrid, Pose2
from rotornav.io.map_server import read_map, write_grid_map
from rotornav.world import free_raster, generate
from conftest import brute_point_distances

CELL = 0.01
DIAG = CELL * math.sqrt(2)


def scan_endpoints(scan, pose):
    a = pose.psi + scan.angles
    return pose.x + scan.ranges * np.cos(a), pose.y + scan.ranges * np.sin(a)


def shadowed(ox, oy, ex, ey, ranges, dirs):
    """Beams whose ray, from the origin to half a diagonal short of its own end point,
    passes within one cell diagonal of another beam's end point: the virtual ray may stop
    at that beam's cell first (a wall end, or a wall met at a grazing angle)."""
    out = np.zeros(len(ranges), dtype=bool)
    stop = ranges - DIAG / 2
    segs = np.column_stack((np.full(len(ranges), ox), np.full(len(ranges), oy),
                            ox + stop * dirs[:, 0], oy + stop * dirs[:, 1]))
    for i in range(len(ranges)):
        others = np.delete(np.arange(len(ranges)), i)
        d = brute_point_distances(segs[i : i + 1], ex[others], ey[others])
        out[i] = np.any(d < DIAG)
    return out


@pytest.mark.parametrize("kind", ["office", "maze", "warehouse", "pillars", "dead-end"])
def test_round_trip_virtual_scan_within_one_cell_diagonal(kind):
    laser = LaserRangeFinder()
    rng = np.random.default_rng(3)
    world = generate(kind, 1)
    raster = free_raster(world, 0.3, 0.25)
    cells = np.argwhere(raster.free)
    within, clear_total, total = 0, 0, 0
    for _ in range(3):
        r, c = cells[rng.integers(len(cells))]
        x, y = raster.center(r, c)
        pose = Pose2(x, y, rng.uniform(-math.pi, math.pi))
        scan = laser.scan(world, pose)  # noiseless
        grid = OccupancyGrid(cell_m=CELL)
        grid.integrate(scan, pose)
        virtual = grid.virtual_scan(pose, scan.angles, laser.settings.range_max_m)
        ok = np.isfinite(scan.ranges)
        err = np.abs(virtual[ok] - scan.ranges[ok])
        ex, ey = scan_endpoints(scan, pose)
        a = pose.psi + scan.angles[ok]
        clear = ~shadowed(pose.x, pose.y, ex[ok], ey[ok], scan.ranges[ok], np.column_stack((np.cos(a), np.sin(a))))
        # A beam whose own cell is the first hit cell on its ray is off by at most half a
        # diagonal; with neighbours' cells only in the last half diagonal, by one diagonal.
        assert np.all(err[clear] <= DIAG), f"{kind}: clear beams off by up to {err[clear].max():.4f} m"
        within += int(np.sum(err <= DIAG))
        clear_total += int(clear.sum())
        total += int(ok.sum())
    print(f"{kind}: {clear_total}/{total} beams clear, {within}/{total} within one diagonal")
    assert clear_total > 0.1 * total  # the exact claim covers a fair share of the beams (maze: 13 %)
    # Across all beams, shadowed ones included: measured 97.7 % (warehouse) to 99.4 % (office).
    assert within / total >= 0.95


def test_virtual_scan_against_a_wall_of_cells_analytic():
    grid = OccupancyGrid(cell_m=CELL, hit_threshold=2)
    ix = 500  # cells x in [5.00, 5.01)
    for iy in range(-600, 601):
        grid.add_hits((ix + 0.5) * CELL, (iy + 0.5) * CELL, 2)
    grid.add_hits(3.005, 0.005, 1)  # one hit: below the threshold of 2, so rays pass it
    angles = np.linspace(-0.8, 0.8, 321)
    got = grid.virtual_scan(Pose2(0.0, 0.0, 0.0), angles, 30.0)
    # The ray crosses x = 5.00 at y = 5 tan(a): the cell there is the first one hit;
    # the range is the distance along the ray to the foot of that cell's centre.
    iy = np.floor(5.0 * np.tan(angles) / CELL)
    want = (ix + 0.5) * CELL * np.cos(angles) + (iy + 0.5) * CELL * np.sin(angles)
    np.testing.assert_allclose(got, want, atol=1e-12)
    # From the other side, heading west (psi = pi), the same wall at 5 m.
    back = grid.virtual_scan(Pose2(10.01, 0.0, math.pi), np.array([0.0]), 30.0)
    assert back[0] == pytest.approx(10.01 - 5.005, abs=1e-12)
    # Threshold 1 sees the single hit at x = 3.005 first.
    assert grid.virtual_scan(Pose2(), np.array([0.0]), 30.0, threshold=1)[0] == pytest.approx(3.005, abs=1e-12)
    # Out of range: inf.
    assert np.isinf(grid.virtual_scan(Pose2(), np.array([0.0]), 4.0)[0])


def test_grid_grows_without_fixed_extent():
    grid = OccupancyGrid(cell_m=CELL)
    assert grid.empty and grid.bounds is None
    points = [(0.0, 0.0), (-512.34, 300.0), (1000.0, -2000.0), (3.0, 7.0)]
    for x, y in points:
        grid.add_hits(x + 0.005, y + 0.005)
    for x, y in points:
        assert grid.hit_count(x + 0.005, y + 0.005) == 1
    assert grid.hit_count(1.0, 1.0) == 0
    xmin, ymin, xmax, ymax = grid.bounds
    assert xmin == pytest.approx(-512.34) and ymax == pytest.approx(300.01)
    assert xmax == pytest.approx(1000.01) and ymin == pytest.approx(-2000.0)
    # A far cell is found by a virtual ray aimed at its centre.
    dx, dy = 1000.005 - 5.0, -1999.995 - 5.0
    d = math.hypot(dx, dy)
    r = grid.virtual_scan(Pose2(5.0, 5.0, 0.0), np.array([math.atan2(dy, dx)]), 3000.0)
    assert r[0] == pytest.approx(d, abs=1e-9)


def test_counts_saturate_not_wrap():
    grid = OccupancyGrid(cell_m=CELL)
    grid.add_hits(0.5, 0.5, 65000)
    grid.add_hits(0.5, 0.5, 65000)
    assert grid.hit_count(0.5, 0.5) == 65535
    scan = LaserScan(np.full(10, 1.0), 0.0, 1e-9, 0.1, 30.0)  # ten beams to one point
    for _ in range(7000):
        grid.integrate(scan, Pose2(-0.5, 0.5, 0.0))
    assert grid.hit_count(0.5, 0.5) == 65535


def test_integrate_skips_readings_without_return():
    grid = OccupancyGrid(cell_m=CELL)
    ranges = np.array([1.0, np.nan, np.inf, 0.05, 31.0, -2.0, 2.0, 30.0])
    scan = LaserScan(ranges, 0.0, 0.1, 0.1, 30.0)
    assert grid.integrate(scan, Pose2()) == 3  # 1.0, 2.0 and 30.0 (the closed upper limit)
    counts, _, _ = grid.counts()
    assert counts.sum() == 3


def hit_points(seed, n=4000):
    rng = np.random.default_rng(seed)
    return rng.uniform(-7.3, 9.1, n), rng.uniform(-3.2, 5.7, n)


def test_coarsen_matches_numpy_reference():
    xs, ys = hit_points(1)
    grid = OccupancyGrid(cell_m=CELL)
    for x, y in zip(xs, ys):
        grid.add_hits(x, y)
    coarse = grid.coarsen(0.5)
    # Reference straight from the points: the 0.5 m cells (aligned to the origin) they fall in.
    # (A hit is counted in its 10 mm cell, which lies wholly inside one 0.5 m cell.)
    want = set(zip(np.floor(ys / 0.5).astype(int), np.floor(xs / 0.5).astype(int)))
    rows, cols = np.nonzero(coarse.blocked)
    got = {(int(r + round(coarse.y0 / 0.5)), int(c + round(coarse.x0 / 0.5))) for r, c in zip(rows, cols)}
    assert got == want
    r, c = coarse.cell_of(xs[0], ys[0])
    assert coarse.blocked[r, c]
    with pytest.raises(ValueError, match="whole multiple"):
        grid.coarsen(0.015)


def test_pooled_counts_match_numpy_reference():
    xs, ys = hit_points(2)
    grid = OccupancyGrid(cell_m=CELL)
    rng = np.random.default_rng(3)
    for x, y in zip(xs, ys):
        grid.add_hits(x, y, int(rng.integers(1, 9)))
    pooled, x0, y0, cell = grid.pooled_counts(0.05)
    assert cell == pytest.approx(0.05)
    # Reference: the largest count of the 10 mm cells in each 5 cm cell, from the points'
    # own counts (cells aligned to the origin, as the pooled ones are).
    want = {}
    for x, y in zip(xs, ys):
        fine = (math.floor(y / CELL), math.floor(x / CELL))
        want[fine] = grid.hit_count(x, y)
    ref = {}
    for (r, c), n in want.items():
        key = (r // 5, c // 5)
        ref[key] = max(ref.get(key, 0), n)
    rows, cols = np.nonzero(pooled)
    got = {(int(r + round(y0 / cell)), int(c + round(x0 / cell))): int(pooled[r, c]) for r, c in zip(rows, cols)}
    assert got == ref


def test_write_map_round_trip(tmp_path):
    xs, ys = hit_points(2, 500)
    grid = OccupancyGrid(cell_m=0.05)
    for x, y in zip(xs, ys):
        grid.add_hits(x, y)
    write_grid_map(tmp_path / "map.yaml", grid)
    m = read_map(tmp_path / "map.yaml")
    assert m.resolution_m == 0.05
    rows, cols = np.nonzero(m.occupied)
    got = {(round(m.origin_y / 0.05) + r, round(m.origin_x / 0.05) + c) for r, c in zip(rows, cols)}
    assert got == set(zip(np.floor(ys / 0.05).astype(int), np.floor(xs / 0.05).astype(int)))


def test_bad_settings_refused():
    with pytest.raises(ValueError, match="cell_m"):
        OccupancyGrid(cell_m=-1)
    with pytest.raises(ValueError, match="hit threshold"):
        OccupancyGrid().virtual_scan(Pose2(), np.zeros(1), 1.0, threshold=0)


def test_free_space_frees_spilled_hits_that_later_beams_cross():
    from rotornav.world.world import World

    # A far wall at x = 5 and one stray hit at (2.0, 0.0): range noise spilt past an edge.
    # Ten noiseless scans from the origin cross it with the beam at bearing 0 (their returns
    # at 5 m; crossing stops 0.1 m + 12 % of 5 m short of them, at 4.3 m).
    world = World(np.array([[5.0, -5.0, 5.0, 5.0]]))
    laser, pose = LaserRangeFinder(), Pose2(0.0, 0.0, 0.0)
    ahead = np.array([0.0])

    def mapped(**fields):
        grid = OccupancyGrid(**fields)
        grid.add_hits(2.0, 0.0, 1)  # stray: one hit
        for _ in range(10):
            grid.integrate(laser.scan(world, pose), pose)
        return grid

    carved, raw = mapped(), mapped(free_ratio=0.0)
    # With the crossings (1 hit against 10 crossings, over the 0.15 ratio) the virtual ray
    # passes the stray cell and ends on the wall; on raw counts it stops at the stray hit.
    assert carved.virtual_scan(pose, ahead, 30.0)[0] == pytest.approx(5.0, abs=DIAG)
    assert raw.virtual_scan(pose, ahead, 30.0)[0] == pytest.approx(2.0, abs=DIAG)
    # The wall itself stays (its cells are hit, never crossed), and the raw count is kept
    # for the planner and the map files.
    beam = laser.angles[np.argmin(np.abs(laser.angles - 0.3))]  # a beam of the scans: its own hit cell
    assert carved.virtual_scan(pose, np.array([beam]), 30.0)[0] == pytest.approx(5.0 / math.cos(beam), abs=DIAG)
    assert carved.hit_count(2.0, 0.0) == 1 and carved.coarsen(0.1).blocked.any()
    # Bad free-space settings are refused by name.
    with pytest.raises(ValueError, match="free_ratio"):
        OccupancyGrid(free_ratio=-1.0)


def test_merge_adds_the_counts_of_another_grid():
    a, b = OccupancyGrid(cell_m=0.02), OccupancyGrid(cell_m=0.02)
    a.add_hits(0.01, 0.01, 3)
    b.add_hits(0.01, 0.01, 2)
    b.add_hits(-5.01, 7.03, 4)  # outside a's extent: a grows
    a.merge(b)
    assert a.hit_count(0.01, 0.01) == 5 and a.hit_count(-5.01, 7.03) == 4
    assert int(a.counts()[0].sum()) == 9
    a.merge(OccupancyGrid(cell_m=0.02))  # an empty grid adds nothing
    assert int(a.counts()[0].sum()) == 9
    with pytest.raises(ValueError, match="0.01 m cells"):
        a.merge(OccupancyGrid(cell_m=0.01))


def test_join_points_draw_a_sparse_wall_whole_and_not_across_an_edge():
    """Five beams 2 deg apart meet a wall x = 4 m (ranges 4 / cos(angle)), then three beams a
    far wall at 10 m: with join_points 3 every pair on one wall gets three more hits (4 x 3 +
    2 x 3 = 18), none across the 6 m edge; every hit lies within a cell of its wall (the joins
    interpolate the range linearly between two beams only 2 deg apart: 0.4 mm off the line)."""
    angles = np.radians(np.arange(-4.0, 12.0, 2.0))  # 8 beams: 5 on the near wall, 3 on the far
    ranges = np.where(np.arange(8) < 5, 4.0, 10.0) / np.cos(angles)
    scan = LaserScan(ranges, float(angles[0]), math.radians(2.0), 0.1, 30.0)
    plain, joined = OccupancyGrid(cell_m=0.01, free_ratio=0.0), OccupancyGrid(cell_m=0.01, free_ratio=0.0, join_points=3)
    assert plain.integrate(scan, Pose2()) == 8
    assert joined.integrate(scan, Pose2()) == 8 + 18
    # A copy of the map (the figures' snapshots) joins as its original does.
    assert joined._grid.copy().integrate(0.0, 0.0, 0.0, scan.angle_min, scan.angle_increment, scan.ranges, 0.1, 30.0) == 26
    counts, x0, y0 = joined.counts()
    rows, cols = np.nonzero(counts)
    xs = x0 + (cols + 0.5) * 0.01
    assert np.all((np.abs(xs - 4.0) < 0.01) | (np.abs(xs - 10.0) < 0.01))
    # Nothing between the walls' two ends: no join across the edge.
    assert not np.any((xs > 4.1) & (xs < 9.9))


def test_virtual_scan_recentre_finds_the_band_middle_past_a_corner_analytic():
    """A wall band of 9 cells (feet 2.965 to 3.045 m, middle 3.005 m) and, 0.4 m behind it, a
    second surface of 5 cells (3.405 to 3.445 m), 10 hits each, on the ray along +x. The
    window (0.06 m + 0.15 x 2.965 m = 0.505 m from the first cell's entry at 2.96 m) holds
    both, so the plain mean is (9 x 3.005 + 5 x 3.425) / 14 = 3.155 m. Centred on it (half
    a window, 0.2524 m, either way) it keeps the band and the cell at 3.405: 3.045 m; centred
    again, the band alone: 3.005 m, where it stays."""
    grid = OccupancyGrid(cell_m=0.01, free_ratio=0.0)
    for ix in [*range(296, 305), *range(340, 345)]:
        grid.add_hits((ix + 0.5) * 0.01, 0.005, 10)
    pose, ray = Pose2(0.0, 0.005, 0.0), np.array([0.0])

    def cast(recentre):
        return grid.virtual_scan(pose, ray, 30.0, window_m=0.06, window_rel=0.15, recentre=recentre)[0]

    assert cast(0) == pytest.approx((9 * 3.005 + 5 * 3.425) / 14, abs=1e-9)
    assert cast(1) == pytest.approx((9 * 3.005 + 3.405) / 10, abs=1e-9)
    assert cast(2) == pytest.approx(3.005, abs=1e-9)
    assert cast(5) == pytest.approx(3.005, abs=1e-9)  # converged: further steps change nothing
    with pytest.raises(ValueError, match="recentre"):
        cast(-1)


def _two_faced_wall_grid(sided: bool, sides=("west", "east")) -> OccupancyGrid:
    """A wall 10 cm thick (faces at x = 3.0 and 3.1 m, y from -3 to 3) drawn into a grid from
    scans at the true poses with the laser's 1.5 % noise: ten from x = 1 m facing east, ten
    from x = 5.1 m facing west (``sides`` says which are taken)."""
    from rotornav.world import World

    world = World.from_segments([(3.0, -3.0, 3.1, -3.0), (3.1, -3.0, 3.1, 3.0), (3.1, 3.0, 3.0, 3.0), (3.0, 3.0, 3.0, -3.0)])
    laser, rng = LaserRangeFinder(), np.random.default_rng(5)
    grid = OccupancyGrid(sided_hits=sided)
    for y in np.linspace(-1.0, 1.0, 10):
        if "west" in sides:
            grid.integrate(laser.scan(world, Pose2(1.0, y, 0.0), rng), Pose2(1.0, y, 0.0))
        if "east" in sides:
            grid.integrate(laser.scan(world, Pose2(5.1, y, math.pi), rng), Pose2(5.1, y, math.pi))
    return grid


def _mean_virtual_range(grid: OccupancyGrid, x: float, psi: float) -> float:
    """The mean virtual range over rays from (x, y) for 21 y in [-0.5, 0.5] m, along psi,
    with the matcher's default window and mean shift."""
    return float(np.mean([grid.virtual_scan(Pose2(x, y, psi), np.array([0.0]), 30.0, window_m=0.06,
                                            window_rel=0.15, recentre=3)[0] for y in np.linspace(-0.5, 0.5, 21)]))


def test_sided_hits_read_each_face_of_a_thick_wall_from_its_own_side():
    # Analytic: each face is 2.0 m from its sensor line. The depth window at 2 m (0.36 m)
    # holds both faces' noisy bands (sigma 3 cm each, 10 cm apart): read as one band, the
    # range lands between them (measured 5.2 and 4.8 cm long from the west and the east); read
    # by sides, on the near face (measured within 0.14 cm). Tolerance 1.5 cm: the mean of some
    # 20 noisy hits per ray, and a few times the measured spread over noise seeds.
    sided, plain = _two_faced_wall_grid(True), _two_faced_wall_grid(False)
    assert _mean_virtual_range(sided, 1.0, 0.0) == pytest.approx(2.0, abs=0.015)
    assert _mean_virtual_range(sided, 5.1, math.pi) == pytest.approx(2.0, abs=0.015)
    assert _mean_virtual_range(plain, 1.0, 0.0) > 2.03  # the far face pulls a one-band reading
    assert _mean_virtual_range(plain, 5.1, math.pi) > 2.03


def test_sided_hits_read_a_face_not_yet_seen_from_the_hits_there():
    # Only the west face was scanned: a ray from the east meets hits none of which face it,
    # and reads them (2.1 m to the west face's band) rather than passing through the wall.
    grid = _two_faced_wall_grid(True, sides=("west",))
    assert _mean_virtual_range(grid, 5.1, math.pi) == pytest.approx(2.1, abs=0.03)
    # Cell by cell: a ray from the west reads every hit of the west face's cells, one from the east none.
    cells = [grid.cell_of(x, y) for x in np.arange(2.9, 3.1, 0.01) for y in np.arange(-0.5, 0.5, 0.01)]
    cells = [c for c in cells if grid._grid.count(*c) > 0]
    assert len(cells) > 100
    assert all(grid._grid.facing_count(*c, 1.0, 0.0) == grid._grid.count(*c) for c in cells)
    assert all(grid._grid.facing_count(*c, -1.0, 0.0) == 0 for c in cells)
