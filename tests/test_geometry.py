"""Pose2 against 3 x 3 homogeneous matrices, an independent representation of SE(2)."""

import math

import numpy as np
import pytest

from rotornav import Pose2, wrap_angle


def matrix(p: Pose2) -> np.ndarray:
    c, s = math.cos(p.psi), math.sin(p.psi)
    return np.array([[c, -s, p.x], [s, c, p.y], [0, 0, 1.0]])


def pose_of(m: np.ndarray) -> Pose2:
    return Pose2(m[0, 2], m[1, 2], math.atan2(m[1, 0], m[0, 0]))


def random_poses(n, seed=0):
    rng = np.random.default_rng(seed)
    return [Pose2(*rng.uniform(-50, 50, 2), rng.uniform(-10, 10)) for _ in range(n)]


def close(a: Pose2, b: Pose2, tol=1e-9):
    return abs(a.x - b.x) < tol and abs(a.y - b.y) < tol and abs(wrap_angle(a.psi - b.psi)) < tol


def test_compose_equals_matrix_product():
    poses = random_poses(400)
    for a, b in zip(poses[::2], poses[1::2]):
        assert close(a.compose(b), pose_of(matrix(a) @ matrix(b)))


def test_inverse_and_between():
    for a, b in zip(random_poses(200, 1), random_poses(200, 2)):
        assert close(a.inverse(), pose_of(np.linalg.inv(matrix(a))))
        assert close(a.compose(a.inverse()), Pose2())
        assert close(a.compose(a.between(b)), b)


def test_transform_points_round_trip_and_frames():
    # The body x axis of a pose heading north (psi = +90 deg) points along global +y.
    p = Pose2(1.0, 2.0, math.pi / 2)
    np.testing.assert_allclose(p.transform_points(np.array([[1.0, 0.0], [0.0, 1.0]])), [[1.0, 3.0], [0.0, 2.0]], atol=1e-12)
    rng = np.random.default_rng(3)
    pts = rng.uniform(-5, 5, (100, 2))
    for q in random_poses(20, 4):
        homog = (matrix(q) @ np.vstack((pts.T, np.ones(len(pts)))))[:2].T
        np.testing.assert_allclose(q.transform_points(pts), homog, atol=1e-9)
        np.testing.assert_allclose(q.inverse_transform_points(q.transform_points(pts)), pts, atol=1e-9)


def test_wrap_angle_range_and_identity():
    a = np.linspace(-40, 40, 10001)
    w = wrap_angle(a)
    assert np.all(w >= -math.pi) and np.all(w < math.pi)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-9)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-9)
    assert wrap_angle(math.pi) == -math.pi


def test_pose_refuses_non_finite():
    with pytest.raises(ValueError, match="Pose2.y"):
        Pose2(0.0, float("nan"), 0.0)
