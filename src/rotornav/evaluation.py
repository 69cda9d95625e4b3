"""Trajectory errors against a reference: ATE after a rigid alignment, and RPE between
consecutive poses (translation in m, rotation in deg)."""

from __future__ import annotations

import math

import numpy as np

from rotornav.geometry import Pose2, wrap_angle


def _stats(values: np.ndarray) -> dict:
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return {"mean": math.nan, "median": math.nan, "rms": math.nan, "max": math.nan, "count": 0}
    return {"mean": float(v.mean()), "median": float(np.median(v)), "rms": float(np.sqrt(np.mean(v**2))),
            "max": float(v.max()), "count": int(v.size)}


def rigid_alignment(estimate: np.ndarray, reference: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation R (2 x 2) and translation t that best map ``estimate`` positions (N x 2)
    onto ``reference`` in the least-squares sense (Kabsch/Umeyama without scale)."""
    if estimate.shape != reference.shape or estimate.ndim != 2 or estimate.shape[1] != 2:
        raise ValueError(f"positions must be two (N, 2) arrays of one shape, got {estimate.shape} and {reference.shape}")
    me, mr = estimate.mean(axis=0), reference.mean(axis=0)
    cov = (reference - mr).T @ (estimate - me) / len(estimate)
    u, _, vt = np.linalg.svd(cov)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    r = u @ np.diag([1.0, d]) @ vt
    return r, mr - r @ me


def absolute_trajectory_error(estimate: list[Pose2], reference: list[Pose2]) -> dict:
    """Position error after aligning the estimate rigidly to the reference: stats in m."""
    e = np.array([[p.x, p.y] for p in estimate])
    r = np.array([[p.x, p.y] for p in reference])
    rot, t = rigid_alignment(e, r)
    aligned = e @ rot.T + t
    out = _stats(np.linalg.norm(aligned - r, axis=1))
    out["alignment"] = {"rotation_deg": math.degrees(math.atan2(rot[1, 0], rot[0, 0])), "translation_m": t.tolist()}
    return out


def relative_pose_error(estimate: list[Pose2], reference: list[Pose2], delta: int = 1) -> dict:
    """Error of the motion between poses ``delta`` apart: translation (m) and rotation (deg) stats."""
    if len(estimate) != len(reference):
        raise ValueError(f"{len(estimate)} estimated poses for {len(reference)} reference poses")
    trans, rot = [], []
    for i in range(len(estimate) - delta):
        de = estimate[i].between(estimate[i + delta])
        dr = reference[i].between(reference[i + delta])
        err = dr.between(de)
        trans.append(math.hypot(err.x, err.y))
        rot.append(abs(math.degrees(wrap_angle(err.psi))))
    return {"translation_m": _stats(np.array(trans)), "rotation_deg": _stats(np.array(rot)), "delta": delta}


def evaluate(estimate: list[Pose2], reference: list[Pose2]) -> dict:
    """ATE and RPE (consecutive poses) of an estimated trajectory against a reference."""
    return {"ate_m": absolute_trajectory_error(estimate, reference), "rpe": relative_pose_error(estimate, reference)}
