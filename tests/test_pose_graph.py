"""The pose graph (GTSAM iSAM2) against hand-worked optima, its robust kernel against a planted
wrong closure, and its g2o file against GTSAM's own reader."""

import math

import numpy as np
import pytest

gtsam = pytest.importorskip("gtsam", reason="gtsam (a dependency of rotornav) is not installed")

from rotornav.geometry import Pose2  # noqa: E402
from rotornav.slam.pose_graph import IllPosedGraph, PoseGraph, Relation  # noqa: E402


def test_two_measurements_of_one_step_meet_at_their_weighted_mean():
    # Node 1 measured 1.0 m ahead with sigma 1 cm and 1.2 m with sigma 2 cm: the least-squares
    # optimum is the inverse-variance mean, (1.0/1e-4 + 1.2/4e-4) / (1/1e-4 + 1/4e-4) = 1.04 m.
    graph = PoseGraph()
    graph.add_node(Pose2(0, 0, 0))
    graph.add_node(Pose2(0.5, 0.3, 0.1))  # a poor guess: the optimiser, not the guess, decides
    graph.add_relation(Relation(0, 1, Pose2(1.0, 0, 0), (0.01, 0.01, 0.01), "scan"))
    graph.add_relation(Relation(0, 1, Pose2(1.2, 0, 0), (0.02, 0.02, 0.01), "scan"))
    graph.optimise(extra_iterations=2)
    p = graph.pose(1)
    assert p.x == pytest.approx(1.04, abs=1e-6)  # iSAM2 converges to the linear optimum
    assert abs(p.y) < 1e-4 and abs(p.psi) < 1e-4  # iSAM2 relinearises only above its threshold (0.01)
    assert graph.pose(0).x == pytest.approx(0.0, abs=1e-6)  # the first node is the anchor


def _square_chain(n_side: int, heading_bias_rad: float) -> tuple[PoseGraph, list[Pose2]]:
    """Nodes around a 4 m square, 1 m apart, each relation's turn off by ``heading_bias_rad``
    (a drifting chain); returns the graph (with the chain's relations) and the true poses."""
    truth = []
    for side in range(4):
        for i in range(n_side):
            psi = side * math.pi / 2
            corner = [(0, 0), (4, 0), (4, 4), (0, 4)][side]
            truth.append(Pose2(corner[0] + i * 4 / n_side * math.cos(psi), corner[1] + i * 4 / n_side * math.sin(psi), psi))
    graph = PoseGraph(robust_k=3.0)
    guess = truth[0]
    graph.add_node(guess)
    for k in range(1, len(truth)):
        step = truth[k - 1].between(truth[k])
        step = Pose2(step.x, step.y, step.psi + heading_bias_rad)
        guess = guess.compose(step)
        graph.add_node(guess)
        graph.add_relation(Relation(k - 1, k, step, (0.01, 0.01, math.radians(0.5)), "scan"))
    graph.optimise()
    return graph, truth


def _worst_error_m(poses: list[Pose2], truth: list[Pose2]) -> float:
    return max(math.hypot(p.x - t.x, p.y - t.y) for p, t in zip(poses, truth))


def test_a_true_closure_pulls_a_drifting_loop_home():
    graph, truth = _square_chain(8, math.radians(1.0))  # 1 deg a step: the loop ends far from its start
    drifted = _worst_error_m(graph.poses(), truth)
    assert drifted > 0.5
    last = len(truth) - 1
    graph.add_relation(Relation(0, last, truth[0].between(truth[last]), (0.02, 0.02, math.radians(0.5)), "closure", robust=True))
    graph.optimise(extra_iterations=5)
    # The bias is spread over the loop's 32 turns: what is left is far under the drift (a tenth).
    assert _worst_error_m(graph.poses(), truth) < 0.1 * drifted


def test_a_planted_wrong_closure_does_not_bend_the_map():
    graph, truth = _square_chain(8, 0.0)  # a precise chain
    last = len(truth) - 1
    wrong = truth[0].between(truth[last]).compose(Pose2(3.0, -2.0, math.radians(40)))  # an alias 3.6 m off
    plain, robust = PoseGraph(), graph
    for k, g in enumerate(robust.guesses):
        plain.add_node(g)
    for r in robust.relations:
        plain.add_relation(r)
    for g, is_robust in ((plain, False), (robust, True)):
        g.add_relation(Relation(0, last, wrong, (0.05, 0.05, math.radians(1.0)), "closure", robust=is_robust))
        g.optimise(extra_iterations=5)
    # Without the kernel the wrong closure drags the loop its whole 3.6 m; with it, the Huber
    # kernel caps the closure's pull at robust_k sigmas, and the chain gives way by under a
    # third of that (measured 0.96 m). A kernel softens a wrong closure; only the verification
    # (GlobalSlam's fit, gate and agreement) keeps one out.
    bent_plain, bent_robust = _worst_error_m(plain.poses(), truth), _worst_error_m(robust.poses(), truth)
    assert bent_plain > 3.0
    assert bent_robust < bent_plain / 3


def test_g2o_file_reads_back_with_gtsam(tmp_path):
    graph, truth = _square_chain(5, math.radians(0.5))
    graph.add_relation(Relation(0, 19, truth[0].between(truth[19]), (0.02, 0.02, 0.01), "closure", robust=True))
    graph.optimise(extra_iterations=3)
    path = graph.write_g2o(tmp_path / "graph.g2o")
    read_graph, values = gtsam.readG2o(str(path), False)
    assert values.size() == len(graph) == 20
    assert read_graph.size() == len(graph.relations) == 20  # 19 steps and the closure (no prior written)
    for k, p in enumerate(graph.poses()):
        q = values.atPose2(k)
        assert (q.x(), q.y(), q.theta()) == pytest.approx((p.x, p.y, p.psi), abs=1e-7)  # nine significant digits
    # Each edge's measurement and information as added: the closure's 1/sigma^2 on the diagonal.
    closure = read_graph.at(read_graph.size() - 1)
    m = closure.measured()
    expected = truth[0].between(truth[19])
    assert (m.x(), m.y(), m.theta()) == pytest.approx((expected.x, expected.y, expected.psi), abs=1e-6)
    info = np.linalg.inv(closure.noiseModel().covariance())
    assert np.diag(info) == pytest.approx([1 / 0.02**2, 1 / 0.02**2, 1 / 0.01**2], rel=1e-4)


def test_bad_relations_are_refused():
    graph = PoseGraph()
    graph.add_node(Pose2())
    graph.add_node(Pose2(1, 0, 0))
    with pytest.raises(ValueError, match="two existing nodes"):
        graph.add_relation(Relation(0, 2, Pose2(), (0.1, 0.1, 0.1), "scan"))
    with pytest.raises(ValueError, match="sigmas must be positive"):
        graph.add_relation(Relation(0, 1, Pose2(), (0.1, 0.0, 0.1), "scan"))
    with pytest.raises(ValueError, match="unknown robust kernel"):
        PoseGraph(kernel="tukey-ish")


def test_an_ill_posed_graph_fails_clearly_and_keeps_its_last_good_estimate():
    """A relation of 1e300 m cannot be linearised: GTSAM reports an indeterminate system. The
    graph names the node, keeps the estimate it had (the chain's poses to 1e-9 m: nothing was
    applied) and takes no more updates."""
    graph, truth = _square_chain(5, 0.0)
    graph.optimise()
    before = graph.poses()
    k = graph.add_node(Pose2(0, 0, 0))
    graph.add_relation(Relation(k - 1, k, Pose2(1e300, 0, 0), (0.1, 0.1, 0.1), "scan"))
    with pytest.raises(IllPosedGraph, match=f"ill-posed near node {k - 1}.*last good estimate of {k} nodes"):
        graph.optimise()
    assert graph.good_nodes == k
    after = graph.poses()
    assert len(after) == k + 1  # the new node at its guess; the good ones as they were
    assert max(math.hypot(a.x - b.x, a.y - b.y) for a, b in zip(before, after)) < 1e-9
    with pytest.raises(IllPosedGraph):
        graph.optimise()
