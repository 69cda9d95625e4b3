"""Indoor places a MAV would fly in, generated deterministically from a seed.

Buildings as they are: every wall is a closed polygon with two faces and two ends, its
thickness drawn per wall (``WorldSettings.wall_thickness_m``, default 0.10 to 0.25 m); doors
are 0.8 to 1.2 m wide (the Blade SR's rotor is 0.552 m across); rooms hold desks, tables and
chairs (their legs small posts) and cabinets; halls hold columns, pallet racks (uprights and
loads, bays left empty) and partitions at any angle; halls and corridors run up to 60 m. Every generator returns a World with its
doors listed and a default start pose and goal that are free for the vehicle's disc and
connected to each other.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from rotornav.config import WORLD_KINDS, WorldSettings
from rotornav.geometry import Pose2
from rotornav.world.raster import connected
from rotornav.world.world import Door, World

DEFAULT_RADIUS_M = 0.276  # Blade SR main rotor radius (552 mm diameter)
DOOR_WIDTH_M = (0.8, 1.2)  # doors of real buildings
LEG_RADIUS_M = 0.02  # a table's or chair's leg, drawn as a small post


class _Builder:
    """Walls as closed polygons: a wall's centreline becomes a rectangle of its thickness."""

    def __init__(self, rng: np.random.Generator, thickness_m: tuple[float, float]) -> None:
        self.rng = rng
        self.lo, self.hi = thickness_m
        self.segments: list[tuple[float, float, float, float]] = []
        self.doors: list[Door] = []

    def thickness(self) -> float:
        """One wall's thickness, m (0: a wall of one face)."""
        return float(self.rng.uniform(self.lo, self.hi)) if self.hi > 0 else 0.0

    def polygon(self, points) -> None:
        """A closed polygon's sides."""
        pts = [*points, points[0]]
        self.segments += [(pts[i][0], pts[i][1], pts[i + 1][0], pts[i + 1][1]) for i in range(len(points))]

    def slab(self, x0: float, y0: float, x1: float, y1: float, t: float, extend=(True, True)) -> None:
        """A wall along the centreline (x0, y0)-(x1, y1), t thick; an end that meets another
        wall is extended by t/2, so that the two close the corner."""
        length = math.hypot(x1 - x0, y1 - y0)
        if length <= 0:
            return
        if t <= 0:
            self.segments.append((x0, y0, x1, y1))
            return
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        e0, e1 = (t / 2 if e else 0.0 for e in extend)
        ax, ay, bx, by = x0 - ux * e0, y0 - uy * e0, x1 + ux * e1, y1 + uy * e1
        px, py = -uy * t / 2, ux * t / 2
        self.polygon([(ax + px, ay + py), (bx + px, by + py), (bx - px, by - py), (ax - px, ay - py)])

    def rect(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """An axis-aligned solid block: a cabinet, a desk, a shelf."""
        self.polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])

    def post(self, cx: float, cy: float, r: float, sides: int = 8, phase: float = 0.0) -> None:
        """A round post or column as a regular polygon."""
        a = phase + 2 * math.pi * np.arange(sides) / sides
        self.polygon(list(zip((cx + r * np.cos(a)).tolist(), (cy + r * np.sin(a)).tolist())))

    def outline(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """A building's outer walls around the rectangle of centrelines."""
        for a, b, c, d in ((x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)):
            self.slab(a, b, c, d, self.thickness())

    def wall_with_doors(self, fixed: float, lo: float, hi: float, doors: list[tuple[float, float]],
                        horizontal: bool) -> None:
        """A straight wall from lo to hi along one axis at ``fixed`` on the other, with door
        openings (lo, hi of each along the wall); its ends meet other walls, its jambs do not."""
        t = self.thickness()
        at = lo
        for g0, g1 in [*sorted(doors), (hi, hi)]:
            if g0 > at:
                piece = (at, fixed, g0, fixed) if horizontal else (fixed, at, fixed, g0)
                self.slab(*piece, t, extend=(at == lo, g0 == hi))
            at = max(at, g1)
        for g0, g1 in doors:
            mid = (g0 + g1) / 2
            self.doors.append(Door(*((mid, fixed) if horizontal else (fixed, mid)), g1 - g0, not horizontal))

    def world(self, start: Pose2, goal: tuple[float, float], name: str) -> World:
        return World(np.array(self.segments, dtype=np.float64).reshape(-1, 4), start, goal, name, tuple(self.doors))


def _partition(rng: np.random.Generator, total: float, lo: float, hi: float) -> np.ndarray:
    """Cut points 0 < x1 < ... < total into parts of roughly lo to hi each."""
    n = max(1, int(round(total / rng.uniform(lo, hi))))
    widths = rng.uniform(lo, hi, size=n)
    return np.concatenate(([0.0], np.cumsum(widths / widths.sum() * total)))


def _table(b: _Builder, cx: float, cy: float, w: float, d: float) -> None:
    """A table of w x d m centred at (cx, cy): four legs."""
    for sx in (-1, 1):
        for sy in (-1, 1):
            b.post(cx + sx * (w / 2 - 0.05), cy + sy * (d / 2 - 0.05), LEG_RADIUS_M, 6)


def _furnish_room(b: _Builder, rng: np.random.Generator, x0: float, x1: float, wall_y: float, inward: int) -> None:
    """Furniture along a room's outer wall (at y = wall_y, the room lying towards ``inward``
    = +1 or -1 in y), within 1.3 m of it: a desk or a table with a chair, a cabinet in a
    corner. The room's middle and its corridor side stay free (the doors are there)."""
    face = wall_y + inward * 0.15  # past the thickest wall's half
    width = x1 - x0
    desk_w, desk_d = rng.uniform(1.2, 1.6), rng.uniform(0.6, 0.75)
    cx = rng.uniform(x0 + 0.3 + desk_w / 2, max(x0 + 0.3 + desk_w / 2, x1 - 0.9 - desk_w / 2))
    cy = face + inward * (0.05 + desk_d / 2)
    if rng.random() < 0.5:  # a desk with a modesty panel: solid to the laser
        b.rect(cx - desk_w / 2, min(cy - inward * desk_d / 2, cy + inward * desk_d / 2),
               cx + desk_w / 2, max(cy - inward * desk_d / 2, cy + inward * desk_d / 2))
    else:
        _table(b, cx, cy, desk_w, desk_d)
    _table(b, cx + rng.uniform(-0.3, 0.3), face + inward * (desk_d + 0.35), 0.42, 0.42)  # a chair
    if width > 2.8:  # a cabinet in the corner away from the desk
        cw, cd = rng.uniform(0.6, 0.9), rng.uniform(0.4, 0.5)
        b.rect(x1 - 0.2 - cw, min(face, face + inward * cd), x1 - 0.2, max(face, face + inward * cd))


def office(rng: np.random.Generator, b: _Builder) -> World:
    """A corridor of up to 60 m with rooms on both sides; each room has a door to the
    corridor, some a door to the next room, and furniture along its outer wall. Start in the
    first room of the south side, goal in the last room of the north side."""
    length = rng.uniform(18.0, 60.0)
    depth = rng.uniform(3.5, 5.0)
    corridor = rng.uniform(1.8, 2.4)
    height = 2 * depth + corridor
    b.outline(0.0, 0.0, length, height)
    centres = {}
    for side, (y_wall, y_lo, y_hi) in enumerate(((depth, 0.0, depth), (depth + corridor, depth + corridor, height))):
        cuts = _partition(rng, length, 3.0, 5.0)
        doors = []
        outer, inward = (0.0, 1) if side == 0 else (height, -1)
        for i in range(len(cuts) - 1):
            width = rng.uniform(*DOOR_WIDTH_M)
            at = rng.uniform(cuts[i] + 0.5, cuts[i + 1] - 0.5 - width)
            doors.append((at, at + width))
            # The middle of the room, a little to the corridor side of it: clear of the furniture.
            centres[side, i] = ((cuts[i] + cuts[i + 1]) / 2, outer + inward * 0.6 * depth)
            _furnish_room(b, rng, cuts[i], cuts[i + 1], outer, inward)
        b.wall_with_doors(y_wall, 0.0, length, doors, horizontal=True)
        for x in cuts[1:-1]:
            gaps = []
            if rng.random() < 0.3:  # a door between neighbouring rooms, on their corridor side
                width = rng.uniform(*DOOR_WIDTH_M)
                near, far = (y_hi - 0.5 - width, y_lo + depth / 2) if side == 0 else (y_lo + 0.5, y_hi - depth / 2 - width)
                at = rng.uniform(min(near, far), max(near, far))
                gaps.append((at, at + width))
            b.wall_with_doors(x, y_lo, y_hi, gaps, horizontal=False)
        centres[side, "last"] = centres[side, len(cuts) - 2]
    sx, sy = centres[0, 0]
    gx, gy = centres[1, "last"]
    return b.world(Pose2(sx, sy, math.pi / 2), (gx, gy), "office")


def maze(rng: np.random.Generator, b: _Builder) -> World:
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
    b.outline(0.0, 0.0, nx * s, ny * s)
    for i in range(nx - 1):  # vertical lines x = (i + 1) s, merged along y
        for a, c in _runs(east[:, i]):
            b.slab((i + 1) * s, a * s, (i + 1) * s, c * s, b.thickness())
    for j in range(ny - 1):
        for a, c in _runs(north[j, :]):
            b.slab(a * s, (j + 1) * s, c * s, (j + 1) * s, b.thickness())
    start = Pose2(0.5 * s, 0.5 * s, 0.0)
    return b.world(start, ((nx - 0.5) * s, (ny - 0.5) * s), "maze")


def _runs(present: np.ndarray) -> list[tuple[int, int]]:
    """(first, last + 1) of each run of consecutive wall pieces along a line of cells."""
    out, start = [], None
    for k, on in enumerate([*present.tolist(), False]):
        if on and start is None:
            start = k
        elif not on and start is not None:
            out.append((start, k))
            start = None
    return out


def _rack(b: _Builder, rng: np.random.Generator, x0: float, x1: float, y0: float, depth: float) -> None:
    """A pallet rack from x0 to x1 along x, ``depth`` deep from y0: uprights (8 cm square
    posts) on both faces every bay of 2.4 to 3 m, and in each bay a load (a pallet box set
    back 0 to 15 cm from either face) or, one bay in five, nothing: the laser sees through."""
    cuts = _partition(rng, x1 - x0, 2.4, 3.0) + x0
    for x in cuts:
        for y in (y0, y0 + depth - 0.08):
            b.rect(float(x) - 0.04, y, float(x) + 0.04, y + 0.08)
    for a, c in zip(cuts[:-1], cuts[1:]):
        if rng.random() < 0.2:
            continue
        front, back = rng.uniform(0.0, 0.15, size=2)
        b.rect(float(a) + 0.1, y0 + front, float(c) - 0.1, y0 + depth - back)


def warehouse(rng: np.random.Generator, b: _Builder) -> World:
    """A hall of up to 60 m with rows of pallet racks along x, aisles between them, a few
    cross aisles, and round columns along the walls. Start at the west end, goal at the east end."""
    length = rng.uniform(20.0, 60.0)
    shelf, aisle = rng.uniform(0.8, 1.2), rng.uniform(1.6, 2.4)
    n_rows = int(rng.integers(3, 6))
    height = n_rows * shelf + (n_rows + 1) * aisle
    b.outline(0.0, 0.0, length, height)
    x_lo, x_hi = 3.0, length - 3.0  # open ends for the start and goal
    for r in range(n_rows):
        y0 = aisle + r * (shelf + aisle)
        cross = sorted(rng.uniform(x_lo + 2.0, x_hi - 4.0, size=int(rng.integers(1, 2 + int(length // 20)))))
        gaps = [(c, c + rng.uniform(1.6, 2.2)) for c in cross]
        x = x_lo
        for g0, g1 in [*gaps, (x_hi, x_hi)]:
            if g0 - x > 0.5:
                _rack(b, rng, x, g0, y0, shelf)
            x = max(x, g1)
    for x in np.arange(rng.uniform(4.0, 8.0), length - 4.0, rng.uniform(6.0, 10.0)):  # columns in the walls' line
        r = rng.uniform(0.15, 0.25)
        for y in (0.0, height):
            b.post(float(x), y, r, 12)
    start = Pose2(1.5, height / 2, 0.0)
    goal = (length - 1.5, float(rng.uniform(1.0, height - 1.0)))
    return b.world(start, goal, "warehouse")


def pillars(rng: np.random.Generator, b: _Builder) -> World:
    """A hall with square and round columns, partitions at any angle and tables, at least
    1.2 m apart edge to edge. Start at the west wall, goal at the east wall."""
    length, height = rng.uniform(20.0, 40.0), rng.uniform(12.0, 18.0)
    start = Pose2(1.5, float(rng.uniform(2.0, height - 2.0)), 0.0)
    goal = (length - 1.5, float(rng.uniform(2.0, height - 2.0)))
    b.outline(0.0, 0.0, length, height)
    placed: list[tuple[float, float, float]] = []  # bounding circles
    target = int(length * height / rng.uniform(7.0, 12.0))
    for _ in range(target * 20):
        if len(placed) >= target:
            break
        kind = rng.random()
        r = rng.uniform(0.2, 0.45) if kind < 0.7 else rng.uniform(0.8, 1.5)  # a column, or a partition / table
        cx, cy = rng.uniform(r + 1.2, length - r - 1.2), rng.uniform(r + 1.2, height - r - 1.2)
        if any(math.hypot(cx - px, cy - py) < r + pr + 1.2 for px, py, pr in placed):
            continue
        if min(math.hypot(cx - start.x, cy - start.y), math.hypot(cx - goal[0], cy - goal[1])) < r + 1.5:
            continue
        placed.append((cx, cy, r))
        if kind < 0.35:
            half = r / math.sqrt(2)  # a square column inscribed in the same circle
            b.rect(cx - half, cy - half, cx + half, cy + half)
        elif kind < 0.7:
            b.post(cx, cy, r, 12, rng.uniform(0, math.pi))
        elif kind < 0.9:  # a partition at any angle
            a = rng.uniform(0, math.pi)
            dx, dy = r * math.cos(a), r * math.sin(a)
            b.slab(cx - dx, cy - dy, cx + dx, cy + dy, b.thickness() or 0.1, extend=(False, False))
        else:
            _table(b, cx, cy, 1.2 * r, 0.8 * r)
    return b.world(start, goal, "pillars")


def dead_end(rng: np.random.Generator, b: _Builder) -> World:
    """A hall with a U-shaped trap between start and goal, opening towards the start
    (the paper's Fig. 7), its arms splayed by up to 20 deg: flying straight at the goal
    leads into the U."""
    length = rng.uniform(16.0, 24.0)
    inner = rng.uniform(2.5, 4.0)  # the U's inner width at its closed end
    arm = rng.uniform(3.0, 5.0)  # the U's depth
    splay = math.radians(rng.uniform(0.0, 20.0))
    gap = rng.uniform(2.0, 3.5) + arm * math.tan(splay)  # free space between the U's mouth and the long walls
    height = inner + 2 * gap
    yc = height / 2
    xb = length / 2 + rng.uniform(-1.0, 1.0) + arm / 2  # the U's closed end
    b.outline(0.0, 0.0, length, height)
    t = b.thickness()
    lo, hi = yc - inner / 2, yc + inner / 2
    open_dy = arm * math.tan(splay)
    b.slab(xb, lo, xb, hi, t)
    b.slab(xb, lo, xb - arm, lo - open_dy, t, extend=(True, False))
    b.slab(xb, hi, xb - arm, hi + open_dy, t, extend=(True, False))
    return b.world(Pose2(1.5, yc, 0.0), (length - 1.5, yc), "dead-end")


GENERATORS: dict[str, Callable[[np.random.Generator, _Builder], World]] = {
    "office": office,
    "maze": maze,
    "warehouse": warehouse,
    "pillars": pillars,
    "dead-end": dead_end,
}
assert tuple(GENERATORS) == WORLD_KINDS


def generate(kind: str, seed: int = 0, radius_m: float = DEFAULT_RADIUS_M,
             wall_thickness_m: tuple[float, float] | None = None) -> World:
    """A generated building of ``kind`` (office, maze, warehouse, pillars, dead-end) for
    ``seed``, its walls drawn ``wall_thickness_m`` thick (low, high; default
    WorldSettings'), checked to have its start and goal connected for a disc of ``radius_m``."""
    if kind not in GENERATORS:
        raise ValueError(f"unknown world kind {kind!r}; choose one of {', '.join(GENERATORS)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"world seed must be a non-negative integer, got {seed!r}")
    thickness = WorldSettings(**({} if wall_thickness_m is None else {"wall_thickness_m": wall_thickness_m})).wall_thickness_m
    rng = np.random.default_rng([int(seed), WORLD_KINDS.index(kind)])
    world = GENERATORS[kind](rng, _Builder(rng, thickness))
    world = World(world.segments, world.start, world.goal, f"{kind}-{seed}", world.doors)
    start, goal = world.start, world.goal
    if not connected(world, (start.x, start.y), goal, radius_m):
        raise ValueError(
            f"{kind} world {seed}: start and goal are not connected for a disc of radius {radius_m} m "
            "(its openings are too narrow for this vehicle)"
        )
    return world
