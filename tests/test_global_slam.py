"""Global SLAM (submaps, loop closures, the pose graph) against the simulator's truth, on a
figure-eight of corridors built here, and on a shared log."""

import dataclasses
import json
import math

import numpy as np
import pytest

pytest.importorskip("gtsam", reason="gtsam (a dependency of rotornav) is not installed")

from rotornav import LaserRangeFinder, Pose2  # noqa: E402
from rotornav.config import LaserSettings, SlamSettings  # noqa: E402
from rotornav.slam.global_slam import GlobalSlam  # noqa: E402
from rotornav.world.world import World  # noqa: E402

LASER = LaserRangeFinder(LaserSettings(range_max_m=12.0))  # 12 m: a corridor's far end is often out of reach


def figure_eight() -> World:
    """A 30 x 14 m floor with two 10 x 8 m blocks: corridors 3 to 4 m wide round both, posts
    along their walls so that a corridor is not the same everywhere (seeded: always the same)."""
    rng = np.random.default_rng(0)
    segments = []

    def box(x0, y0, x1, y1):
        segments.extend([(x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)])

    box(0, 0, 30, 14), box(3, 3, 13, 11), box(17, 3, 27, 11)
    for _ in range(40):
        x, y = rng.uniform(0.3, 29.7), rng.choice([0.35, 2.65, 11.35, 13.65])
        if 3 < x < 27 or y in (0.35, 13.65):
            box(x - 0.15, y - 0.15, x + 0.15, y + 0.15)
    return World.from_segments(segments)


def figure_eight_route(step_m: float = 0.2) -> list[Pose2]:
    """Round the left block, up the middle, round the right block, up the middle again and home
    (110 m; on the spot turns in steps of at most 10 deg)."""
    corners = [(1.5, 1.5), (15, 1.5), (15, 12.5), (28.5, 12.5), (28.5, 1.5), (15, 1.5), (15, 12.5), (1.5, 12.5), (1.5, 1.5)]
    poses: list[Pose2] = []
    for (x0, y0), (x1, y1) in zip(corners, corners[1:]):
        n, psi = max(1, round(math.hypot(x1 - x0, y1 - y0) / step_m)), math.atan2(y1 - y0, x1 - x0)
        if poses:
            turn = math.remainder(psi - poses[-1].psi, math.tau)
            m = math.ceil(abs(turn) / math.radians(10))
            poses += [Pose2(x0, y0, poses[-1].psi + turn * i / m) for i in range(1, m)]
        poses += [Pose2(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n, psi) for i in range(n)]
    return poses


def fly(settings: SlamSettings, blackout: range = range(0)) -> tuple[GlobalSlam, np.ndarray]:
    """The figure-eight with an odometry-like guess (the true step, 10 % and 1 deg off, from the
    last estimate); the laser sees nothing during ``blackout`` (scan indices). Returns the SLAM
    and each scan's position error (m) at its optimised pose."""
    world, poses, rng = figure_eight(), figure_eight_route(), np.random.default_rng(0)
    slam = GlobalSlam(settings)
    for k, p in enumerate(poses):
        scan = LASER.scan(world, p, rng, stamp=0.1 * k)
        if k in blackout:
            scan = dataclasses.replace(scan, ranges=np.full_like(scan.ranges, np.inf))
        guess = p
        if k > 0:
            step, last = poses[k - 1].between(p), slam.local.estimates[-1].pose
            noise = (1 + 0.1 * rng.standard_normal(), 0.02 * rng.standard_normal(), math.radians(rng.standard_normal()))
            guess = last.compose(Pose2(step.x * noise[0], step.y + noise[1], step.psi + noise[2]))
        slam.add(scan, guess)
    estimates = [e.pose for e in slam.estimates()]
    return slam, np.array([math.hypot(e.x - p.x, e.y - p.y) for e, p in zip(estimates, poses)])


def graph_settings(**graph) -> SlamSettings:
    s = SlamSettings(restart_after=1)
    return s.model_copy(update={"graph": s.graph.model_copy(update={"submap_scans": 40, **graph})})


def _distance(a: Pose2, b: Pose2) -> float:
    return math.hypot(a.x - b.x, a.y - b.y)


def rms(v: np.ndarray) -> float:
    return float(np.sqrt(np.mean(v**2)))


@pytest.fixture(scope="module")
def lost_and_found():
    """The figure-eight with a 10 m blackout on the right loop (scans 250 to 299): the guess
    drifts, the first scan after it does not match, a new submap starts; with and without closures."""
    blackout = range(250, 300)
    return fly(graph_settings(), blackout), fly(graph_settings(closure_every=0, reconnect_scans=0), blackout)


def test_closures_join_the_submap_a_lost_pose_began(lost_and_found):
    (closed, err), (open_, err_open) = lost_and_found
    assert sum(r.kind == "motion" for r in closed.graph.relations) == 1  # one restart, joined by its motion guess
    # Without closures the rest of the flight stays where the lost guess put it: over half a metre
    # off at the end (measured 1.5 m). With them the map is one again: the last 50 scans (home, in
    # the first submap) within 4 cm RMS (measured 2.8; the laser's 1.5 % noise at 1 to 12 m leaves
    # about 2), the whole flight within 6 cm (4.4, the blackout's dead reckoning included).
    assert rms(err_open[-50:]) > 0.5
    assert rms(err[-50:]) < 0.04
    assert rms(err) < 0.06
    summary = closed.closures.summary()
    assert summary["accepted"] >= 10 and summary["tried"] == summary["accepted"] + summary["rejected"]


def test_a_wrong_closure_is_refused_and_never_applied(lost_and_found):
    (slam, _), _ = lost_and_found
    relations, poses = len(slam.graph.relations), slam.poses()
    # Plant a scan taken 6 m along the bottom corridor as though the last node (home) took it,
    # and search it in the home submap with a gate wide enough to let anything through: the fit
    # and the agreement checks must refuse it.
    k = len(slam.graph) - 1
    home = figure_eight_route()[-1]
    elsewhere = LASER.scan(figure_eight(), Pose2(home.x + 6.0, home.y, home.psi), np.random.default_rng(1))
    near = min(range(len(slam.submaps) - 2), key=lambda i: _distance(slam.submaps[i].in_graph(slam.graph), slam.graph.pose(k)))
    planted = slam._search(elsewhere, k, near, slam._closure_settings, gate_m=10.0)
    assert slam._decide([planted]) == 0
    assert planted.verdict in ("fit", "gate", "alone")
    assert len(slam.graph.relations) == relations  # nothing was added ...
    assert slam.poses() == poses  # ... and nothing moved


def test_the_matched_map_stays_a_submap_however_long_the_flight(lost_and_found):
    # A scan's cost follows the map it is matched against: the active submap holds at most its
    # own scans and the overlap, not the building (the whole map of 650 scans holds many times more).
    (slam, _), _ = lost_and_found
    g = slam.settings.graph
    per_scan = [int(s.valid.sum()) for s in slam._scans]
    active_hits = int(slam.local.grid.counts()[0].sum())
    whole_hits = int(slam.whole_map().counts()[0].sum())
    assert active_hits <= g.submap_scans * max(per_scan) * 3  # joined hits: up to 3 a return
    assert whole_hits > 5 * active_hits
    assert all(sub.matcher is not None and sub.matcher._field_whole for sub in slam.submaps[:-1] if sub.nodes)


def _wall_share(grid, world: World, to_world: Pose2, within_m: float) -> float:
    """Share of the grid's hit cells (threshold met) whose centres, moved by ``to_world``, lie
    within ``within_m`` of a true wall segment."""
    counts, x0, y0 = grid.counts()
    rows, cols = np.nonzero(counts >= grid.hit_threshold)
    local = np.column_stack((x0 + (cols + 0.5) * grid.cell_m, y0 + (rows + 0.5) * grid.cell_m))
    c, s = math.cos(to_world.psi), math.sin(to_world.psi)
    pts = local @ np.array([[c, s], [-s, c]]) + (to_world.x, to_world.y)
    a, b = world.segments[:, :2], world.segments[:, 2:]
    ab = b - a
    t = np.clip(((pts[:, None, :] - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0, 1)
    d = np.linalg.norm(pts[:, None, :] - (a + t[..., None] * ab), axis=-1).min(axis=1)
    return float(np.mean(d <= within_m))


def _fit_to_truth(slam: GlobalSlam, poses: list[Pose2]) -> Pose2:
    """The rigid move that best puts the nodes at ``poses`` on their true poses (least squares)."""
    from rotornav.evaluation import rigid_alignment

    truth = figure_eight_route()
    ref = np.array([(truth[i].x, truth[i].y) for i, n in enumerate(slam._node_of) if n is not None])
    r, t = rigid_alignment(np.array([(p.x, p.y) for p in poses]), ref)
    return Pose2(float(t[0]), float(t[1]), math.atan2(r[1, 0], r[0, 0]))


def test_the_planning_map_is_the_closed_map_in_the_frame_the_vehicle_flies_by(lost_and_found):
    """``grid`` is what a mission plans on: the whole map drawn at the optimised poses, moved
    so that the last node sits at its local pose. Laid on the truth by its nodes' best rigid
    fit, its walls lie on the true walls; the map drawn at the local poses (the chain without
    its graph) does not, however it is laid: the blackout's lost guess shifted half of it."""
    (slam, _), _ = lost_and_found
    last, grid = len(slam.graph) - 1, slam.grid
    assert slam.map_moves > 0 and slam._map_nodes == len(slam.graph)  # closures moved it; every node is drawn
    to_local = slam._node_local[last].compose(slam.poses()[last].inverse())
    closed = _wall_share(grid, world := figure_eight(), _fit_to_truth(slam, [to_local.compose(p) for p in slam.poses()]), 0.2)
    chained = GlobalSlam(slam.settings).local.grid
    for scan, pose in zip(slam._scans, slam._node_local):
        chained.integrate(scan, pose)
    apart = _wall_share(chained, world, _fit_to_truth(slam, slam._node_local), 0.2)
    # Measured: 0.985 of the closed map's wall cells within 20 cm of a true wall (as the graph's
    # own whole map), 0.52 of the chain's; the cell is 2 cm, the laser's noise 1.5 % of 1 to 12 m.
    assert closed > 0.97
    assert apart < 0.7


def test_restarts_and_closures_in_the_replay_summary(shared_data):
    from rotornav.config import load_settings
    from rotornav.evaluation import evaluate
    from rotornav.io.logs import open_log
    from rotornav.replay import replay

    log = open_log(shared_data / "slam" / "mit-csail-corrected.log.gz")
    settings = load_settings(None, "recorded-log")
    settings = settings.model_copy(update={"slam": settings.slam.model_copy(
        update={"graph": settings.slam.graph.model_copy(update={"submap_scans": 30})})})
    result = replay(log, settings)
    summary = result.summary()
    ate = evaluate([e.pose for e in result.estimates], result.references)["ate_m"]["rms"]
    assert summary["scans"] == 406 and summary["matched"] >= 400
    assert summary["closures"]["accepted"] >= 10
    # One map: every node joined to the one before it. ATE measured 0.172 m (the paper's single
    # map: 0.13, which closes this loop by itself; the target, 0.15, is not met yet).
    assert len(result.slam.graph.relations) >= len(result.slam.graph) - 1
    assert ate < 0.25


def test_rotornav_slam_writes_one_map_with_free_space_and_the_graph(tmp_path):
    from typer.testing import CliRunner

    from rotornav.cli import app
    from rotornav.io.carmen import write_carmen
    from rotornav.io.laser_log import LogRecord
    from rotornav.io.map_server import read_image

    gtsam = pytest.importorskip("gtsam")
    world, rng = figure_eight(), np.random.default_rng(0)
    poses = figure_eight_route(0.4)  # 0.4 m apart: half the scans, the same closures to find
    write_carmen(tmp_path / "eight.log", [LogRecord(LASER.scan(world, p, rng, stamp=0.1 * k), p) for k, p in enumerate(poses)])
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["slam", str(tmp_path / "eight.log"), "--preset", "defaults", "--submaps", "40", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "one map; closures tried" in result.output
    graph, values = gtsam.readG2o(str(out / "graph.g2o"), False)
    assert values.size() == len(poses)  # every scan matched and became a node
    assert graph.size() >= len(poses) - 1  # the chain, and the closures
    pixels = np.rint(read_image(out / "map.pgm") * 255).astype(int)
    counts = {v: int((pixels == v).sum()) for v in (0, 205, 254)}
    # Trinary: walls (0), free (254) where beams crossed, unknown (205) behind the walls. The
    # corridors' floor is about 200 m^2 of the 420 (2 cm pixels: 2500 a square metre).
    assert counts[0] > 0 and counts[254] > 100 * 2500 and counts[205] > 0
    assert sum(counts.values()) == pixels.size
    summary = json.loads((out / "summary.json").read_text())
    assert summary["submaps"] > 10 and summary["closures"]["accepted"] >= 10


def test_rotornav_slam_on_an_ill_posed_graph_fails_clearly_and_keeps_the_last_good_trajectory(tmp_path, monkeypatch):
    """A relation GTSAM cannot linearise (1e300 m, planted at the 21st node) makes the graph
    ill-posed: the command says so in one line naming the node, exits 2, and the trajectory
    it writes is the 20 scans optimised before, each as the truth within 5 cm (no drift yet)."""
    from typer.testing import CliRunner

    from rotornav.cli import app
    from rotornav.io.carmen import write_carmen
    from rotornav.io.laser_log import LogRecord
    from rotornav.io.tum import read_tum
    from rotornav.slam.pose_graph import Relation

    world, rng = figure_eight(), np.random.default_rng(0)
    poses = figure_eight_route(0.4)[:40]
    write_carmen(tmp_path / "eight.log", [LogRecord(LASER.scan(world, p, rng, stamp=0.1 * k), p) for k, p in enumerate(poses)])
    add_node = GlobalSlam._add_node

    def planted(self, scan, estimate, first):
        add_node(self, scan, estimate, first)
        if len(self.graph) == 21:
            self.graph.add_relation(Relation(19, 20, Pose2(1e300, 0, 0), (0.1, 0.1, 0.1), "scan"))

    monkeypatch.setattr(GlobalSlam, "_add_node", planted)
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["slam", str(tmp_path / "eight.log"), "--preset", "defaults", "--submaps", "10", "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert "scan 20: the pose graph is ill-posed near node 19" in result.output and "Traceback" not in result.output
    kept_in = tmp_path / "out.incomplete"  # a failed run's outputs, kept and marked as such
    assert not out.exists() and f"kept      what was written before the failure in {kept_in}/" in result.output
    stamps, kept = read_tum(kept_in / "trajectory.tum")
    assert len(kept) == 20
    assert max(_distance(k, p) for k, p in zip(kept, poses)) < 0.05
    assert "ill-posed" in json.loads((kept_in / "summary.json").read_text())["failed"]
