"""Trajectory evaluation: analytic cases, and equality with evo (extra `eval`)."""

import math

import numpy as np
import pytest

from rotornav import Pose2
from rotornav.evaluation import absolute_trajectory_error, evaluate, relative_pose_error


def random_walk(n, seed):
    rng = np.random.default_rng(seed)
    p, out = Pose2(), []
    for _ in range(n):
        p = p.compose(Pose2(rng.uniform(0, 0.5), rng.uniform(-0.1, 0.1), rng.uniform(-0.3, 0.3)))
        out.append(p)
    return out


def test_rigidly_moved_copy_has_zero_ate_and_rpe():
    ref = random_walk(200, 1)
    moved = [Pose2(5, -3, 1.1).compose(p) for p in ref]
    ev = evaluate(moved, ref)
    assert ev["ate_m"]["max"] < 1e-9
    assert ev["rpe"]["translation_m"]["max"] < 1e-9 and ev["rpe"]["rotation_deg"]["max"] < 1e-9
    assert ev["ate_m"]["alignment"]["rotation_deg"] == pytest.approx(-math.degrees(1.1), abs=1e-6)


def test_constant_relative_error_is_measured_exactly():
    ref = random_walk(50, 2)
    # Each step 1 cm longer along the body x axis and 0.1 deg more turned.
    est, p = [ref[0]], ref[0]
    for a, b in zip(ref, ref[1:]):
        p = p.compose(a.between(b).compose(Pose2(0.01, 0.0, math.radians(0.1))))
        est.append(p)
    rpe = relative_pose_error(est, ref)
    assert rpe["translation_m"]["median"] == pytest.approx(0.01, abs=1e-9)
    assert rpe["rotation_deg"]["median"] == pytest.approx(0.1, abs=1e-9)


def to_evo(poses, stamps):
    from evo.core.trajectory import PoseTrajectory3D

    xyz = np.array([[p.x, p.y, 0.0] for p in poses])
    wxyz = np.array([[math.cos(p.psi / 2), 0.0, 0.0, math.sin(p.psi / 2)] for p in poses])
    return PoseTrajectory3D(positions_xyz=xyz, orientations_quat_wxyz=wxyz, timestamps=np.asarray(stamps, float))


@pytest.mark.parametrize("seed", range(5))
def test_equals_evo(seed):
    pytest.importorskip("evo", reason="the 'eval' extra (evo) is not installed")
    from evo.core import metrics

    ref = random_walk(300, seed)
    rng = np.random.default_rng(100 + seed)
    est = [Pose2(2, 1, 0.4).compose(Pose2(p.x + rng.normal(0, 0.05), p.y + rng.normal(0, 0.05), p.psi + rng.normal(0, 0.02))) for p in ref]
    stamps = np.arange(len(ref), dtype=float)
    ours = evaluate(est, ref)
    r, e = to_evo(ref, stamps), to_evo(est, stamps)
    e.align(r, correct_scale=False)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((r, e))
    s = ape.get_all_statistics()
    for key, theirs in (("rms", "rmse"), ("mean", "mean"), ("median", "median"), ("max", "max")):
        assert ours["ate_m"][key] == pytest.approx(s[theirs], abs=1e-6)
    r, e = to_evo(ref, stamps), to_evo(est, stamps)
    for relation, part in ((metrics.PoseRelation.translation_part, "translation_m"), (metrics.PoseRelation.rotation_angle_deg, "rotation_deg")):
        rpe = metrics.RPE(relation, delta=1, delta_unit=metrics.Unit.frames, all_pairs=False)
        rpe.process_data((r, e))
        s = rpe.get_all_statistics()
        for key, theirs in (("rms", "rmse"), ("mean", "mean"), ("median", "median"), ("max", "max")):
            assert ours["rpe"][part][key] == pytest.approx(s[theirs], abs=1e-6)


def test_length_mismatch_is_refused():
    with pytest.raises(ValueError, match="3 estimated poses for 2 reference poses"):
        relative_pose_error(random_walk(3, 0), random_walk(2, 0))
    with pytest.raises(ValueError, match="same shape|one shape"):
        absolute_trajectory_error(random_walk(3, 0), random_walk(2, 0))
