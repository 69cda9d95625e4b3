"""Walls from a raster as straight lines: the outlines of its occupied pixels traced into
closed loops and simplified (Douglas-Peucker), so that a diagonal wall drawn in pixels is one
straight wall again rather than a staircase of pixel edges."""

from __future__ import annotations

import math

import numpy as np


def pixel_loops(occupied: np.ndarray) -> list[np.ndarray]:
    """The outlines of the occupied pixels (row 0 at the lowest y) as closed loops of pixel
    corners (K x 2 arrays of x = column, y = row), each traced with the occupied side on its
    left; where two pixels meet at a corner only, the loop turns left (the pixels stay apart)."""
    occ = np.pad(np.asarray(occupied, dtype=bool), 1)
    out: dict[tuple[int, int], list[tuple[int, int]]] = {}

    def add(a, b):
        out.setdefault(a, []).append(b)

    # Horizontal edges on line y = k (padded rows k - 1 below, k above), for x from c to c + 1.
    below, above = occ[:-1, 1:-1], occ[1:, 1:-1]
    for k, c in np.argwhere(above & ~below):
        add((c, k), (c + 1, k))  # occupied above: going +x keeps it on the left
    for k, c in np.argwhere(below & ~above):
        add((c + 1, k), (c, k))
    # Vertical edges on line x = k (padded columns k - 1 left, k right), for y from r to r + 1.
    left, right = occ[1:-1, :-1], occ[1:-1, 1:]
    for r, k in np.argwhere(right & ~left):
        add((k, r + 1), (k, r))  # occupied right: going -y keeps it on the left
    for r, k in np.argwhere(left & ~right):
        add((k, r), (k, r + 1))
    loops = []
    while out:
        start = next(iter(out))
        loop, at, heading = [start], start, None
        while True:
            nexts = out[at]
            if len(nexts) == 1 or heading is None:
                nxt = nexts.pop(0)
            else:  # a corner shared by two pixels only: turn left of the way in
                hx, hy = heading
                nxt = max(nexts, key=lambda b: hx * (b[1] - at[1]) - hy * (b[0] - at[0]))
                nexts.remove(nxt)
            if not nexts:
                del out[at]
            heading = (nxt[0] - at[0], nxt[1] - at[1])
            at = nxt
            if at == start:  # closed (at a shared corner the pairing may differ: still a closed outline)
                break
            loop.append(at)
        loops.append(np.array(loop, dtype=np.float64))  # the edges above are in unpadded pixel corners
    return loops


def _corners(loop: np.ndarray) -> np.ndarray:
    """The loop's vertices where it turns (collinear ones dropped)."""
    prev, nxt = np.roll(loop, 1, axis=0), np.roll(loop, -1, axis=0)
    cross = (loop[:, 0] - prev[:, 0]) * (nxt[:, 1] - loop[:, 1]) - (loop[:, 1] - prev[:, 1]) * (nxt[:, 0] - loop[:, 0])
    keep = cross != 0
    return loop[keep] if keep.sum() >= 3 else loop


def _douglas_peucker(points: np.ndarray, tol: float) -> np.ndarray:
    """An open polyline simplified: the points kept lie within ``tol`` of each left out."""
    keep = np.zeros(len(points), dtype=bool)
    keep[0] = keep[-1] = True
    stack = [(0, len(points) - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        a, b = points[i], points[j]
        d = b - a
        n = math.hypot(*d)
        seg = points[i + 1 : j] - a
        dist = np.abs(d[0] * seg[:, 1] - d[1] * seg[:, 0]) / n if n > 0 else np.hypot(seg[:, 0], seg[:, 1])
        k = int(np.argmax(dist))
        if dist[k] > tol:
            m = i + 1 + k
            keep[m] = True
            stack += [(i, m), (m, j)]
    return points[keep]


def simplify_loop(loop: np.ndarray, tol: float) -> np.ndarray:
    """A closed loop simplified to within ``tol`` (same units): split at its vertex farthest
    from its first, and each half simplified."""
    pts = _corners(loop)
    if tol <= 0 or len(pts) <= 4:
        return pts
    far = int(np.argmax(np.hypot(*(pts - pts[0]).T)))
    first = _douglas_peucker(pts[: far + 1], tol)
    second = _douglas_peucker(np.vstack((pts[far:], pts[:1])), tol)
    return np.vstack((first, second[1:-1]))


def straight_walls(occupied: np.ndarray, resolution_m: float, origin_x: float = 0.0, origin_y: float = 0.0,
                   origin_yaw: float = 0.0, tol_px: float = 0.75, outside_occupied: bool = False) -> np.ndarray:
    """Wall segments (N x 4, m) along the outlines of the occupied pixels, each outline
    simplified to within ``tol_px`` pixels (a pixel staircase is one straight wall; corners
    and walls of a pixel stay). Placement as walls_from_occupancy."""
    occ = np.asarray(occupied, dtype=bool)
    if outside_occupied:
        occ = np.pad(occ, 1, constant_values=True)
    segs = []
    for loop in pixel_loops(occ):
        pts = simplify_loop(loop, tol_px)
        closed = np.vstack((pts, pts[:1]))
        segs.append(np.hstack((closed[:-1], closed[1:])))
    if not segs:
        return np.zeros((0, 4))
    pix = np.vstack(segs)
    if outside_occupied:
        pix = pix - 1.0
    return place_pixels(pix, resolution_m, origin_x, origin_y, origin_yaw)


def place_pixels(pix: np.ndarray, resolution_m: float, origin_x: float = 0.0, origin_y: float = 0.0,
                 origin_yaw: float = 0.0) -> np.ndarray:
    """Segments in pixel corners (N x 4: x = column, y = row) as metres in the global frame:
    scaled by ``resolution_m`` and rotated by ``origin_yaw`` about the origin, then moved to it."""
    pix = np.asarray(pix, dtype=np.float64) * resolution_m
    c, s = math.cos(origin_yaw), math.sin(origin_yaw)
    out = np.empty_like(pix)
    for a in (0, 2):
        out[:, a] = origin_x + c * pix[:, a] - s * pix[:, a + 1]
        out[:, a + 1] = origin_y + s * pix[:, a] + c * pix[:, a + 1]
    return out


__all__ = ["pixel_loops", "place_pixels", "simplify_loop", "straight_walls"]
