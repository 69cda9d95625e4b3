"""Planning: A* against the Moving AI optimal lengths and a brute-force Dijkstra, the
potential field, and the planner's checks, replanning and outcomes."""

import heapq
import math

import numpy as np
import pytest

from rotornav import OccupancyGrid, Pose2, World
from rotornav.config import GridSettings, PlannerSettings, Settings
from rotornav.explore import explore, grid_from_world
from rotornav.planning import NoPathError, PathPlanner, PotentialField, astar, inflate
from rotornav.world.movingai import read_movingai
from rotornav.world.movingai import read_scenarios

SQRT2 = math.sqrt(2.0)


def dijkstra(blocked):
    """Shortest 8-connected lengths from cell (0, 0) with no corner cutting, written apart
    from the C++ A*: a plain Dijkstra over a dict."""
    rows, cols = blocked.shape
    dist = {(0, 0): 0.0}
    heap = [(0.0, (0, 0))]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if d > dist[(r, c)]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= rr < rows and 0 <= cc < cols) or blocked[rr, cc]:
                    continue
                if dr and dc and (blocked[r + dr, c] or blocked[r, c + dc]):
                    continue
                nd = d + (SQRT2 if dr and dc else 1.0)
                if nd < dist.get((rr, cc), math.inf):
                    dist[(rr, cc)] = nd
                    heapq.heappush(heap, (nd, (rr, cc)))
    return dist


@pytest.mark.parametrize("jump_points", [False, True])
@pytest.mark.parametrize("seed", range(30))
def test_astar_equals_brute_force_dijkstra(seed, jump_points):
    rng = np.random.default_rng(seed)
    blocked = rng.random((int(rng.integers(5, 25)), int(rng.integers(5, 25)))) < rng.uniform(0.1, 0.4)
    blocked[0, 0] = False
    dist = dijkstra(blocked)
    free = np.argwhere(~blocked)
    for r, c in free[rng.choice(len(free), size=min(10, len(free)), replace=False)]:
        for heuristic in ("euclidean", "octile"):
            if (r, c) in dist:
                path = astar(blocked, (0, 0), (r, c), heuristic, jump_points)
                assert path.length == pytest.approx(dist[(r, c)], abs=1e-9)
                # The path itself: free cells, unit or diagonal steps, no corner cut, its length.
                steps = np.diff(path.cells, axis=0)
                assert np.all(np.abs(steps) <= 1) and not blocked[tuple(path.cells.T)].any()
                for (a, b), (dr, dc) in zip(path.cells[:-1], steps):
                    if dr and dc:
                        assert not blocked[a + dr, b] and not blocked[a, b + dc]
                assert np.sum(np.where(np.abs(steps).sum(axis=1) == 2, SQRT2, 1.0)) == pytest.approx(path.length)
            else:
                with pytest.raises(NoPathError):
                    astar(blocked, (0, 0), (r, c), heuristic, jump_points)


def test_core_astar_takes_any_non_zero_cell_as_blocked():
    """The C++ search's contract: 0 is free, any other value blocked. A wall written with 2s
    must be walked round, at the length the brute-force Dijkstra finds for it."""
    from rotornav import _core

    b = np.zeros((5, 5), np.uint8)
    b[0:4, 2] = 2
    for jump in (False, True):
        found, length, cells, _ = _core.astar(b, 0, 0, 0, 4, 1, jump)
        assert found and length == pytest.approx(dijkstra(b != 0)[(0, 4)], abs=1e-9)
        assert not b[tuple(cells.T)].any()


def test_astar_against_moving_ai_optimal_lengths(shared_data):
    """A seeded sample of every shared Moving AI scenario file (10 problems and the last,
    longest one): the A* and jump-point lengths equal the optimal length within 1e-2 (the
    files print about 6 significant digits)."""
    rng = np.random.default_rng(0)
    checked, worst = 0, 0.0
    for scen in sorted((shared_data / "movingai" / "scen").rglob("*.scen")):
        problems = read_scenarios(scen)
        map_path = next((shared_data / "movingai" / "maps").rglob(problems[0].map_name))
        blocked = read_movingai(map_path)
        for p in [problems[i] for i in rng.choice(len(problems), 10, replace=False)] + [problems[-1]]:
            for jump_points in (False, True):  # plain A* and the jump point search
                path = astar(blocked, (p.start[1], p.start[0]), (p.goal[1], p.goal[0]), "octile", jump_points)
                worst = max(worst, abs(path.length - p.optimal_length))
                checked += 1
    assert checked >= 2 * 16 * 11
    assert worst < 1e-2


def test_astar_bad_input():
    with pytest.raises(ValueError, match="bool array"):
        astar(np.zeros((3, 3), dtype=np.uint8), (0, 0), (2, 2))
    with pytest.raises(ValueError, match=r"2D array .* shape \(3,\)"):
        astar(np.zeros(3, dtype=bool), (0, 0), (2, 2))
    with pytest.raises(NoPathError, match=r"empty \(shape \(0, 4\)\)"):
        astar(np.zeros((0, 4), dtype=bool), (0, 0), (0, 1))
    with pytest.raises(ValueError, match=r"goal \(5, 0\) lies outside the 3 x 3 grid"):
        astar(np.zeros((3, 3), dtype=bool), (0, 0), (5, 0))
    with pytest.raises(ValueError, match="heuristic"):
        astar(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), "manhattan")
    with pytest.raises(NoPathError, match="blocked"):
        astar(np.ones((3, 3), dtype=bool), (0, 0), (2, 2))


def test_inflate_matches_distance_reference():
    rng = np.random.default_rng(4)
    blocked = rng.random((30, 40)) < 0.05
    out = inflate(blocked, 0.1, 0.33)
    # Reference: a cell is blocked when its centre is nearer than 0.33 m to a blocked square.
    centres = np.argwhere(np.ones_like(blocked))
    squares = np.argwhere(blocked)
    for r, c in centres[::7]:
        d = np.hypot(np.maximum(np.abs(squares[:, 0] - r) - 0.5, 0), np.maximum(np.abs(squares[:, 1] - c) - 0.5, 0)) * 0.1
        assert out[r, c] == bool(blocked[r, c] or (d < 0.33).any())


def u_trap():
    """A hall with a U opening towards the start and the goal behind it."""
    walls = [(0, 0, 20, 0), (20, 0, 20, 10), (20, 10, 0, 10), (0, 10, 0, 0),
             (8, 3.5, 12, 3.5), (12, 3.5, 12, 6.5), (12, 6.5, 8, 6.5)]
    return World.from_segments(walls, Pose2(2.0, 5.0, 0.0), (17.0, 5.0), "u-trap")


def test_field_alone_stalls_in_a_u_trap_and_astar_with_the_field_gets_out():
    world = u_trap()
    settings = Settings()
    grid = grid_from_world(world, settings)
    alone = PotentialField(settings.planner).path(grid, world.start, world.goal)
    assert not alone.reached  # the local minimum in front of the U's closed end
    assert alone.states[-1, 0] < 12.0
    flight = explore(world, world.start, world.goal, settings, known_map=True)
    assert flight.outcome == "reached"
    assert flight.min_clearance_m >= settings.vehicle.radius_m
    # The flight goes round the U: it leaves the row y = 5 by more than the U's half width.
    assert np.abs(flight.flown[:, 2] - 5.0).max() > 1.5


def test_an_enclosed_goal_on_the_known_map_is_unreachable_not_flown_into():
    """A goal inside a closed 2 x 2 m box: every wall of the known map is certain, so none of
    the planner's filters of sparse hits may drop it (they did: a path through the box's wall,
    ending in a collision). The plan says unreachable, before any flight."""
    walls = [(0, 0, 10, 0), (10, 0, 10, 6), (10, 6, 0, 6), (0, 6, 0, 0), (6, 2, 8, 2), (8, 2, 8, 4), (8, 4, 6, 4), (6, 4, 6, 2)]
    world = World.from_segments(walls, Pose2(2.0, 3.0, 0.0), (7.0, 3.0), "box")
    flight = explore(world, world.start, world.goal, Settings(), known_map=True)
    assert flight.outcome == "unreachable", flight.reason
    assert flight.flown_length_m == 0.0


def test_field_paths_are_clear_and_within_the_curvature_limit():
    settings = Settings()
    from rotornav.world import generate

    for kind in ("pillars", "warehouse", "office"):
        world = generate(kind, 2)
        flight = explore(world, world.start, world.goal, settings, np.random.default_rng(0))
        assert flight.outcome == "reached", (kind, flight.reason)
        # Never inside an obstacle inflated by the rotor's radius; curvature at most 1 / R_min
        # where the vehicle moves (turns on the spot are hover turns, the paper's regime 4).
        assert flight.min_clearance_m >= settings.vehicle.radius_m
        assert flight.max_curvature <= 1 / settings.planner.min_turn_radius_m + 1e-6
        speeds = np.hypot(*np.diff(flight.flown[:, 1:3], axis=0).T) / np.diff(flight.flown[:, 0])
        assert speeds.max() <= settings.planner.max_speed_mps + 1e-6


def test_replanning_triggers_when_a_new_wall_crosses_the_path():
    planner = PathPlanner(PlannerSettings(), 0.276)
    grid = OccupancyGrid()
    start, goal = Pose2(0.0, 0.0, 0.0), (8.0, 0.0)
    first = planner.step(grid, start, goal)
    assert first.status == "flying" and first.replanned
    assert np.allclose(first.waypoints[:, 1], 0.0, atol=0.1)  # nothing known: straight line
    again = planner.step(grid, start, goal)
    assert not again.replanned  # nothing new: the path stands
    # A wall across the path at x = 4, from y = -2 to 2, appears.
    for y in np.arange(-2.0, 2.0, 0.005):
        grid.add_hits(4.0, y, 5)
    after = planner.step(grid, start, goal)
    assert after.replanned and planner.replans == 2
    near_wall = (np.abs(after.waypoints[:, 0] - 4.0) < 0.3) & (np.abs(after.waypoints[:, 1]) < 2.0 + 0.276)
    assert not near_wall.any()


def test_unreachable_and_reached():
    planner = PathPlanner(PlannerSettings(), 0.276)
    grid = OccupancyGrid()
    # The goal inside a closed box of 1 m: the known map proves it out of reach.
    for t in np.arange(0.0, 1.0, 0.005):
        for x, y in ((5 + t, 0), (6, t), (6 - t, 1), (5, 1 - t)):
            grid.add_hits(x, y, 5)
    plan = planner.step(grid, Pose2(0.0, 0.5, 0.0), (5.5, 0.5))
    assert plan.status == "unreachable"
    near = planner.step(grid, Pose2(0.0, 0.5, 0.0), (0.1, 0.6))
    assert near.status == "reached"



def test_a_path_found_past_sparse_hits_is_kept_while_the_map_stands():
    # A closed wall at x = 4 whose doorway (y from -0.6 to 0.6) holds cells hit twice: only
    # the last fallback, which counts cells hit four times obstacle_hits, finds a way, and
    # the path is checked on that grid, so an unchanged map does not replan it each cycle.
    grid = OccupancyGrid()
    for y in np.arange(-20.0, 20.0, 0.005):
        grid.add_hits(4.0, y, 2 if abs(y) < 0.6 else 9)
    for x in np.arange(-20.0, 20.0, 0.005):  # a box round it all: no way through the unknown
        for y in (-20.0, 20.0):
            grid.add_hits(x, y, 9)
    for y in np.arange(-20.0, 20.0, 0.005):
        grid.add_hits(-20.0, y, 9)
        grid.add_hits(20.0, y, 9)
    planner = PathPlanner(PlannerSettings(), 0.276)
    start, goal = Pose2(0.0, 0.0, 0.0), (8.0, 0.0)
    first = planner.step(grid, start, goal)
    assert first.status in ("flying", "turn") and first.replanned
    assert np.abs(first.waypoints[:, 1]).max() < 0.6  # through the doorway
    again = planner.step(grid, start, goal)
    assert not again.replanned and planner.replans == 1


def test_astar_reads_stray_hits_that_beams_crossed_as_free():
    from rotornav import LaserRangeFinder
    from rotornav.world.world import World

    # A wall at x = 4 (y from -10 to 10) with a door 1.2 m wide at y = 0, a far wall at x = 12.
    # Two stray hits in the doorway (range noise at its jambs), then 20 noiseless scans from
    # the start whose beams cross the doorway on their way to the far wall.
    world = World(np.array([[4, -10, 4, -0.6], [4, 0.6, 4, 10], [12, -10, 12, 10]], dtype=float))
    laser, start, goal = LaserRangeFinder(), Pose2(0.0, 0.0, 0.0), (8.0, 0.0)
    grid = OccupancyGrid()
    grid.add_hits(4.0, 0.2, 2)
    grid.add_hits(4.0, -0.25, 2)
    for _ in range(20):
        grid.integrate(laser.scan(world, start), start)
    assert grid.hit_count(4.0, 0.2) == 2  # the raw hits stay
    through = PathPlanner(PlannerSettings(), 0.276).step(grid, start, goal)
    assert np.abs(through.waypoints[:, 1]).max() < 0.6  # straight through the doorway
    # On the raw hits (2 = obstacle_hits) the door is shut and the plan goes round the wall.
    round_ = PathPlanner(PlannerSettings(astar_free_space=False), 0.276).step(grid, start, goal)
    assert np.abs(round_.waypoints[:, 1]).max() > 10.0


def test_segment_clear_equals_a_brute_force_sweep_of_the_disc():
    # The fine line-of-sight check skips tiles far from the segment and stops at the first hit;
    # it must say exactly what checking every hit cell's centre against the segment says.
    from rotornav.planning.field import segment_clear

    rng = np.random.default_rng(7)
    for trial in range(40):
        grid = OccupancyGrid(GridSettings(cell_m=0.05))
        cells = rng.integers(-150, 150, size=(int(rng.integers(1, 60)), 2))  # negative tiles too
        counts = rng.integers(1, 4, size=len(cells))
        for (i, j), n in zip(cells, counts):
            grid.add_hits((i + 0.5) * 0.05, (j + 0.5) * 0.05, int(n))
        hit = {}
        for (i, j), n in zip(cells, counts):
            hit[(i, j)] = hit.get((i, j), 0) + n
        centres = np.array([((i + 0.5) * 0.05, (j + 0.5) * 0.05) for (i, j), n in hit.items() if n >= grid.hit_threshold])
        for _ in range(25):
            a, b = rng.uniform(-8, 8, 2), rng.uniform(-8, 8, 2)
            if rng.random() < 0.1:
                b = a.copy()  # a point: the disc where it stands
            r = float(rng.uniform(0.05, 1.5))
            e = b - a
            t = np.clip(((centres - a) @ e) / max(e @ e, 1e-300), 0, 1) if len(centres) else np.zeros(0)
            brute = not (len(centres) and (np.hypot(*(centres - a - t[:, None] * e).T) < r).any())
            assert segment_clear(grid, a, b, r) == brute, (trial, a, b, r)


@pytest.mark.parametrize("half_angle_deg", [60.0, 10.0, 150.0])
def test_field_force_equals_the_papers_sums_over_every_hit(half_angle_deg):
    # Eqs. 1 and 2 summed in numpy over every hit cell: attraction of goal_intensity towards
    # the goal; repulsion from each cell within field_radius_m and the cone ahead, weighted by
    # its capped hits times the cell over the squared distance. The C++ force skips the tiles
    # that cannot hold such a cell; it must give the same force (to rounding, 1e-9 relative).
    s = PlannerSettings(field_half_angle_deg=half_angle_deg)
    field = PotentialField(s)
    rng = np.random.default_rng(3)
    for _ in range(30):
        grid = OccupancyGrid(GridSettings(cell_m=0.05))
        cells = rng.integers(-120, 120, size=(int(rng.integers(1, 400)), 2))
        for i, j in cells:
            grid.add_hits((i + 0.5) * 0.05, (j + 0.5) * 0.05, int(rng.integers(1, 9)))
        ij, counts = np.unique(cells, axis=0, return_counts=True)
        hits = np.array([grid.hit_count((i + 0.5) * 0.05, (j + 0.5) * 0.05) for i, j in ij])
        pose = Pose2(*rng.uniform(-4, 4, 2), float(rng.uniform(-math.pi, math.pi)))
        goal = rng.uniform(-6, 6, 2)
        d = (ij + 0.5) * 0.05 - [pose.x, pose.y]
        dist = np.hypot(d[:, 0], d[:, 1])
        ahead = (d @ [math.cos(pose.psi), math.sin(pose.psi)]) >= math.cos(math.radians(half_angle_deg)) * dist
        use = (hits >= grid.hit_threshold) & (dist <= s.field_radius_m) & (dist > 0) & ahead
        w = np.minimum(hits[use], s.hit_cap) * 0.05 / dist[use] ** 2
        repulsion = -(w[:, None] * d[use]).sum(axis=0)
        g = goal - [pose.x, pose.y]
        expected = s.goal_intensity * g / np.hypot(*g) + s.obstacle_intensity * repulsion
        np.testing.assert_allclose(field.force(grid, pose, goal), expected, rtol=1e-9, atol=1e-12)
