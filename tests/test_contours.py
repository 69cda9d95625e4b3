"""Walls from a raster as straight lines, against the walls the raster was drawn from."""

import math

import numpy as np

from rotornav.geometry import Pose2
from rotornav.world.contours import pixel_loops, straight_walls
from rotornav.world.generators import _Builder
from rotornav.world.loaders import walls_from_occupancy, world_raster
from conftest import brute_point_distances


def _slanted_slab():
    """A wall 0.15 m thick from (0, 0) to (4, 1) (14 deg), rasterised at 5 cm: stairs."""
    b = _Builder(np.random.default_rng(0), (0.15, 0.15))
    b.slab(0.0, 0.0, 4.0, 1.0, 0.15, extend=(False, False))
    world = b.world(Pose2(0.0, 0.0, 0.0), (1.0, 1.0), "slab")
    occupied, x0, y0 = world_raster(world, 0.05, 0.5)
    return world, occupied, x0, y0


def test_loops_trace_every_pixel_edge_once():
    # The loops' unit steps are exactly the pixel edges walls_from_occupancy merges: the same
    # total length, and each step one pixel long.
    _, occupied, _, _ = _slanted_slab()
    loops = pixel_loops(occupied)
    steps = [np.diff(np.vstack((l, l[:1])), axis=0) for l in loops]
    assert all(np.all(np.abs(s).sum(axis=1) == 1) for s in steps)
    edges = walls_from_occupancy(occupied, 1.0)
    assert sum(len(s) for s in steps) == int(round(np.hypot(edges[:, 2] - edges[:, 0], edges[:, 3] - edges[:, 1]).sum()))


def test_straightened_stairs_are_one_wall_again():
    # The slab's raster has stairs of one pixel every four along its faces: 88 and 86 corners on
    # its two outlines. Straightened to within a pixel, each face is a handful of segments, and
    # every point of them lies within 1.5 pixels (7.5 cm) of the true faces, as every point of
    # the true faces does of them (the raster's own rounding is a pixel diagonal).
    world, occupied, x0, y0 = _slanted_slab()
    segs = straight_walls(occupied, 0.05, x0, y0, tol_px=1.0)
    stairs = walls_from_occupancy(occupied, 0.05, x0, y0)
    assert len(segs) < len(stairs) / 4
    def sample(s, step=0.01):
        out = []
        for x0_, y0_, x1_, y1_ in s:
            n = max(2, int(math.hypot(x1_ - x0_, y1_ - y0_) / step))
            t = np.linspace(0, 1, n)
            out.append(np.column_stack((x0_ + t * (x1_ - x0_), y0_ + t * (y1_ - y0_))))
        return np.vstack(out)
    p = sample(segs)
    assert brute_point_distances(world.segments, p[:, 0], p[:, 1]).max() < 0.075
    q = sample(world.segments)
    assert brute_point_distances(segs, q[:, 0], q[:, 1]).max() < 0.075


def test_a_lone_pixel_and_a_straight_wall_keep_their_edges():
    occ = np.zeros((5, 8), dtype=bool)
    occ[1, 1] = True            # a one-pixel post: its four sides
    occ[3, 2:7] = True          # a straight wall: its four sides
    segs = straight_walls(occ, 1.0, tol_px=1.0)
    assert len(segs) == 8
    assert {tuple(s) for s in segs.tolist()} >= {(1.0, 1.0, 2.0, 1.0), (2.0, 3.0, 7.0, 3.0)}
