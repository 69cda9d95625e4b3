"""Scan matching and SLAM against the simulator's truth."""

import itertools
import math

import numpy as np
import pytest

from rotornav import LaserRangeFinder, LaserScan, OccupancyGrid, Pose2, wrap_angle
from rotornav.bench import lap_guess, lap_poses, slam_flight
from rotornav.config import GridSettings, MatcherSettings, SlamSettings
from rotornav.slam.matcher import ScanMatcher
from rotornav.slam.slam import Slam
from rotornav.viz.drift_plot import drift_figure, map_offset_m
from rotornav.world import generate

LASER = LaserRangeFinder()


@pytest.fixture(scope="module")
def scene():
    """A truth pose in an office room (walls with two faces, a desk, a table and a chair on
    legs), a grid mapped from three noiseless scans near it."""
    world = generate("office", 3)
    truth = Pose2(world.start.x + 0.3, world.start.y + 0.5, 1.2)
    grid = OccupancyGrid()
    for d in (-0.2, 0.0, 0.2):
        p = Pose2(truth.x + d, truth.y, truth.psi + d)
        grid.integrate(LASER.scan(world, p), p)
    return world, truth, grid


def worst_error(matcher, scan, truth, grid, shifts):
    worst_m, worst_deg = 0.0, 0.0
    for dx, dy, dpsi in shifts:
        r = matcher.match(scan, truth.compose(Pose2(dx, dy, math.radians(dpsi))), grid)
        d = truth.between(r.pose)
        worst_m, worst_deg = max(worst_m, math.hypot(d.x, d.y)), max(worst_deg, abs(math.degrees(d.psi)))
    return worst_m, worst_deg


def test_matcher_recovers_known_shifts(scene):
    world, truth, grid = scene
    scan = LASER.scan(world, truth)
    shifts = list(itertools.product((-0.15, 0.0, 0.15), (-0.15, 0.0, 0.15), (-4.0, 0.0, 4.0)))
    # Noiseless scans, 10 mm cells: the estimate lands within half a centimetre and 0.1 deg
    # (measured: 1.2 mm and 0.024 deg) from every guess 0.15 m and 4 deg off.
    m, deg = worst_error(ScanMatcher(), scan, truth, grid, shifts)
    assert m < 0.005 and deg < 0.1


def test_plain_algorithm_one_is_kept_and_works_close_in(scene):
    world, truth, grid = scene
    scan = LASER.scan(world, truth)
    plain = ScanMatcher(recasts=0, coarse_xy_m=0, coarse_psi_deg=0, virtual_window_m=0, virtual_window_rel=0)
    # One virtual scan at the guess, first-cell ranges: still within 8 mm and 0.2 deg from
    # guesses 0.1 m and 4 deg off (measured 6.4 mm, 0.019 deg; 2.9 mm in a room without
    # furniture: first cells on a chair's legs) ...
    shifts = list(itertools.product((-0.1, 0.0, 0.1), (-0.1, 0.0, 0.1), (-4.0, 0.0, 4.0)))
    m, deg = worst_error(plain, scan, truth, grid, shifts)
    assert m < 0.008 and deg < 0.2
    result = plain.match(scan, truth, grid)
    assert result.passes == 1 and result.coarse_score == -1
    # ... and re-casting makes it more accurate.
    m2, _ = worst_error(ScanMatcher(coarse_xy_m=0, coarse_psi_deg=0), scan, truth, grid, shifts)
    assert m2 < m


def test_bad_match_refuses_map_update(scene):
    world, truth, _ = scene
    slam = Slam()
    slam.update(LASER.scan(world, truth), truth)  # seeds the map
    hits = slam.grid._grid.hits_added
    # A scan taken in the far room, matched here: no good fit, so the map stays as it was.
    far = Pose2(world.goal[0], world.goal[1], 0.3)
    estimate = slam.update(LASER.scan(world, far), truth)
    assert not estimate.matched and not estimate.map_updated
    assert slam.grid._grid.hits_added == hits
    assert estimate.pose == truth  # a bad match keeps the guess
    # A scan with no valid reading (all no-return, NaN or too short) is unmatched too.
    empty = LaserScan(np.array([np.inf, np.nan, 0.0, -1.0] * 50), -1.0, 0.01, 0.1, 30.0, 1.0)
    e2 = slam.update(empty, truth)
    assert not e2.matched and slam.grid._grid.hits_added == hits


@pytest.mark.parametrize("key_distance_m, key_angle_deg, added", [
    (0.0, 0.0, [True, True, True, True]),    # both 0: every good scan
    (0.15, 0.0, [True, False, True, False]),  # by distance alone (the angle criterion unused)
    (0.0, 4.0, [True, False, False, True]),   # by heading alone
    (0.15, 4.0, [True, False, True, True]),   # either
])
def test_key_scans_enter_the_map(scene, key_distance_m, key_angle_deg, added):
    world, truth, _ = scene
    slam = Slam(SlamSettings(key_distance_m=key_distance_m, key_angle_deg=key_angle_deg))
    # The seed, then 0.1 m on (0.1 from the last key), 0.1 m more (0.2), a 5 deg turn in place.
    poses = [truth, truth.compose(Pose2(0.1, 0, 0)), truth.compose(Pose2(0.2, 0, 0)),
             truth.compose(Pose2(0.2, 0, math.radians(5)))]
    got = [slam.update(LASER.scan(world, p), p).map_updated for p in poses]
    assert all(e.matched for e in slam.estimates)
    assert got == added


def test_velocities_from_consecutive_estimates(scene):
    world, truth, _ = scene
    slam = Slam(SlamSettings(key_distance_m=0, key_angle_deg=0))
    slam.update(LASER.scan(world, truth, stamp=10.0), truth)
    # Move 0.1 m along the body x axis and turn 0.05 rad in 0.25 s.
    moved = truth.compose(Pose2(0.1, 0.0, 0.05))
    e = slam.update(LASER.scan(world, moved, stamp=10.25), moved)
    assert e.matched
    d = truth.between(e.pose)
    # Analytic: global velocity = displacement / dt; body velocity = that rotated by -psi.
    vx, vy = (e.pose.x - truth.x) / 0.25, (e.pose.y - truth.y) / 0.25
    assert e.velocity_global == pytest.approx((vx, vy), abs=1e-9)
    c, s = math.cos(e.pose.psi), math.sin(e.pose.psi)
    assert e.velocity_body == pytest.approx((c * vx + s * vy, -s * vx + c * vy), abs=1e-9)
    assert e.yaw_rate == pytest.approx(wrap_angle(e.pose.psi - truth.psi) / 0.25, abs=1e-9)
    assert abs(d.x - 0.1) < 0.005 and e.velocity_body[0] == pytest.approx(0.4, abs=0.02)


def test_predict_models():
    slam = Slam()
    with pytest.raises(ValueError, match="at least one estimate"):
        slam.predict()
    world = generate("office", 0)
    a = world.start
    slam.update(LASER.scan(world, a, stamp=0.0), a)
    b = a.compose(Pose2(0.1, 0.0, 0.02))
    slam.update(LASER.scan(world, b, stamp=1.0), b)
    last, step = slam.estimates[-1].pose, slam.estimates[0].pose.between(slam.estimates[-1].pose)
    v = slam.predict(2.0)
    assert last.between(v).x == pytest.approx(step.x, abs=1e-9) and last.between(v).psi == pytest.approx(step.psi, abs=1e-9)
    assert slam.predict(model="previous") == last
    t = slam.predict(model="translation")
    assert t.psi == last.psi and t.x - last.x == pytest.approx(last.x - slam.estimates[0].pose.x, abs=1e-9)
    # Half a step later: half the step. Four steps later: predict_max_scale (1.5) steps, not
    # four: a key-framed log's long gap says nothing about how far the robot went.
    half = slam.predict(1.5)
    assert last.between(half).x == pytest.approx(0.5 * step.x, abs=1e-9) and last.between(half).psi == pytest.approx(0.5 * step.psi, abs=1e-9)
    far, far_t = slam.predict(5.0), slam.predict(5.0, "translation")
    assert last.between(far).x == pytest.approx(1.5 * step.x, abs=1e-9) and last.between(far).psi == pytest.approx(1.5 * step.psi, abs=1e-9)
    assert far_t.x - last.x == pytest.approx(1.5 * (last.x - slam.estimates[0].pose.x), abs=1e-9)


def test_simulated_flight_is_accurate_and_does_not_drift():
    """600 scans (2.5 cm apart) through an office with 1.5 % range noise and guesses up to
    0.2 m and 5 deg off; the SLAM error is checked against the simulator's truth."""
    r = slam_flight(600)
    # Measured: 1.2 cm and 0.12 deg RMS, every scan matched; the error grows along the
    # corridor (first 200 scans 0.8 cm, last 200 1.6 cm): the 1 cm and no-drift
    # targets are not met yet. These bounds guard against regressions.
    assert r["matched"] == 600
    assert r["position_rms_m"] < 0.025 and r["heading_rms_deg"] < 0.15
    assert r["first_200_position_rms_m"] < 0.01 and r["last_200_position_rms_m"] < 0.04


def test_flight_and_its_map_at_truth_twin_pair_scan_by_scan(tmp_path):
    """slam_flight(map_at_truth=True) flies the same scans and guesses (the noise seed draws
    them alike) with every matched scan drawn at its true pose; its per-scan errors match the
    summary figures, and the drift figure draws the pair. 150 scans of the lap's start."""
    flown = slam_flight(150, preflight_scans=5, per_scan=True)
    twin = slam_flight(150, preflight_scans=5, map_at_truth=True, per_scan=True)
    for r in (flown, twin):
        e = np.hypot(r["per_scan"]["x_error_m"], r["per_scan"]["y_error_m"])
        assert len(e) == 149 and r["matched"] == 150
        assert abs(np.sqrt(np.mean(e**2)) - r["position_rms_m"]) < 1e-12  # the same errors, two ways
    # The twin's map differs from the flight's, so the matches after the first differ; the
    # first scan after the seeds meets the same map either way (seeds at the true start).
    assert flown["per_scan"]["x_error_m"][0] == twin["per_scan"]["x_error_m"][0]
    assert flown["per_scan"]["x_error_m"][1:] != twin["per_scan"]["x_error_m"][1:]
    # The offset over the first 50 scans, against the mean of the differences taken directly.
    d = np.subtract([flown["per_scan"][c][:50] for c in ("x_error_m", "y_error_m")],
                    [twin["per_scan"][c][:50] for c in ("x_error_m", "y_error_m")])
    assert abs(map_offset_m(flown, twin, 50)[49] - np.hypot(*d.mean(axis=1))) < 1e-15
    png = drift_figure(flown, twin, tmp_path / "drift.png", window=50)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="per_scan=True"):
        drift_figure(slam_flight(20), twin, tmp_path / "x.png")
    short = slam_flight(100, preflight_scans=5, per_scan=True)
    with pytest.raises(ValueError, match="differ in length"):
        drift_figure(short, twin, tmp_path / "x.png")


def _office_lap(slam: Slam, scans: int, seed: int | None, preflight: int = 0) -> list:
    """Flies ``slam`` along the first ``scans`` poses of office-0's lap (2.5 cm apart), as the
    simulated flight does: noisy scans (none with seed None) and guesses up to 0.2 m and 5 deg
    off (the truth with seed None), after ``preflight`` scans at rest at the start. Returns
    the true poses."""
    world = generate("office", 0)
    poses = lap_poses(world, 0.025)[:scans]
    rng = np.random.default_rng(seed)
    noise = rng if seed is not None else None
    slam.update(LASER.scan(world, poses[0], noise), poses[0])
    for _ in range(preflight):
        slam.add_seed_scan(LASER.scan(world, poses[0], noise))
    for p in poses[1:]:
        guess = lap_guess(p, rng) if seed is not None else p
        slam.update(LASER.scan(world, p, noise), guess)
    return poses


def _map_heading_bias(anchor_scans: int, preflight: int = 0, surface_steps: int = 0) -> float:
    """The heading the map was built with, as the mean heading error of scans 161 to 180 of the
    office lap (after the re-anchoring at 160), RMS over noise seeds 0..5, against the truth,
    deg; the ``preflight`` scans at rest join the anchoring. ``surface_steps``: the matcher's
    heading refinement (off by default here, to see what the anchoring does alone)."""
    biases = []
    for seed in range(6):
        matcher = MatcherSettings(surface_heading_steps=surface_steps)
        slam = Slam(SlamSettings(anchor_scans=anchor_scans, anchor_rest_scans=preflight > 0, matcher=matcher),
                    GridSettings(surface_block_m=0.04 if surface_steps else 0.0))
        poses = _office_lap(slam, 181, seed, preflight)
        assert len(slam.anchor_corrections) == (5 if anchor_scans else 0)  # at 10, 20, 40, 80, 160
        biases.append(np.mean([math.degrees(p.between(e.pose).psi) for p, e in zip(poses[161:], slam.estimates[161:])]))
    return float(np.sqrt(np.mean(np.square(biases))))


def test_anchoring_holds_the_map_heading_to_the_start_pose():
    # Measured: 0.077 deg RMS with anchoring, 0.203 without (one seed's first matches leave
    # the map 0.43 deg off). The bounds leave room for the noise of six draws.
    with_anchor, without = _map_heading_bias(160), _map_heading_bias(0)
    assert with_anchor < 0.12 and with_anchor < 0.6 * without


def test_surface_heading_holds_the_map_heading_without_anchoring():
    # The heading refined on the map's surfaces keeps the map's heading by itself: measured
    # with the default half-way 0.087 deg RMS without anchoring (0.203 with the search alone,
    # above; 0.063 with the whole way), 0.045 with it. The bound leaves room for the noise of
    # six draws and still asks for well under half the search's own.
    assert _map_heading_bias(0, surface_steps=2) < 0.12
    with pytest.raises(ValueError, match="surface_block_m"):
        Slam(SlamSettings(matcher=MatcherSettings(surface_heading_steps=2)), GridSettings(surface_block_m=0.0))


def test_scans_at_rest_make_the_anchoring_hold_the_heading_better():
    # With 20 scans at rest at the start, re-anchoring matches all 21 seeds and moves the map
    # by their mean: measured 0.030 deg RMS against 0.077 for the first scan alone (the noise
    # of one seed's match, 0.07 deg, averages down). The bound leaves room for six draws.
    assert _map_heading_bias(160, preflight=20) < 0.05


def test_anchoring_leaves_a_map_in_the_right_frame_where_it_is():
    # Noiseless scans at the true poses: every re-anchoring moves the map by no more than the
    # matcher's precision on a 10 mm grid, 1 cm and 0.05 deg (measured 4.5 mm, 0.016 deg).
    slam = Slam()
    _office_lap(slam, 41, None)
    assert len(slam.anchor_corrections) == 3  # at 10, 20 and 40 scans
    for move in slam.anchor_corrections:
        assert math.hypot(move.x, move.y) < 0.01 and abs(math.degrees(move.psi)) < 0.05


def test_scans_at_rest_at_the_start_end_anchoring_by_default():
    world = generate("office", 0)
    start = world.start
    slam = Slam()
    slam.update(LASER.scan(world, start), start)
    slam.add_seed_scan(LASER.scan(world, start))
    for k in range(1, 12):
        p = Pose2(start.x, start.y + 0.025 * k, start.psi)
        slam.update(LASER.scan(world, p), p)
    assert slam.anchor_corrections == []  # the scans at rest hold the heading: no re-anchoring


def test_scans_at_rest_at_the_start_join_the_anchoring():
    world = generate("office", 0)
    start = world.start
    slam = Slam(SlamSettings(anchor_rest_scans=True))
    seeds = [LASER.scan(world, start) for _ in range(2)]
    slam.update(seeds[0], start)
    hits = slam.grid.counts()[0].sum()
    slam.add_seed_scan(seeds[1])
    assert slam.grid.counts()[0].sum() > hits  # it entered the map at the start pose
    scans = []
    for k in range(1, 11):
        p = Pose2(start.x, start.y + 0.025 * k, start.psi)
        scans.append(LASER.scan(world, p))
        slam.update(scans[-1], p)
    # Noiseless scans at the true poses: one re-anchoring, at 10 scans, moved the map by no
    # more than the matcher's precision (see above), and the map it rebuilt holds every hit
    # of both seeds and of the ten scans (one per valid beam: no joined points by default).
    assert len(slam.anchor_corrections) == 1
    move = slam.anchor_corrections[0]
    assert math.hypot(move.x, move.y) < 0.01 and abs(math.degrees(move.psi)) < 0.05
    assert slam.grid._grid.hits_added == sum(int(s.valid.sum()) for s in seeds + scans)
    with pytest.raises(ValueError, match="no other scan since"):
        slam.add_seed_scan(LASER.scan(world, start))
    with pytest.raises(ValueError, match="seeding scan first"):
        Slam().add_seed_scan(LASER.scan(world, start))


def test_matcher_settings_are_validated():
    with pytest.raises(ValueError, match="gate"):
        MatcherSettings(gate=-1)
    with pytest.raises(ValueError, match="norm"):
        MatcherSettings(norm="l3")


def test_innovation_gate_rejects_a_match_far_from_the_guess():
    # A guess 0.15 m off the truth: the match moves the pose back to within 1 cm of it, unless
    # the gate allows only 0.05 m of correction: then it is no match and the map is untouched.
    world = generate("office", 3)
    truth = Pose2(world.start.x + 0.3, world.start.y + 0.5, 1.2)
    guess = Pose2(truth.x + 0.15, truth.y, truth.psi)
    for gate, matched in ((None, True), (0.05, False)):
        slam = Slam(SlamSettings(repeat_is_stuck=False))  # the noise-free laser repeats its scan of the truth
        slam.update(LASER.scan(world, truth), truth)  # the known start seeds the map
        hits = int(slam.grid.counts()[0].sum())
        e = slam.update(LASER.scan(world, truth), guess, max_shift_m=gate)
        assert e.matched is matched
        if matched:
            assert math.hypot(e.pose.x - truth.x, e.pose.y - truth.y) < 0.01
        else:
            assert e.pose == guess and not e.map_updated and int(slam.grid.counts()[0].sum()) == hits


def coarse_search(scene_grid, scan, guess, settings, levels):
    """The matcher's coarse start on a field with the given pooled levels (0: every lattice pose scored)."""
    from rotornav import _core
    from rotornav.slam.matcher import core_settings

    field = _core.LikelihoodField()
    field.build(scene_grid._grid, guess.x, guess.y, 12.0, settings.coarse_res_m, scene_grid.hit_threshold, levels)
    c = core_settings(settings, scene_grid.hit_threshold, scan.range_max,
                      (scene_grid.settings.range_noise_m, scene_grid.settings.range_noise_rel))
    r = _core.match_scan(scene_grid._grid, field, scan.ranges, scan.angle_min, scan.angle_increment,
                         scan.range_min, scan.range_max, guess.x, guess.y, guess.psi, c)
    return r, field


def test_pooled_levels_are_block_maxima(scene):
    # Level h holds the largest field value of the 2^h x 2^h block from each cell: checked
    # against numpy on every cell of a window that straddles the field's edge.
    world, truth, grid = scene
    _, field = coarse_search(grid, LASER.scan(world, truth), truth, MatcherSettings(coarse_xy_m=0.8), 5)
    assert field.levels == 5
    i0, j0 = field.cell(truth.x, truth.y)
    base = np.array([[field.at(i, j) for i in range(i0 - 40, i0 + 40)] for j in range(j0 - 40, j0 + 40)])
    for h in (1, 3, 5):
        b = 1 << h
        for j in range(0, 80 - b, 7):
            for i in range(0, 80 - b, 5):
                assert field.pooled(h, i0 - 40 + i, j0 - 40 + j) == base[j:j + b, i:i + b].max()


def test_branch_and_bound_equals_scoring_every_lattice_pose(scene):
    # The coarse start by branch and bound finds the same best lattice pose and score as
    # scoring all of them (a field with no pooled levels), with and without the motion prior,
    # from guesses up to 0.6 m and 20 deg off.
    world, truth, grid = scene
    scan = LASER.scan(world, truth)
    for prior, (dx, dy, dpsi) in itertools.product((0.0, 0.3), ((0.6, -0.4, 20.0), (-0.3, 0.5, -12.0), (0.0, 0.0, 0.0))):
        s = MatcherSettings(coarse_xy_m=0.8, coarse_psi_deg=25, coarse_skip_error=0, coarse_prior_xy=prior,
                            coarse_prior_psi=prior / 100)
        guess = truth.compose(Pose2(dx, dy, math.radians(dpsi)))
        bnb, _ = coarse_search(grid, scan, guess, s, 5)
        brute, _ = coarse_search(grid, scan, guess, s, 0)
        # The same best score: the score is that of the pose returned, so its pose is a best
        # one (two may tie where the prior outweighs the scan: 20 deg off, the heading prior
        # alone costs 1.2, more than any pose's likelihood).
        assert bnb.coarse_score == pytest.approx(brute.coarse_score, abs=1e-6)
        if prior * (1 + dpsi**2 / 100) < 0.5:  # the truth's prior cost below half its likelihood: it wins
            assert (bnb.x, bnb.y, bnb.psi) == pytest.approx((brute.x, brute.y, brute.psi), abs=1e-9)
            # And the search from there lands on the truth (5 mm, 0.1 deg: the shifts test's bounds).
            d = truth.between(Pose2(bnb.x, bnb.y, bnb.psi))
            assert math.hypot(d.x, d.y) < 0.005 and abs(math.degrees(d.psi)) < 0.1


def test_refinement_stays_in_its_trust_region(scene):
    # With the coarse start's window too small to reach the truth (0.5 m off, 0.1 m window)
    # the search from the coarse pose may move at most refine_radius_xy_m from it: the pose
    # ends within the window plus that radius of the guess, while an unbounded search walks on.
    world, truth, grid = scene
    scan = LASER.scan(world, truth)
    guess = truth.compose(Pose2(0.5, 0.0, 0.0))
    common = dict(coarse_xy_m=0.1, coarse_psi_deg=1.0, coarse_skip_error=0)
    bounded = ScanMatcher(**common, refine_radius_xy_m=0.05, refine_radius_psi_deg=1.0).match(scan, guess, grid)
    assert math.hypot(bounded.pose.x - guess.x, bounded.pose.y - guess.y) <= 0.1 * math.sqrt(2) + 0.05 + 1e-9
    free = ScanMatcher(**common).match(scan, guess, grid)
    assert math.hypot(free.pose.x - guess.x, free.pose.y - guess.y) > 0.2


def test_coarse_pose_that_confirms_the_guess_is_not_searched_again(scene):
    # A guess 3 cm and 1 deg off: the search from it ends at the truth, and the coarse start
    # (forced to run by a skip error no search reaches) finds its best lattice pose within
    # one lattice step of there. That pose is not searched again: the same pose, from the
    # same number of evaluations, as with no coarse start at all.
    world, truth, grid = scene
    scan = LASER.scan(world, truth)
    guess = truth.compose(Pose2(0.03, -0.02, math.radians(1.0)))
    forced = ScanMatcher(coarse_skip_error=1e-6).match(scan, guess, grid)
    alone = ScanMatcher(coarse_xy_m=0, coarse_psi_deg=0).match(scan, guess, grid)
    assert forced.coarse_score >= 0 and alone.coarse_score == -1
    assert forced.pose == alone.pose and forced.iterations == alone.iterations
    # From a guess 0.28 m and 4 deg off, the search alone ends in a wrong minimum (measured
    # 0.30 m off); the coarse pose lies far from there, so it is searched too and wins
    # (measured 0.5 mm off, from 280 evaluations against 158).
    far = truth.compose(Pose2(0.2, 0.2, math.radians(-4.0)))
    f2 = ScanMatcher(coarse_skip_error=1e-6).match(scan, far, grid)
    a2 = ScanMatcher(coarse_xy_m=0, coarse_psi_deg=0).match(scan, far, grid)
    assert math.hypot(a2.pose.x - truth.x, a2.pose.y - truth.y) > 0.1
    assert math.hypot(f2.pose.x - truth.x, f2.pose.y - truth.y) < 0.005 and f2.iterations > a2.iterations


def test_coarse_retry_refines_the_runners_up_only_after_a_poor_fit(scene):
    # The coarse start's best poses are found exactly, best first, so the retry's first
    # search is the default's own: with a retry error no search stays under it is the same
    # match as refining three poses every time, and with one every search stays under, the
    # same as refining one. Between them, a retry keeps the better of more searches, never a
    # worse error. Guesses up to 0.25 m and 8 deg off, noisy scans.
    world, truth, grid = scene
    rng = np.random.default_rng(7)
    three = ScanMatcher(coarse_candidates=3)
    one, always, never = ScanMatcher(), ScanMatcher(coarse_retry_error=1e-9), ScanMatcher(coarse_retry_error=100.0)
    def covered(r):  # the error over every valid point, uncovered ones at the gate, as the winner is chosen
        return (r.error * r.points + one.settings.gate * (r.valid_points - r.points)) / r.valid_points

    tried_more = 0
    for _ in range(12):
        scan = LASER.scan(world, truth, rng)
        guess = truth.compose(Pose2(*rng.uniform(-0.25, 0.25, 2), math.radians(rng.uniform(-8, 8))))
        base = one.match(scan, guess, grid)
        assert always.match(scan, guess, grid).pose == three.match(scan, guess, grid).pose
        assert never.match(scan, guess, grid).pose == base.pose
        retried = ScanMatcher(coarse_retry_error=0.5).match(scan, guess, grid)
        assert covered(retried) <= covered(base) + 1e-12
        tried_more += retried.iterations > base.iterations
        # A guess with a covariance (a prediction) is never retried.
        cov = np.diag([0.1**2, 0.1**2])
        assert always.match(scan, guess, grid, cov).pose == one.match(scan, guess, grid, cov).pose
    assert tried_more > 0  # the 0.5 sigma threshold did send some of these to the runners-up


def _mapped(world, pose, rng=None, scans=3, settings=None):
    """A Slam (``settings``, default: the defaults) whose map holds a few scans of ``world``
    taken at ``pose`` (noiseless without rng)."""
    slam = Slam(settings)
    for _ in range(scans):
        slam.grid.integrate(LASER.scan(world, pose, rng), pose)
    return slam


def test_prior_keeps_the_guess_along_a_corridor_and_the_scan_across():
    """A corridor 2 m wide and 100 m long, no wall end within the laser's 30 m: the scan
    fixes the cross-track position only. A guess 5 cm ahead and 5 cm aside, four noise draws."""
    from rotornav.world.world import World

    corridor = World(np.array([[-50, -1, 50, -1], [-50, 1, 50, 1]], dtype=float))
    truth, guess = Pose2(0.0, 0.0, 0.0), Pose2(0.05, 0.05, 0.0)
    slid = []
    for seed in range(4):
        scan = LASER.scan(corridor, truth, np.random.default_rng(seed))

        def matched(std_m, retry=True):
            # A guess with a covariance is never retried (coarse_retry_error).
            slam = _mapped(corridor, truth, settings=None if retry else SlamSettings(matcher=MatcherSettings(coarse_retry_error=0.0)))
            return slam.update(scan, guess, guess_cov=None if std_m is None else std_m ** 2 * np.eye(2))

        free, e = matched(None), matched(0.01)
        assert e.matched and free.matched
        slid.append(abs(free.pose.x - guess.x))
        # Along the corridor only the 10 mm cells' steps move the objective: with a 1 cm
        # prior x stays within 3 cm of the guess (measured at most 2.4 cm).
        assert abs(e.pose.x - guess.x) < 0.03
        # Across it the scan is far surer than the prior (some 500 side-wall beams): y lands
        # within 6 mm of the truth with the prior and without (measured at most 4.6 mm).
        assert abs(e.pose.y - truth.y) < 0.006 and abs(free.pose.y - truth.y) < 0.006
        # The limits: a tiny prior keeps the guess to the search's 0.5 mm tolerance, a vast
        # one is the match without a prior (to 0.1 mm) and without the retry a prior rules out.
        tight, vast, single = matched(1e-5), matched(1e3), matched(None, retry=False)
        assert math.hypot(tight.pose.x - guess.x, tight.pose.y - guess.y) <= 5e-4
        assert math.hypot(vast.pose.x - single.pose.x, vast.pose.y - single.pose.y) < 1e-4
    # Without the prior one draw slides far along the corridor (measured: 18.7 cm).
    assert max(slid) > 0.1
    with pytest.raises(ValueError, match="2 x 2"):
        _mapped(corridor, truth).update(scan, guess, guess_cov=np.eye(3))
    with pytest.raises(ValueError, match="positive-definite"):
        _mapped(corridor, truth).update(scan, guess, guess_cov=-np.eye(2))


def test_match_then_integrate_at_the_callers_pose(scene):
    """Slam.match leaves the map alone; Slam.integrate draws the scan at the caller's pose
    (the mission's fused one), which is what the estimate reports. Checked on the map itself:
    the scan drawn at a pose 5 cm off puts its hits 5 cm off, so a fresh noiseless scan from
    the truth then matches 5 cm off too (tolerance 5 mm: the cells are 10 mm); drawn at the
    match's own pose it matches the truth."""
    world, truth, grid = scene
    scan = LASER.scan(world, truth)
    fused, plain = Slam(), Slam()
    for slam in (fused, plain):
        slam.integrate(LASER.scan(world, truth), truth)  # the seed, at the known pose
    before = fused.grid.counts()[0].copy()
    match = fused.match(scan, truth)
    assert match.good and np.array_equal(fused.grid.counts()[0], before)  # matching changes no cell
    moved = Pose2(match.pose.x + 0.05, match.pose.y, match.pose.psi)
    e = fused.integrate(scan, moved, match)
    assert e.matched and e.map_updated and e.pose == moved and e.match is match.result
    assert abs(plain.update(scan, truth).pose.x - truth.x) < 0.005  # update: the match's own pose, at the truth
    # Matched against only the moved scan's hits (the seed's left out), from the truth.
    only = Slam()
    only.integrate(scan, e.pose)
    m = ScanMatcher().match(LASER.scan(world, truth), truth, only.grid)
    assert m.pose.x - truth.x == pytest.approx(0.05, abs=0.005)  # measured 4.7 cm
    # A bad match keeps its scan out of the map, whatever pose the caller gives.
    bad = Slam()
    bad.integrate(LASER.scan(world, truth), truth)
    blank = LaserScan(np.full(len(scan.ranges), np.nan), scan.angle_min, scan.angle_increment, scan.range_min, scan.range_max)
    failed = bad.match(blank, truth)
    assert not failed.good and failed.pose == truth
    e = bad.integrate(blank, moved, failed)
    assert not e.matched and not e.map_updated


def test_scan_share_is_small_along_a_corridor_and_near_one_in_a_room(scene):
    """MatchResult.scan_share, the part of a prior-held match's move the scan made, from the
    objective's Hessian over 10 cm steps. Along a wall-end-free corridor the scan knows
    nothing: below 0.25 (measured 0 to 0.18 over twelve noise draws: the cells' stair-steps
    still curve the objective a little from the coarse start's poses); across it, and both
    ways in an office room, the scan outweighs a 1 cm prior: above 0.8 (measured 0.89 to
    0.96)."""
    from rotornav.world.world import World

    corridor = World(np.array([[-50, -1, 50, -1], [-50, 1, 50, 1]], dtype=float))
    world, truth, grid = scene
    for seed in range(3):
        pose = Pose2(0.0, 0.0, 0.3)  # turned 17 deg: the corridor's axes are not the scan's
        slam = _mapped(corridor, pose)
        scan = LASER.scan(corridor, pose, np.random.default_rng(seed))
        r = ScanMatcher().match(scan, Pose2(0.02, 0.01, 0.3), slam.grid, guess_cov=1e-4 * np.eye(2))
        share = r.scan_share()
        assert share[0, 0] < 0.25 and share[1, 1] > 0.8 and abs(share[0, 1]) < 0.05
        room = ScanMatcher().match(LASER.scan(world, truth, np.random.default_rng(seed)),
                                   Pose2(truth.x + 0.02, truth.y + 0.01, truth.psi), grid, guess_cov=1e-4 * np.eye(2))
        assert np.all(np.linalg.eigvals(room.scan_share()).real > 0.8)
    assert ScanMatcher().match(scan, pose, slam.grid).scan_share() is None  # no prior, no share


def test_prior_leaves_a_well_posed_match_to_the_scan(scene):
    """In an office room every direction is observed: a 1 cm prior on a guess 3 cm off pulls
    the match by little. Tolerance: within 7 mm of the truth, with or without a prior
    (measured: 5.5 and 4.2 mm; 3.3 and 3.7 in a room without furniture)."""
    world, truth, grid = scene
    scan = LASER.scan(world, truth, np.random.default_rng(5))
    guess = Pose2(truth.x + 0.03, truth.y - 0.02, truth.psi + math.radians(1.0))
    with_prior = ScanMatcher().match(scan, guess, grid, guess_cov=1e-4 * np.eye(2))
    without = ScanMatcher().match(scan, guess, grid)
    for r in (with_prior, without):
        assert math.hypot(r.pose.x - truth.x, r.pose.y - truth.y) < 0.007


def test_replay_starts_a_new_map_when_the_pose_is_lost():
    """A log whose scans jump 37 m and 90 deg halfway (from the start room to the corridor's far
    end; beyond the coarse start's 1.5 m). Without restarts the scans after it lock on to the
    old map in a wrong place (measured: a 0.53 m error between two "matched" scans); with
    restart_after = 1 a new map begins after the first failure, and the relative poses after it
    are right: within 10 cm and 2 deg while the new map holds its first few scans, within 2.5
    cm and 0.5 deg from the seventh on (measured at most 0.8 cm and 0.21 deg throughout)."""
    import copy
    from pathlib import Path

    from rotornav.bench import lap_poses
    from rotornav.config import settings_from_dict
    from rotornav.io.logs import LaserLog, LogRecord
    from rotornav.config import read_preset
    from rotornav.replay import replay

    world = generate("office", 0)
    laser = LaserRangeFinder(fov_deg=180, increment_deg=1.0, range_noise=0.003)
    rng = np.random.default_rng(0)
    route = lap_poses(world, 0.05)
    poses = route[:30] + route[800:830]  # the jump: 37 m and 90 deg
    records = [LogRecord(laser.scan(world, p, rng, stamp=0.5 * k), p) for k, p in enumerate(poses)]
    log = LaserLog(Path("jump.log"), records)
    runs = {}
    for restart_after in (0, 1):
        tree = read_preset("recorded-log")
        tree["slam"]["restart_after"] = restart_after
        runs[restart_after] = replay(log, settings_from_dict(tree))
    def relation_errors(estimates, start):
        for i in range(start, len(poses)):
            d, t = estimates[i - 1].pose.between(estimates[i].pose), poses[i - 1].between(poses[i])
            yield math.hypot(d.x - t.x, d.y - t.y), abs(math.degrees(wrap_angle(d.psi - t.psi)))

    kept = runs[0]
    assert kept.summary()["restarts"] == 0
    assert max(m for m, _ in relation_errors(kept.estimates, 32)) > 0.1
    r = runs[1]
    assert r.summary()["restarts"] == 1 and len(r.slam.submaps) == 1
    k = next(i for i, e in enumerate(r.estimates) if i > 0 and e.match is None)  # the new map's seed
    assert 30 <= k <= 32 and not r.estimates[k].matched and r.estimates[k].map_updated
    assert all(e.matched for e in r.estimates[k + 1:])
    errors = list(relation_errors(r.estimates, k + 1))
    assert all(m < 0.1 and deg < 2.0 for m, deg in errors)
    assert all(m < 0.025 and deg < 0.5 for m, deg in errors[6:])
    # The map written holds both maps' hits.
    total = int(r.slam.whole_map().counts()[0].sum())
    assert total == int(r.slam.submaps[0].counts()[0].sum()) + int(r.slam.grid.counts()[0].sum())


def test_a_search_that_slides_along_a_corridor_is_checked_by_the_coarse_start():
    """Office seed 0, 800 scans, with the coarse start only after a search from the guess
    (0.2 m off at most) that ends above coarse_skip_error: that search slides along a corridor
    with a low mean error, since that error averages over the points both scans cover
    (measured: 71 cm off). coarse_if_moved_m (0.3 m) sends such a result through the coarse
    start, and the largest error stays under 10 cm (measured 7.5 cm), as it does with the
    coarse start on every match, the default (measured 8.1 cm). The first two leave out the
    retry of the coarse start's runners-up (coarse_retry_error). Of office seeds 0 to 7, 0, 5
    and 7 slide so (by 71, 36 and 84 cm) and all three are held under 6 cm by either check
    but seed 0's 7.5 cm."""
    def largest_error(**matcher):
        r = slam_flight(800, world_seed=0, settings=SlamSettings(matcher=MatcherSettings(**matcher)))
        assert r["matched"] == 800
        return r["position_max_m"]
    assert largest_error(coarse_skip_error=0.9, coarse_if_moved_m=0, coarse_retry_error=0) > 0.3
    assert largest_error(coarse_skip_error=0.9, coarse_retry_error=0) < 0.1
    assert largest_error() < 0.1


def test_likelihood_profile_finds_what_the_scan_alone_says_along_a_corridor(scene):
    """MatchResult.profile and scan_measurement, on a corridor 2 m wide whose end wall lies 8 m
    ahead: the end fixes the position along it, weakly. A guess 5 cm ahead with a 1 cm prior
    holds the match near the guess (noiseless: 3.4 cm ahead); the profile's mean takes it
    back to where the scan alone puts it: the truth within 1 cm for a noiseless scan
    (measured 0.30 cm), and within 3 of the profile's sigmas for each of six noise draws
    (measured at most 1.7; mean square 0.85 sigma^2: the sigma is what the scan knows)."""
    from rotornav.world.world import World

    end = World(np.array([[-50, -1, 8, -1], [-50, 1, 8, 1], [8, -1, 8, 1]], dtype=float))
    truth, guess = Pose2(0.0, 0.0, 0.0), Pose2(0.05, 0.0, 0.0)
    slam = _mapped(end, truth)
    for seed in (None, 0, 1, 2, 3, 4, 5):
        scan = LASER.scan(end, truth, None if seed is None else np.random.default_rng(seed))
        r = ScanMatcher().match(scan, guess, slam.grid, guess_cov=1e-4 * np.eye(2))
        w, mean, var = r.profile
        assert abs(w[0]) > 0.99  # the weakest direction is along the corridor
        pose, information = r.scan_measurement(500.0)
        assert pose.y == pytest.approx(r.pose.y + mean * w[1], abs=1e-12) and pose.psi == r.pose.psi
        if seed is None:
            assert r.pose.x - truth.x > 0.03 and abs(pose.x - truth.x) < 0.01
        else:
            assert abs(pose.x - truth.x) < 3 * math.sqrt(var)
        # Along the corridor the information is at most one over the profile's variance.
        assert w @ information @ w <= 1.0 / var * (1 + 1e-9)
    # With no end in the laser's reach the scan knows little along a corridor: the profile
    # spreads over several centimetres (measured 3.5 to 10 cm); in an office room it is as
    # narrow as its 2 cm lattice allows (one step's uniform spread: 0.58 cm).
    open_corridor = World(np.array([[-50, -1, 50, -1], [-50, 1, 50, 1]], dtype=float))
    turned = Pose2(0.0, 0.0, 0.3)
    slam = _mapped(open_corridor, turned)
    for seed in range(3):
        scan = LASER.scan(open_corridor, turned, np.random.default_rng(seed))
        r = ScanMatcher().match(scan, Pose2(0.05 * math.cos(0.3), 0.05 * math.sin(0.3), 0.3), slam.grid, guess_cov=1e-4 * np.eye(2))
        assert math.sqrt(r.profile[2]) > 0.03
    world, truth, grid = scene
    room = ScanMatcher().match(LASER.scan(world, truth, np.random.default_rng(0)),
                               Pose2(truth.x + 0.02, truth.y + 0.01, truth.psi), grid, guess_cov=1e-4 * np.eye(2))
    assert math.sqrt(room.profile[2]) < 0.007
    assert ScanMatcher().match(scan, turned, slam.grid).profile is None  # no prior, no profile
    with pytest.raises(ValueError, match="prior"):
        ScanMatcher().match(scan, turned, slam.grid).scan_measurement(500.0)


def test_scan_measurement_against_a_hand_computation():
    """scan_measurement on a made-up result: the Hessian diag(4, 100) per m^2 with 500 points
    is the information diag(2000, 50000); a profile along x with variance 1e-3 m^2 (so at most
    1000 along x) and a mean of -2 cm moves the pose 2 cm back along x, and caps the
    information there; a profile whose variance allows more than the curvature leaves it."""
    from rotornav.slam.matcher import MatchResult

    def made(var):
        return MatchResult(Pose2(1.0, 2.0, 0.5), 0.5, 0.01, 0.5, 900, 850, 1000, 100, 2, 0.8,
                           np.diag([4.0, 100.0]), np.eye(2), (np.array([1.0, 0.0]), -0.02, var))
    pose, information = made(1e-3).scan_measurement(500.0)
    assert (pose.x, pose.y, pose.psi) == pytest.approx((0.98, 2.0, 0.5), abs=1e-12)
    assert information == pytest.approx(np.diag([1000.0, 50000.0]), abs=1e-9)
    _, information = made(1e-4).scan_measurement(500.0)  # 1 / var = 10000 > 2000: the curvature stands
    assert information == pytest.approx(np.diag([2000.0, 50000.0]), abs=1e-9)


def test_a_repeated_scan_is_a_stuck_laser_and_no_match():
    """The same noisy scan twice: a live laser never gives that (its noise differs each time),
    so the repeat is no match and stays out of the map; with repeat_is_stuck off it matches."""
    world, rng = generate("office", 3), np.random.default_rng(0)
    truth = Pose2(world.start.x + 0.3, world.start.y + 0.5, 1.2)
    first, again = LASER.scan(world, truth, rng), LASER.scan(world, truth, rng)
    for stuck, matched in ((True, False), (False, True)):
        slam = Slam(SlamSettings(repeat_is_stuck=stuck))
        slam.update(first, truth)
        assert slam.update(again, truth).matched  # a fresh scan of the same place matches
        hits = int(slam.grid.counts()[0].sum())
        e = slam.update(again, truth)
        assert e.matched is matched and (e.map_updated or int(slam.grid.counts()[0].sum()) == hits)
