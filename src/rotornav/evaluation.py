"""Errors against the truth: a trajectory's ATE after a rigid alignment and RPE between
consecutive poses (translation in m, rotation in deg); a flight's optimal length on the true map."""

from __future__ import annotations

import math

import numpy as np

from rotornav.geometry import Pose2, wrap_angle
from rotornav.planning.astar import NoPathError, astar
from rotornav.world.raster import free_raster


def _stats(values: np.ndarray) -> dict:
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return {"mean": math.nan, "median": math.nan, "p90": math.nan, "rms": math.nan, "max": math.nan, "count": 0}
    return {"mean": float(v.mean()), "median": float(np.median(v)), "p90": float(np.percentile(v, 90)),
            "rms": float(np.sqrt(np.mean(v**2))), "max": float(v.max()), "count": int(v.size)}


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


def optimal_length(world, start, goal, radius_m: float, cell_m: float = 0.05) -> float:
    """Shortest length for a disc of ``radius_m`` from start to goal on the true map, m (NaN
    when the true map leaves no way): octile A* on a raster of cells whose centres keep the
    disc (plus half a cell) off the walls."""
    raster = free_raster(world, radius_m, cell_m)
    try:
        path = astar(~raster.free, raster.cell_of(*start), raster.cell_of(*goal), "octile", jump_points=True)
    except NoPathError:
        return math.nan
    return path.length * cell_m
