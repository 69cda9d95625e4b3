"""Generated worlds: start and goal free for the vehicle's disc and connected, checked on an
independent raster (point-segment distances by a scipy k-d tree and numpy's brute force
where it is unsure, scipy's connected-component labels)."""

import numpy as np
import pytest
from scipy import ndimage

from rotornav.world import DEFAULT_RADIUS_M, generate
from conftest import brute_point_distances, sample_points

KINDS = ["office", "maze", "warehouse", "pillars", "dead-end"]
CELL = 0.15  # raster cell, m


def clearance_at_least(segments, xs, ys, threshold, step=0.01):
    """Whether each point lies at least ``threshold`` from every segment: the brute-force
    distances' answer, found faster. A k-d tree (scipy) of points every ``step`` along the
    segments reads each distance between the exact one and step / 2 more, so only the points
    it leaves within step / 2 of the threshold need the brute force."""
    from scipy.spatial import cKDTree

    near, _ = cKDTree(sample_points(segments, step)).query(np.column_stack((xs, ys)))
    out = near - step / 2 >= threshold
    unsure = (near >= threshold) & ~out
    out[unsure] = brute_point_distances(segments, xs[unsure], ys[unsure]) >= threshold
    return out


def check_world(world, radius):
    s, g = world.start, world.goal
    d = brute_point_distances(world.segments, np.array([s.x, g[0]]), np.array([s.y, g[1]]))
    assert np.all(d >= radius), f"{world.name}: start or goal too close to a wall ({d})"
    xmin, ymin, xmax, ymax = world.bounds
    xs = np.arange(xmin + CELL / 2, xmax, CELL)
    ys = np.arange(ymin + CELL / 2, ymax, CELL)
    gx, gy = np.meshgrid(xs, ys)
    # Free cells keep half a cell of extra clearance, so stepping between two free
    # neighbours keeps the true disc off the walls: connected here means connected.
    free = (clearance_at_least(world.segments, gx.ravel(), gy.ravel(), radius + CELL / 2)).reshape(gx.shape)
    labels, _ = ndimage.label(free)  # 4-connected
    ls = labels[int((s.y - ymin) // CELL), int((s.x - xmin) // CELL)]
    lg = labels[int((g[1] - ymin) // CELL), int((g[0] - xmin) // CELL)]
    assert ls > 0 and ls == lg, f"{world.name}: start and goal not connected for a disc of {radius} m"
    # Indoors: every ray from the start meets a wall.
    assert np.all(np.isfinite(world.cast(s.x, s.y, np.linspace(-np.pi, np.pi, 360, endpoint=False), 1e4)))


@pytest.mark.parametrize("kind", KINDS)
def test_fifty_seeds_free_and_connected(kind):
    # Fifty seeds: with the k-d tree leaving the brute force only the points near the threshold,
    # about 12 s for the five kinds (all by brute force, twelve seeds took 77 s).
    for seed in range(50):
        check_world(generate(kind, seed), DEFAULT_RADIUS_M)


@pytest.mark.parametrize("kind", KINDS)
def test_deterministic_by_seed(kind):
    a, b, c = generate(kind, 5), generate(kind, 5), generate(kind, 6)
    np.testing.assert_array_equal(a.segments, b.segments)
    assert a.start == b.start and a.goal == b.goal
    assert a.segments.shape != c.segments.shape or not np.array_equal(a.segments, c.segments)


def test_bad_requests():
    with pytest.raises(ValueError, match="unknown world kind 'castle'"):
        generate("castle", 0)
    with pytest.raises(ValueError, match="non-negative integer"):
        generate("office", -1)
    # A vehicle too wide for the office doors (about 1 m) is refused, not silently trapped.
    with pytest.raises(ValueError, match="not connected for a disc of radius 0.6"):
        generate("office", 0, radius_m=0.6)
