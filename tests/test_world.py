"""World ray and disc queries against brute-force numpy geometry (tests/conftest.py)."""

import math
import pickle

import numpy as np
import pytest

from rotornav import World
from rotornav.world import generate
from conftest import brute_point_distances, brute_ray_distances, random_segments

TOL_M = 1e-9  # both sides are exact intersections in double precision


@pytest.mark.parametrize("seed", range(40))
def test_rays_match_brute_force_on_random_worlds(seed):
    rng = np.random.default_rng(seed)
    segs = random_segments(rng, int(rng.integers(1, 120)))
    world = World.from_segments(segs)
    for _ in range(10):  # origins inside and outside the walls' box
        ox, oy = rng.uniform(-5, 25, 2)
        angles = rng.uniform(-np.pi, np.pi, 64)
        max_range = rng.choice([3.0, 10.0, 100.0])
        got = world.cast(ox, oy, angles, max_range)
        want = brute_ray_distances(segs, ox, oy, angles)
        want[want > max_range] = np.inf
        both = np.isfinite(want)
        assert np.array_equal(np.isfinite(got), both)
        np.testing.assert_allclose(got[both], want[both], rtol=0, atol=TOL_M)


@pytest.mark.parametrize("kind", ["office", "maze", "warehouse", "pillars", "dead-end"])
def test_rays_match_brute_force_on_generated_worlds(kind):
    rng = np.random.default_rng(7)
    for seed in range(4):
        world = generate(kind, seed)
        xmin, ymin, xmax, ymax = world.bounds
        for _ in range(10):
            ox, oy = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
            angles = rng.uniform(-np.pi, np.pi, 200)
            got = world.cast(ox, oy, angles, 30.0)
            want = brute_ray_distances(world.segments, ox, oy, angles)
            want[want > 30.0] = np.inf
            assert np.array_equal(np.isfinite(got), np.isfinite(want))
            ok = np.isfinite(want)
            np.testing.assert_allclose(got[ok], want[ok], rtol=0, atol=TOL_M)


def test_nearest_distance_and_disc_free_match_brute_force():
    rng = np.random.default_rng(11)
    segs = random_segments(rng, 80)
    world = World.from_segments(segs)
    xs, ys = rng.uniform(-3, 23, 3000), rng.uniform(-3, 23, 3000)
    want = brute_point_distances(segs, xs, ys)
    np.testing.assert_allclose(world.nearest_distance(xs, ys), want, atol=1e-12)
    limited = world.nearest_distance(xs, ys, 1.0)
    np.testing.assert_allclose(limited[want < 1.0], want[want < 1.0], atol=1e-12)
    assert np.all(np.isinf(limited[want >= 1.0]))
    np.testing.assert_array_equal(world.disc_free(xs, ys, 0.5), want >= 0.5)
    assert world.disc_free(float(xs[0]), float(ys[0]), 0.5) == bool(want[0] >= 0.5)


def test_empty_world_and_bad_segments():
    empty = World.from_segments(np.zeros((0, 4)))
    assert np.all(np.isinf(empty.cast(0, 0, np.linspace(0, 1, 5), 10)))
    with pytest.raises(ValueError, match=r"\(N, 4\)"):
        World.from_segments(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="segment 1 has a non-finite"):
        World.from_segments([[0, 0, 1, 1], [0, np.nan, 1, 1]])


def test_world_pickles_with_its_index():
    world = generate("maze", 3)
    back = pickle.loads(pickle.dumps(world))
    angles = np.linspace(-math.pi, math.pi, 50)
    s = world.start
    np.testing.assert_array_equal(back.cast(s.x, s.y, angles, 30), world.cast(s.x, s.y, angles, 30))
    assert back.start == world.start and back.goal == world.goal
