"""Buildings as they are: walls with two faces, doors of real widths, worlds from map files
and from recorded logs, and the SLAM and the planner in them, against analytic answers and
the simulator's truth."""

import math

import numpy as np
import pytest

from rotornav import LaserRangeFinder, OccupancyGrid, Pose2
from rotornav.bench import lap_guess
from rotornav.config import PlannerSettings, Settings, SlamSettings
from rotornav.mission import fly_mission
from rotornav.planning.planner import PathPlanner
from rotornav.slam.slam import Slam
from rotornav.world import Door, World, generate, load, world_from_log, write_world_map
from rotornav.world.generators import _Builder

ROTOR = 0.276  # Blade SR main rotor radius, m
MARGIN = Settings().mission.safety_margin_m


def test_generated_walls_have_both_faces_where_the_thickness_puts_them():
    # Every wall 0.2 m thick: the office's west outer wall, centred on x = 0, has its inner
    # face at x = +0.1 and its outer face at -0.1. A ray west from the start meets the inner
    # face, one east from outside the building the outer face: exact, to rounding.
    world = generate("office", 2, wall_thickness_m=(0.2, 0.2))
    s = world.start
    assert world.cast(s.x, s.y, np.array([math.pi]), 50.0)[0] == pytest.approx(s.x - 0.1, abs=1e-9)
    assert world.cast(-1.0, s.y, np.array([0.0]), 50.0)[0] == pytest.approx(0.9, abs=1e-9)
    # One face alone, as before, with no thickness.
    thin = generate("office", 2, wall_thickness_m=(0.0, 0.0))
    assert thin.cast(thin.start.x, thin.start.y, np.array([math.pi]), 50.0)[0] == pytest.approx(thin.start.x, abs=1e-9)


@pytest.mark.parametrize("kind", ["office", "maze", "warehouse", "pillars", "dead-end"])
def test_every_generated_wall_is_closed(kind):
    # Closed polygons: every segment's end is another segment's start, so each wall has two
    # faces and ends, and no ray slips into a wall's inside.
    world = generate(kind, 4)
    starts = {(round(a, 9), round(b, 9)) for a, b in world.segments[:, :2]}
    ends = [(round(a, 9), round(b, 9)) for a, b in world.segments[:, 2:]]
    assert all(e in starts for e in ends)


def test_office_doors_are_of_real_widths_and_listed():
    widths = [d.width_m for seed in range(10) for d in generate("office", seed).doors]
    assert len(widths) > 100 and min(widths) >= 0.8 and max(widths) <= 1.2
    # A 0.8 m door passes the rotor with its safety margin (0.712 m); a 0.6 m door leaves the
    # rotor (0.552 m) 2.4 cm a side: not passable with the margin.
    assert Door(0, 0, 0.8, True).passable(ROTOR, MARGIN) and not Door(0, 0, 0.6, True).passable(ROTOR, MARGIN)


def _door_world(width_m: float) -> World:
    """Two 4 x 4 m rooms split by a 0.15 m wall with a door of ``width_m`` in it, every wall a
    closed polygon; start in the west room, goal in the east room."""
    b = _Builder(np.random.default_rng(0), (0.15, 0.15))
    b.outline(0.0, 0.0, 8.0, 4.0)
    at = 2.0 - width_m / 2
    b.wall_with_doors(4.0, 0.0, 4.0, [(at, at + width_m)], horizontal=False)
    return b.world(Pose2(1.5, 2.0, 0.0), (6.5, 2.0), f"door-{width_m}")


def _known_grid(world: World) -> OccupancyGrid:
    """The SLAM grid the vehicle would have of the whole world: noiseless scans at the truth
    from a lattice of poses."""
    laser, grid = LaserRangeFinder(), OccupancyGrid()
    for x in np.arange(1.0, 7.5, 0.5):
        for y in np.arange(1.0, 3.5, 0.5):
            p = Pose2(float(x), float(y), 0.0)
            if world.disc_free(p.x, p.y, 0.3):
                for psi in (0.0, math.pi):
                    q = Pose2(p.x, p.y, psi)
                    grid.integrate(laser.scan(world, q), q)
    return grid


@pytest.mark.parametrize("width, passes", [(0.8, True), (0.6, False)])
def test_planner_passes_a_door_the_rotor_fits_and_refuses_one_it_does_not(width, passes):
    # The mission's planner: the disc of the rotor with its safety margin, then the rotor
    # alone. A 0.8 m door leaves 12.4 cm a side: a way; a 0.6 m door leaves 2.4 cm, less than
    # a 0.1 m A* cell's rounding: no way, the goal is out of reach.
    world = _door_world(width)
    planner = PathPlanner(PlannerSettings(), ROTOR + MARGIN, rotor_radius_m=ROTOR)
    plan = planner.step(_known_grid(world), world.start, world.goal)
    assert (plan.status != "unreachable") == passes, plan.reason


def test_a_narrow_passable_door_is_flown_through_not_declared_unreachable():
    # Regression: with a 0.85 m door the mission's first plan (margin and all) found no way and
    # it ended "unreachable" at t = 0, though the rotor passes with 15 cm a side.
    world = _door_world(0.85)
    s = fly_mission(world, world.start, world.goal, Settings(), seed=0).summary()
    assert s["outcome"] == "reached", s["reason"]
    assert s["min_wall_clearance_m"] > 0.0


def test_slam_along_a_two_faced_wall_office_from_its_map_file():
    # The office of seed 0 written as a map file and read back: every wall has two faces. A
    # scripted flight of 600 scans 2.5 cm apart, guesses up to 0.2 m and 5 deg off, 1.5 %
    # noise, against the simulator's truth. Measured: position RMS 1.6 cm (4.5 cm before the
    # hits were sided), heading 0.07 deg. Bounds: the 2 cm median over flights with
    # room for one draw, and 0.2 deg.
    import tempfile
    from rotornav.bench import lap_poses

    generated = generate("office", 0)
    with tempfile.TemporaryDirectory() as folder:
        world = load(write_world_map(generated, f"{folder}/office.yaml")).with_endpoints(generated.start, generated.goal)
    poses = lap_poses(world, 0.025)[:600]
    laser, rng, slam = LaserRangeFinder(), np.random.default_rng(0), Slam(SlamSettings())
    slam.update(laser.scan(world, poses[0], rng), poses[0])
    errors = []
    for p in poses[1:]:
        e = slam.update(laser.scan(world, p, rng), lap_guess(p, rng))
        errors.append((math.hypot(e.pose.x - p.x, e.pose.y - p.y), abs(math.degrees(math.remainder(e.pose.psi - p.psi, math.tau)))))
    pos, head = np.array(errors).T
    assert np.sqrt(np.mean(pos**2)) < 0.03
    assert np.sqrt(np.mean(head**2)) < 0.2


def test_world_from_a_log_covers_its_reference_path_in_free_space(shared_data):
    from rotornav.io.logs import open_log

    log = open_log(shared_data / "slam" / "intel-corrected.log.gz")
    scans, poses = [r.scan for r in log], [r.reference for r in log]
    world = world_from_log(scans, poses, ROTOR, name="intel")
    # The reference path runs through free space: measured 100 % of its poses more than 10 cm
    # from any wall (the robot never touched one); 98 % leaves room for cells a passer-by hit.
    px, py = np.array([p.x for p in poses]), np.array([p.y for p in poses])
    assert np.mean(world.nearest_distance(px, py) > 0.10) >= 0.98
    # Start and goal on the path, free for the rotor, far apart (the lab is 29 m across).
    assert world.disc_free(world.start.x, world.start.y, ROTOR) and world.disc_free(*world.goal, ROTOR)
    assert math.hypot(world.goal[0] - world.start.x, world.goal[1] - world.start.y) > 10.0
    # The walls are where the scans end: scans cast in the world at their poses meet a wall
    # a little before their own ranges (the near edge of the band of cells hit often enough:
    # measured median 3.2 cm short at 3 cm cells, 6.5 cm at 5 cm), most within 15 cm.
    offsets = []
    for scan, pose in list(zip(scans, poses))[::200]:
        cast = world.cast(pose.x, pose.y, pose.psi + scan.angles, 80.0)
        ok = scan.valid & np.isfinite(cast)
        offsets.append(cast[ok] - scan.ranges[ok])
    offsets = np.concatenate(offsets)
    assert -0.05 < np.median(offsets) < 0.0
    assert np.mean(np.abs(offsets) < 0.15) > 0.8


def test_world_from_a_log_refuses_a_log_without_poses():
    with pytest.raises(ValueError, match="one reference pose per scan"):
        world_from_log([], [], ROTOR)


def test_a_narrow_door_is_taken_rather_than_a_long_way_round():
    # Known: one wall, 24 m long, with a 0.8 m door in it; the rest unknown (free to A*). With
    # the margin the door is shut and the way runs round the wall's end, 12 m off; the rotor
    # alone fits the door. planner.squeeze_ratio (0.7) takes the door when its way is shorter
    # than 0.7 times the way round: a straight 5 m here (the A* cells' stairs add a little).
    b = _Builder(np.random.default_rng(0), (0.15, 0.15))
    b.wall_with_doors(4.0, -10.0, 14.0, [(1.6, 2.4)], horizontal=False)
    world = b.world(Pose2(1.5, 2.0, 0.0), (6.5, 2.0), "wall")
    laser, grid = LaserRangeFinder(), OccupancyGrid()
    for x in (1.0, 2.0, 6.0, 7.0):
        for y in np.arange(-9.0, 13.5, 1.5):
            for psi in (0.0, math.pi):
                p = Pose2(x, float(y), psi)
                grid.integrate(laser.scan(world, p), p)

    def length(squeeze_ratio):
        planner = PathPlanner(PlannerSettings(squeeze_ratio=squeeze_ratio), ROTOR + MARGIN, rotor_radius_m=ROTOR)
        path = planner.step(grid, world.start, world.goal).waypoints
        return float(np.hypot(*np.diff(path, axis=0).T).sum())

    assert length(0.7) < 5.6
    assert length(0.0) > 20.0


def test_a_map_files_default_endpoints_leave_the_planner_its_margin(tmp_path):
    # The default office written as a map file and read back with default endpoints: both
    # free for the rotor with the planner's margins (8 cm safety + 5 cm inflation), far apart
    # (the office is 45 m long), and connected for that disc.
    from rotornav.config import planner_margin_m
    from rotornav.world import connected, world_from_spec

    settings = Settings()
    margin = planner_margin_m(settings)
    path = write_world_map(generate("office", 0), tmp_path / "office.yaml")
    world = world_from_spec(str(path), radius_m=ROTOR, margin_m=margin)
    start, goal = (world.start.x, world.start.y), world.goal
    assert world.disc_free(*start, ROTOR + margin) and world.disc_free(*goal, ROTOR + margin)
    assert math.hypot(goal[0] - start[0], goal[1] - start[1]) > 20.0
    assert connected(world, start, goal, ROTOR + margin)
