"""Indoor places a MAV would fly in, generated deterministically from a seed.

Every generator returns a World with a default start pose and goal that are free for
the vehicle's disc and connected to each other; sizes (doors, aisles, gaps) are chosen
for a disc of up to about 0.35 m radius, the Blade SR's main rotor being 0.276 m. Doors
are 1.1 to 1.4 m wide, which leaves the rotor disc a margin for SLAM and laser noise on
either side.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from rotornav.config import WORLD_KINDS
from rotornav.geometry import Pose2
from rotornav.world.raster import connected
from rotornav.world.world import World

DEFAULT_RADIUS_M = 0.276  # Blade SR main rotor radius (552 mm diameter)


def _box(x0: float, y0: float, x1: float, y1: float) -> list[tuple[float, float, float, float]]:
    """The four sides of an axis-aligned rectangle."""
    return [(x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)]


def _polygon(cx: float, cy: float, radius: float, sides: int, phase: float) -> list[tuple[float, float, float, float]]:
    """A regular polygon's sides, standing for a round column."""
    a = phase + 2 * math.pi * np.arange(sides + 1) / sides
    px, py = cx + radius * np.cos(a), cy + radius * np.sin(a)
    return [(px[i], py[i], px[i + 1], py[i + 1]) for i in range(sides)]


def _wall_with_gaps(fixed: float, lo: float, hi: float, gaps: list[tuple[float, float]], horizontal: bool):
    """A straight wall from lo to hi along one axis at ``fixed`` on the other, with openings."""
    pieces, at = [], lo
    for g0, g1 in sorted(gaps):
        if g0 > at:
            pieces.append((at, g0))
        at = max(at, g1)
    if at < hi:
        pieces.append((at, hi))
    return [(a, fixed, b, fixed) if horizontal else (fixed, a, fixed, b) for a, b in pieces]


def _partition(rng: np.random.Generator, total: float, lo: float, hi: float) -> np.ndarray:
    """Cut points 0 < x1 < ... < total into parts of roughly lo to hi each."""
    n = max(1, int(round(total / rng.uniform(lo, hi))))
    widths = rng.uniform(lo, hi, size=n)
    return np.concatenate(([0.0], np.cumsum(widths / widths.sum() * total)))


def office(rng: np.random.Generator) -> World:
    """A corridor with rooms on both sides; each room has a door to the corridor, some a
    door to the next room. Start in the first room of the south side, goal in the last
    room of the north side."""
    length = rng.uniform(18.0, 30.0)
    depth = rng.uniform(3.5, 5.0)
    corridor = rng.uniform(1.8, 2.4)
    height = 2 * depth + corridor
    walls = _box(0.0, 0.0, length, height)
    centres = {}
    for side, (y_wall, y_lo, y_hi) in enumerate(((depth, 0.0, depth), (depth + corridor, depth + corridor, height))):
        cuts = _partition(rng, length, 3.0, 5.0)
        doors = []
        for i in range(len(cuts) - 1):
            width = rng.uniform(1.1, 1.4)
            at = rng.uniform(cuts[i] + 0.4, cuts[i + 1] - 0.4 - width)
            doors.append((at, at + width))
            centres[side, i] = ((cuts[i] + cuts[i + 1]) / 2, (y_lo + y_hi) / 2)
        walls += _wall_with_gaps(y_wall, 0.0, length, doors, horizontal=True)
        for x in cuts[1:-1]:
            gaps = []
            if rng.random() < 0.3:  # a door between neighbouring rooms
                width = rng.uniform(1.1, 1.3)
                at = rng.uniform(y_lo + 0.4, y_hi - 0.4 - width)
                gaps.append((at, at + width))
            walls += _wall_with_gaps(x, y_lo, y_hi, gaps, horizontal=False)
        centres[side, "last"] = centres[side, len(cuts) - 2]
    sx, sy = centres[0, 0]
    gx, gy = centres[1, "last"]
    return World.from_segments(walls, Pose2(sx, sy, math.pi / 2), (gx, gy), "office")


def maze(rng: np.random.Generator) -> World:
    """A maze of square cells carved by a randomised depth-first search, with a few
    extra openings so some routes loop. Start in the south-west cell, goal in the
    north-east one."""
    nx, ny = int(rng.integers(6, 10)), int(rng.integers(5, 8))
    s = rng.uniform(1.6, 2.2)
    east = np.ones((ny, nx), dtype=bool)  # wall on the east side of cell (j, i)
    north = np.ones((ny, nx), dtype=bool)
    seen = np.zeros((ny, nx), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    while stack:
        j, i = stack[-1]
        options = [(dj, di) for dj, di in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= j + dj < ny and 0 <= i + di < nx and not seen[j + dj, i + di]]
        if not options:
            stack.pop()
            continue
        dj, di = options[int(rng.integers(len(options)))]
        if di == 1:
            east[j, i] = False
        elif di == -1:
            east[j, i - 1] = False
        elif dj == 1:
            north[j, i] = False
        else:
            north[j - 1, i] = False
        seen[j + dj, i + di] = True
        stack.append((j + dj, i + di))
    # Braid: remove about a tenth of the inner walls.
    east[:, :-1] &= rng.random((ny, nx - 1)) > 0.1
    north[:-1, :] &= rng.random((ny - 1, nx)) > 0.1
    walls = _box(0.0, 0.0, nx * s, ny * s)
    for i in range(nx - 1):  # vertical lines x = (i + 1) s, merged along y
        walls += _merge_runs(east[:, i], lambda a, b, x=(i + 1) * s: (x, a * s, x, b * s))
    for j in range(ny - 1):
        walls += _merge_runs(north[j, :], lambda a, b, y=(j + 1) * s: (a * s, y, b * s, y))
    start = Pose2(0.5 * s, 0.5 * s, 0.0)
    return World.from_segments(walls, start, ((nx - 0.5) * s, (ny - 0.5) * s), "maze")


def _merge_runs(present: np.ndarray, make: Callable[[int, int], tuple]) -> list[tuple]:
    """One segment per run of consecutive wall pieces along a line of cells."""
    out, start = [], None
    for k, on in enumerate([*present.tolist(), False]):
        if on and start is None:
            start = k
        elif not on and start is not None:
            out.append(make(start, k))
            start = None
    return out


def warehouse(rng: np.random.Generator) -> World:
    """A hall with rows of shelves along x, aisles between them and a few cross aisles.
    Start at the west end, goal at the east end."""
    length = rng.uniform(20.0, 30.0)
    shelf, aisle = rng.uniform(0.8, 1.2), rng.uniform(1.6, 2.4)
    n_rows = int(rng.integers(3, 6))
    height = n_rows * shelf + (n_rows + 1) * aisle
    walls = _box(0.0, 0.0, length, height)
    x_lo, x_hi = 3.0, length - 3.0  # open ends for the start and goal
    for r in range(n_rows):
        y0 = aisle + r * (shelf + aisle)
        cross = sorted(rng.uniform(x_lo + 2.0, x_hi - 4.0, size=int(rng.integers(1, 3))))
        gaps = [(c, c + rng.uniform(1.6, 2.2)) for c in cross]
        x = x_lo
        for g0, g1 in [*gaps, (x_hi, x_hi)]:
            if g0 - x > 0.5:
                walls += _box(x, y0, g0, y0 + shelf)
            x = max(x, g1)
    start = Pose2(1.5, height / 2, 0.0)
    goal = (length - 1.5, float(rng.uniform(1.0, height - 1.0)))
    return World.from_segments(walls, start, goal, "warehouse")


def pillars(rng: np.random.Generator) -> World:
    """A hall with square and round columns placed at random, at least 1.2 m apart edge
    to edge. Start at the west wall, goal at the east wall."""
    length, height = rng.uniform(20.0, 30.0), rng.uniform(12.0, 18.0)
    start = Pose2(1.5, float(rng.uniform(2.0, height - 2.0)), 0.0)
    goal = (length - 1.5, float(rng.uniform(2.0, height - 2.0)))
    walls = _box(0.0, 0.0, length, height)
    placed: list[tuple[float, float, float]] = []
    target = int(length * height / rng.uniform(7.0, 12.0))
    for _ in range(target * 20):
        if len(placed) >= target:
            break
        r = rng.uniform(0.2, 0.45)
        cx, cy = rng.uniform(r + 1.2, length - r - 1.2), rng.uniform(r + 1.2, height - r - 1.2)
        if any(math.hypot(cx - px, cy - py) < r + pr + 1.2 for px, py, pr in placed):
            continue
        if min(math.hypot(cx - start.x, cy - start.y), math.hypot(cx - goal[0], cy - goal[1])) < r + 1.5:
            continue
        placed.append((cx, cy, r))
        if rng.random() < 0.5:
            half = r / math.sqrt(2)  # a square column inscribed in the same circle
            walls += _box(cx - half, cy - half, cx + half, cy + half)
        else:
            walls += _polygon(cx, cy, r, 12, rng.uniform(0, math.pi))
    return World.from_segments(walls, start, goal, "pillars")


def dead_end(rng: np.random.Generator) -> World:
    """A hall with a U-shaped trap between start and goal, opening towards the start
    (the paper's Fig. 7): flying straight at the goal leads into the U."""
    length = rng.uniform(16.0, 24.0)
    inner = rng.uniform(2.5, 4.0)  # the U's inner width
    arm = rng.uniform(3.0, 5.0)  # the U's depth
    gap = rng.uniform(2.0, 3.5)  # free space between the U and the hall's long walls
    height = inner + 2 * gap
    yc = height / 2
    xb = length / 2 + rng.uniform(-1.0, 1.0) + arm / 2  # the U's closed end
    walls = _box(0.0, 0.0, length, height)
    walls += [
        (xb - arm, yc - inner / 2, xb, yc - inner / 2),
        (xb, yc - inner / 2, xb, yc + inner / 2),
        (xb, yc + inner / 2, xb - arm, yc + inner / 2),
    ]
    start = Pose2(1.5, yc, 0.0)
    goal = (length - 1.5, yc)
    return World.from_segments(walls, start, goal, "dead-end")


GENERATORS: dict[str, Callable[[np.random.Generator], World]] = {
    "office": office,
    "maze": maze,
    "warehouse": warehouse,
    "pillars": pillars,
    "dead-end": dead_end,
}
assert tuple(GENERATORS) == WORLD_KINDS


def generate(kind: str, seed: int = 0, radius_m: float = DEFAULT_RADIUS_M) -> World:
    """A generated building of ``kind`` (office, maze, warehouse, pillars, dead-end) for
    ``seed``, checked to have its start and goal connected for a disc of ``radius_m``."""
    if kind not in GENERATORS:
        raise ValueError(f"unknown world kind {kind!r}; choose one of {', '.join(GENERATORS)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"world seed must be a non-negative integer, got {seed!r}")
    world = GENERATORS[kind](np.random.default_rng([int(seed), WORLD_KINDS.index(kind)]))
    world = World(world.segments, world.start, world.goal, f"{kind}-{seed}")
    start, goal = world.start, world.goal
    if not connected(world, (start.x, start.y), goal, radius_m):
        raise ValueError(
            f"{kind} world {seed}: start and goal are not connected for a disc of radius {radius_m} m "
            "(its openings are too narrow for this vehicle)"
        )
    return world
