"""The mission end to end: small worlds flown by the whole system, against the simulator's truth."""

import math

import numpy as np
import pytest

from rotornav.config import Settings
from rotornav.control.reference import REGIMES
from rotornav.geometry import Pose2
from rotornav.mission import OUTCOMES, TIMING_FIELDS, Mission, default_parts, fly_mission
from rotornav.planning.field import FieldPath
from rotornav.planning.planner import Plan
from rotornav.viz.mission_plot import _chosen
from rotornav.world import World, generate


def _box(x0, y0, x1, y1):
    return [(x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)]


def two_rooms() -> World:
    """Two 4 x 4 m rooms joined by a 1.2 m door; start in one, goal in the other (about 6 m)."""
    walls = _box(0, 0, 8, 4) + [(4, 0, 4, 1.4), (4, 2.6, 4, 4)]
    return World(np.array(walls, dtype=float), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), "two-rooms")


@pytest.fixture(scope="module")
def flight():
    return fly_mission(two_rooms(), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), Settings(), seed=0)


def test_small_world_is_reached_without_collision(flight):
    s = flight.summary()
    assert s["outcome"] == "reached", s["reason"]
    assert s["min_wall_clearance_m"] > 0.0  # the rotor disc never touched a wall
    # SLAM against the simulator's truth, the targets: RMS 2 cm, max 10 cm, 0.5 deg.
    assert s["slam_position_rms_m"] <= 0.02 and s["slam_position_max_m"] <= 0.10, s
    assert s["slam_heading_rms_deg"] <= 0.5
    # Through the door and no great detour: at most 1.3 x the optimal length for the disc.
    assert s["length_ratio"] <= 1.3
    assert set(s["time_share"]) == {"slam", "planning", "control", "sim"}
    assert sum(s["time_share"].values()) == pytest.approx(1.0)
    # The telemetry ends at the goal (within the planner's tolerance of 0.3 m).
    T = flight.telemetry
    assert math.hypot(T["x"][-1] - 7.0, T["y"][-1] - 3.0) <= 0.35
    assert set(T["regime"]) <= set(REGIMES)
    assert np.allclose(np.diff(T["t"]), 0.1)


def test_alpha_beta_filter_flies_the_small_world_too():
    """The filter before the Kalman one (mission.position_filter alpha-beta) stays a working
    choice: the same targets as the default's."""
    s = fly_mission(two_rooms(), Pose2(1.0, 1.0, 0.0), (7.0, 3.0),
                    Settings.model_validate({"mission": {"position_filter": "alpha-beta"}}), seed=0).summary()
    assert s["outcome"] == "reached", s["reason"]
    assert s["slam_position_rms_m"] <= 0.02 and s["slam_position_max_m"] <= 0.10, s


class StraightLine:
    """A user's own planner, the simplest there is: the line to the goal at 0.5 m/s, as states
    ``dt_s`` apart (the mission reads them at planner.dt_s), the map not looked at. It
    records the poses it was asked from."""

    def __init__(self, dt_s: float) -> None:
        self.dt_s = dt_s
        self.asked: list[Pose2] = []

    def step(self, grid, pose, goal, speed_mps):
        self.asked.append(pose)
        d = math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        if d <= 0.3:
            return Plan("reached", "within 0.3 m of the goal", np.zeros((0, 2)), None, None, False)
        n = max(2, int(math.ceil(d / (0.5 * self.dt_s))) + 1)
        f = np.linspace(0.0, 1.0, n)
        psi = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
        states = np.column_stack((pose.x + f * (goal[0] - pose.x), pose.y + f * (goal[1] - pose.y),
                                  np.full(n, psi), np.full(n, 0.5)))
        return Plan("flying", "", np.array([[pose.x, pose.y], goal]), goal, FieldPath(states, True), not self.asked[:-1])


def test_a_mission_flies_with_a_users_own_planner():
    """Mission takes its parts: with the default SLAM, controller, estimator and simulator and
    the planner above, a 6 m open room is crossed to the goal. Checked against the truth: the
    vehicle ends within the planner's 0.3 m (plus 5 cm of the last step's motion) of the goal,
    never touches a wall, and the SLAM holds the targets of the mission tests (RMS 2 cm); the
    planner was asked once a second (its rate) or more, and the flight took the 12 s its
    0.5 m/s make of 6 m less the 0.3 m tolerance (within 2 s: the start and the stop)."""
    settings = Settings()
    world = World(np.array(_box(0, 0, 8, 5), dtype=float), name="room")
    start, goal = Pose2(1.0, 2.5, 0.0), (7.0, 2.5)
    parts = default_parts(world, start, settings, np.random.default_rng(0))
    parts.planner = planner = StraightLine(settings.planner.dt_s)
    result = Mission(parts, world, start, goal, settings).run()
    s = result.summary()
    assert s["outcome"] == "reached", s["reason"]
    assert s["min_wall_clearance_m"] > 0.5 and s["slam_position_rms_m"] <= 0.02, s
    assert math.hypot(result.telemetry["x"][-1] - goal[0], result.telemetry["y"][-1] - goal[1]) <= 0.35
    assert len(planner.asked) >= s["flight_time_s"] * settings.mission.planner_rate_hz - 1
    assert s["replans"] == 1  # the plans the planner said it made anew: its first
    assert abs(s["flight_time_s"] - 5.7 / 0.5) <= 2.0


def test_flight_figure_shows_the_middle_of_the_flight(flight):
    first, middle, last = _chosen(flight.snapshots)
    assert first.time_s == 0.0 and last.time_s == flight.telemetry["t"][-1]
    # The middle picture is neither end: within a sixth of the flight of its half time
    # (snapshots come every 2 s of a flight of about 10 s).
    assert abs(middle.time_s - last.time_s / 2) <= last.time_s / 6


def test_same_seed_same_flight(flight):
    again = fly_mission(two_rooms(), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), Settings(), seed=0)
    for name, values in flight.telemetry.items():
        assert np.array_equal(values, again.telemetry[name]), name
    a, b = flight.summary(), again.summary()
    for key in TIMING_FIELDS:
        a.pop(key), b.pop(key)
    assert a == b
    other = fly_mission(two_rooms(), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), Settings(), seed=1)
    assert not np.array_equal(other.telemetry["x"], flight.telemetry["x"])


def test_dead_end_forces_a_replan():
    # The U-shaped trap between start and goal: walls seen on the way cross the first A* path
    # (planned with the unknown cells free) and force new ones; the goal is still reached.
    # No scans before take-off: their 20 extra hits per cell would draw the trap's far walls
    # as obstacles (planner.obstacle_hits) before the first plan, which then avoids it.
    world = generate("dead-end", 0)
    settings = Settings()
    settings.mission.preflight_scans = 0
    r = fly_mission(world, world.start, world.goal, settings, seed=0)
    s = r.summary()
    assert s["outcome"] == "reached", s["reason"]
    assert s["replans_blocked"] >= 1 and s["replans"] >= 2
    assert s["min_wall_clearance_m"] > 0.0


def test_slam_failure_makes_it_hover_and_recover():
    # Every beam drops out for 1.5 s mid-flight: no match, slow to hover, rescan, resume.
    settings = Settings()
    settings.mission.blackout_start_s, settings.mission.blackout_s = 3.0, 1.5
    r = fly_mission(two_rooms(), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), settings, seed=0)
    T = r.telemetry
    assert r.outcome == "reached", r.reason
    lost = (T["t"] > 3.05) & (T["t"] < 4.45)
    assert np.all(T["slam_matched"][lost] <= 0) and np.any(T["slam_matched"][lost] == 0)  # nothing matches
    regimes = list(T["regime"][(T["t"] > 3.0) & (T["t"] < 7.0)])
    assert "to-hover" in regimes and "hover" in regimes
    assert regimes.index("hover") > regimes.index("to-hover")
    after = T["regime"][T["t"] > 4.5 + settings.mission.recover_matches / settings.mission.slam_rate_hz + 0.5]
    assert {"flight", "resume"} & set(after)  # it flew on
    assert r.hovers >= 1


def test_slam_that_never_recovers_is_lost():
    settings = Settings()
    settings.mission.blackout_start_s, settings.mission.blackout_s, settings.mission.lost_after_s = 2.0, 30.0, 3.0
    r = fly_mission(two_rooms(), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), settings, seed=0)
    assert r.outcome == "lost" and "has not matched a scan for 3 s" in r.reason
    assert r.flight_time_s == pytest.approx(5.0, abs=0.3)


def test_unreachable_goal_says_how_much_was_seen():
    # The goal's room has no door.
    walls = _box(0, 0, 8, 4) + [(4, 0, 4, 4)]
    world = World(np.array(walls, dtype=float), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), "closed")
    r = fly_mission(world, world.start, world.goal, Settings(), seed=0)
    assert r.outcome == "unreachable" and "m^2 of the building seen" in r.reason


def test_a_gust_burst_ends_with_a_stated_outcome():
    settings = Settings()
    settings.mission.gust_burst_start_s, settings.mission.gust_burst_s, settings.mission.gust_burst_sigma_mps = 2.0, 2.0, 1.5
    r = fly_mission(two_rooms(), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), settings, seed=0)
    assert r.outcome in OUTCOMES and r.reason
    wind = np.abs(np.column_stack((r.telemetry["wind_x"], r.telemetry["wind_y"])))
    burst = (r.telemetry["t"] > 2.05) & (r.telemetry["t"] < 4.0)
    assert wind[burst].std() > 3 * wind[~burst].std()  # the burst is in the outputs


def _faulted(**faults):
    settings = Settings()
    for key, value in faults.items():
        setattr(settings.mission, key, value)
    return fly_mission(two_rooms(), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), settings, seed=0)


def test_a_laser_reading_garbage_is_ridden_out_and_never_mapped():
    """Random ranges for 1.5 s mid-flight: no garbage scan passes as a match (their fit is
    poor), the vehicle hovers and flies on, and the SLAM keeps its accuracy (within the mission
    tests' 3 cm against the truth: garbage drawn into the map would spoil every later match)."""
    r = _faulted(garbage_start_s=3.0, garbage_s=1.5)
    T = r.telemetry
    during = (T["t"] > 3.05) & (T["t"] < 4.45)
    assert r.outcome == "reached", r.reason
    assert np.all(T["slam_matched"][during] <= 0)
    assert r.summary()["slam_position_rms_m"] <= 0.03


def test_a_stuck_laser_is_told_by_its_repeats():
    """The laser repeats one scan for 1.5 s while the vehicle flies on. Matched, each repeat
    would pull the estimate back to where the scan was taken (the default office: 1.26 m RMS
    that way); a repeat to the bit is a stuck sensor, so none is matched, and the SLAM holds."""
    r = _faulted(stuck_start_s=3.0, stuck_s=1.5)
    T = r.telemetry
    during = (T["t"] > 3.25) & (T["t"] < 4.45)  # the first scan of the window is a real one
    assert r.outcome == "reached", r.reason
    assert np.all(T["slam_matched"][during] <= 0)
    assert r.summary()["slam_position_rms_m"] <= 0.03


def test_a_wind_step_and_long_garbage_end_with_stated_outcomes():
    """A steady 1.5 m/s wind from t = 2 s, across the way: the flight ends in a stated outcome
    (the wind is in the telemetry); garbage for 30 s: lost, saying since when."""
    r = _faulted(wind_step_start_s=2.0, wind_step_mps=1.5, wind_step_deg=90.0)
    assert r.outcome in OUTCOMES and r.reason
    after = r.telemetry["t"] > 2.05
    assert np.mean(r.telemetry["wind_y"][after]) == pytest.approx(1.5, abs=0.1)  # the step, gusts of 0.2 around it
    r = _faulted(garbage_start_s=2.0, garbage_s=30.0, lost_after_s=3.0)
    assert r.outcome == "lost" and "has not matched a scan for 3 s (since t = 1.8 s)" in r.reason  # the last match before it


def test_a_blackout_from_t_0_waits_for_the_first_scan_that_sees():
    """Blind from the start for 1.5 s (was an internal error about add_seed_scan): the blind
    scans seed nothing and match nothing, the first scan that sees seeds the map, and the
    flight goes on to the goal."""
    r = _faulted(blackout_start_s=0.0, blackout_s=1.5)
    T = r.telemetry
    assert r.outcome == "reached", r.reason
    assert np.all(T["slam_matched"][T["t"] < 1.45] <= 0) and np.any(T["slam_matched"][T["t"] > 1.6] == 1)
    assert r.summary()["slam_position_rms_m"] <= 0.03


def test_bad_rates_are_refused():
    settings = Settings()
    settings.mission.slam_rate_hz = 3.0
    with pytest.raises(ValueError, match="slam_rate_hz"):
        fly_mission(two_rooms(), Pose2(1.0, 1.0, 0.0), (7.0, 3.0), settings)


class PlansOnMovedMaps:
    """The default planner, recording how often the SLAM's map had been moved by a closure
    each time it was asked."""

    def __init__(self, inner, slam) -> None:
        self.inner, self.slam, self.moves_seen = inner, slam, []

    def step(self, grid, pose, goal, speed_mps):
        self.moves_seen.append(self.slam.map_moves)
        return self.inner.step(grid, pose, goal, speed_mps)


def test_global_slam_flies_a_mission_and_replans_on_each_moved_map():
    """Global SLAM onboard (submaps of 60 scans, 6 s at its 10 Hz): in maze 1 the way back past
    rooms seen earlier closes loops; after each closure moved the map, the planner is asked
    on it before the next scan. Against the truth: reached, SLAM RMS within 3 cm (measured
    1.23; the single map 1.48)."""
    world, settings = generate("maze", 1), Settings()
    settings.slam.graph.submap_scans = 60
    parts = default_parts(world, world.start, settings, np.random.default_rng(0))
    parts.planner = planner = PlansOnMovedMaps(parts.planner, parts.slam)
    s = Mission(parts, world, world.start, world.goal, settings).run().summary()
    assert s["outcome"] == "reached", s["reason"]
    assert s["slam_position_rms_m"] <= 0.03 and s["min_wall_clearance_m"] > 0.0
    moves = s["slam_graph"]["map_moves"]
    assert moves >= 1 and s["slam_graph"]["closures"]["accepted"] >= 2  # a closure joins with the one agreeing
    assert set(range(moves + 1)) <= set(planner.moves_seen)
