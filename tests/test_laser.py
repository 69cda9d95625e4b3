"""The simulated laser: exact rays without noise, the stated noise model with it."""

import math

import numpy as np
import pytest

from rotornav import LaserRangeFinder, LaserScan, Pose2, World
from rotornav.world import generate
from conftest import brute_ray_distances


def test_hokuyo_defaults():
    laser = LaserRangeFinder()
    assert len(laser.angles) == 1081
    assert laser.angles[0] == pytest.approx(-math.radians(135))
    assert laser.angles[-1] == pytest.approx(math.radians(135))


def test_noiseless_scan_equals_brute_force_rays():
    world = generate("office", 2)
    laser = LaserRangeFinder()
    rng = np.random.default_rng(5)
    for _ in range(20):
        pose = Pose2(world.start.x + rng.uniform(-0.5, 0.5), world.start.y + rng.uniform(-0.5, 0.5), rng.uniform(-3, 3))
        scan = laser.scan(world, pose)
        want = brute_ray_distances(world.segments, pose.x, pose.y, pose.psi + scan.angles)
        want[want > 30.0] = np.inf  # no return within range reads inf
        assert np.array_equal(np.isinf(scan.ranges), np.isinf(want))
        ok = np.isfinite(want)
        np.testing.assert_allclose(scan.ranges[ok], want[ok], atol=1e-9)


def test_no_return_beyond_range_is_inf():
    # One wall 5 m ahead; a 4 m laser sees nothing, and every beam reads inf.
    world = World.from_segments([[5, -10, 5, 10]])
    scan = LaserRangeFinder(range_max_m=4.0).scan(world, Pose2(), np.random.default_rng(0))
    assert np.all(np.isposinf(scan.ranges))
    assert not scan.valid.any()


def test_noise_is_relative_gaussian_on_returns_only():
    # A circle of walls (a 720-gon of radius 10 m) around the sensor: every beam returns.
    a = np.linspace(0, 2 * np.pi, 721)
    ring = np.column_stack((10 * np.cos(a[:-1]), 10 * np.sin(a[:-1]), 10 * np.cos(a[1:]), 10 * np.sin(a[1:])))
    world = World.from_segments(ring)
    laser = LaserRangeFinder()
    exact = laser.scan(world, Pose2())
    assert np.isfinite(exact.ranges).all()  # rays through the polygon's vertices hit too
    rng = np.random.default_rng(42)
    rel = np.concatenate([laser.scan(world, Pose2(), rng).ranges / exact.ranges - 1 for _ in range(100)])
    # 108100 draws: the sample sigma is within 1 % of 0.015 (its standard error is 0.2 %),
    # the mean within 5 standard errors of zero.
    assert np.std(rel) == pytest.approx(0.015, rel=0.01)
    assert abs(np.mean(rel)) < 5 * 0.015 / math.sqrt(len(rel))
    # A beam with no return stays inf under noise.
    open_world = World.from_segments([[5, -1, 5, 1]])
    noisy = laser.scan(open_world, Pose2(), rng)
    assert np.isinf(noisy.ranges).sum() == np.isinf(laser.scan(open_world, Pose2()).ranges).sum()


def test_dropout_rate_and_seed_reproducibility():
    world = generate("warehouse", 1)
    laser = LaserRangeFinder(dropout=0.1)
    scans = [laser.scan(world, world.start, np.random.default_rng(9)) for _ in range(2)]
    np.testing.assert_array_equal(scans[0].ranges, scans[1].ranges)  # one seed, one scan, bit for bit
    rng = np.random.default_rng(10)
    nan = np.mean([np.isnan(laser.scan(world, world.start, rng).ranges).mean() for _ in range(50)])
    # 54050 beams at p = 0.1: sigma of the rate is 0.0013; allow 4 sigma.
    assert abs(nan - 0.1) < 0.0052


def test_scan_points_and_validation():
    scan = LaserScan(np.array([1.0, np.inf, np.nan, 0.05, 2.0]), -math.pi / 2, math.pi / 4, 0.1, 30.0)
    np.testing.assert_array_equal(scan.valid, [True, False, False, False, True])
    np.testing.assert_allclose(scan.points(), [[0.0, -1.0], [0.0, 2.0]], atol=1e-12)
    with pytest.raises(ValueError, match="angle_increment"):
        LaserScan(np.ones(3), 0.0, 0.0, 0.1, 30.0)
    with pytest.raises(ValueError, match="range_min < range_max"):
        LaserScan(np.ones(3), 0.0, 0.1, 5.0, 1.0)
    with pytest.raises(ValueError, match="greater than 0"):
        LaserRangeFinder(range_max_m=-1)


def test_the_datasheet_noise_preset_draws_its_sigma_by_range():
    # The utm30lx preset: 30 mm up to 10 m, 50 mm beyond (to 30 m), no relative part. A wall
    # at 5 m and one at 20 m, 20,000 noisy scans' worth of one beam each: the sample sigma
    # within 3 % of the datasheet's (the standard error of a sigma from 20,000 draws is 0.5 %).
    from rotornav.config import load_settings
    from rotornav.world import World

    settings = load_settings(preset="utm30lx")
    assert settings.laser.range_noise == 0.0 and settings.grid.range_noise_m == 0.03
    laser = LaserRangeFinder(settings.laser)
    rng = np.random.default_rng(0)
    for distance, sigma in ((5.0, 0.03), (20.0, 0.05)):
        world = World.from_segments([(distance, -50.0, distance, 50.0)])
        pose = Pose2(0.0, 0.0, 0.0)
        centre = np.argmin(np.abs(laser.angles))
        readings = np.array([laser.scan(world, pose, rng).ranges[centre] for _ in range(20000)])
        assert np.std(readings) == pytest.approx(sigma, rel=0.03)
        assert np.mean(readings) == pytest.approx(distance, abs=0.002)
