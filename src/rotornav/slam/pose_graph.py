"""The pose graph of global SLAM: scan poses as nodes, relations between them as factors,
kept optimised incrementally by GTSAM's iSAM2 (a kept library, not a home-made optimiser)."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotornav.geometry import Pose2


class IllPosedGraph(RuntimeError):
    """GTSAM found the graph's linear system ill-posed (a node no relation pins, or a relation
    too large to linearise): the message names the node; the graph keeps its last good estimate."""


@dataclass(frozen=True)
class Relation:
    """A measured pose of node ``j`` in node ``i``'s frame, with its one-sigma errors (m, m,
    rad, in ``i``'s frame); ``kind`` says where it came from (scan, motion, closure)."""

    i: int
    j: int
    pose: Pose2
    sigmas: tuple[float, float, float]
    kind: str
    robust: bool = False


class PoseGraph:
    """Nodes 0, 1, 2, ... (Pose2, global frame); the first is held by a tight prior (the known
    start). Relations join nodes; ``optimise`` hands what was added since the last call to
    iSAM2, whose estimate ``pose`` and ``poses`` then read. A robust relation (a loop closure)
    is weighed by a Huber kernel of ``robust_k`` sigmas: beyond it the pull stops growing, so
    a closure that disagrees with the rest cannot bend the map alone, while a true one after a
    long drift still pulls it home over a few updates."""

    def __init__(self, robust_k: float = 1.0, kernel: str = "huber") -> None:
        import gtsam

        kernels = {"huber": gtsam.noiseModel.mEstimator.Huber, "cauchy": gtsam.noiseModel.mEstimator.Cauchy,
                   "dcs": gtsam.noiseModel.mEstimator.DCS, "geman-mcclure": gtsam.noiseModel.mEstimator.GemanMcClure}
        if kernel not in kernels:
            raise ValueError(f"unknown robust kernel {kernel!r}: one of {', '.join(kernels)}")
        self._kernel = kernels[kernel]

        self._gtsam = gtsam
        params = gtsam.ISAM2Params()
        params.setRelinearizeThreshold(0.01)
        params.relinearizeSkip = 1  # check every update: a closure after a long drift needs its relinearisations at once
        self._isam = gtsam.ISAM2(params)
        self._graph = gtsam.NonlinearFactorGraph()  # what iSAM2 has not seen yet
        self._values = gtsam.Values()
        self._estimate = gtsam.Values()  # every node's, when _whole; else only those in _cached
        self._whole = True
        self._cached: dict[int, Pose2] = {}
        self._seen = 0  # nodes iSAM2 holds
        self.robust_k = robust_k
        self.failed: str | None = None  # why the graph is ill-posed, once it was: it takes no more updates
        self.relations: list[Relation] = []
        self.guesses: list[Pose2] = []

    def __len__(self) -> int:
        return len(self.guesses)

    def add_node(self, guess: Pose2) -> int:
        """A new node at ``guess`` (global frame); the first is the graph's anchor. Returns its index."""
        gtsam, k = self._gtsam, len(self.guesses)
        self._values.insert(k, gtsam.Pose2(guess.x, guess.y, guess.psi))
        if k == 0:
            tight = gtsam.noiseModel.Diagonal.Sigmas(np.array([1e-4, 1e-4, 1e-5]))
            self._graph.add(gtsam.PriorFactorPose2(0, gtsam.Pose2(guess.x, guess.y, guess.psi), tight))
        self.guesses.append(guess)
        return k

    def add_relation(self, relation: Relation) -> None:
        """Joins two nodes that exist by a measured relation."""
        gtsam = self._gtsam
        if not (0 <= relation.i < len(self) and 0 <= relation.j < len(self)) or relation.i == relation.j:
            raise ValueError(f"a relation joins two existing nodes, got {relation.i} -> {relation.j} of {len(self)}")
        if not all(s > 0 and math.isfinite(s) for s in relation.sigmas):
            raise ValueError(f"a relation's sigmas must be positive, got {relation.sigmas}")
        p = relation.pose  # finite: Pose2 refuses NaN and inf
        noise = gtsam.noiseModel.Diagonal.Sigmas(np.array(relation.sigmas, dtype=float))
        if relation.robust:
            noise = gtsam.noiseModel.Robust.Create(self._kernel.Create(self.robust_k), noise)
        self._graph.add(gtsam.BetweenFactorPose2(relation.i, relation.j, gtsam.Pose2(p.x, p.y, p.psi), noise))
        self.relations.append(relation)

    def optimise(self, extra_iterations: int = 0, settled_m: float = 0.0) -> int:
        """iSAM2 takes in what was added since the last call (and relinearises where needed);
        up to ``extra_iterations`` more updates let a large correction (a loop closed) settle,
        stopping once no node moved more than ``settled_m`` in one (0: all of them). A robust
        closure far from the estimate pulls with a capped force, so a long drift takes several.
        Returns the extra updates made. Poses are read back lazily (``pose``): one update
        costs what iSAM2's does, not a pass over every node.

        Raises IllPosedGraph when GTSAM finds the linear system ill-posed; the estimate then
        stays the last good one (the nodes optimised before this call; ``good_nodes``) and the
        graph takes no more updates."""
        if self.failed is not None:
            raise IllPosedGraph(self.failed)
        self._update(self._graph, self._values)
        self._graph, self._values = self._gtsam.NonlinearFactorGraph(), self._gtsam.Values()
        self._seen, self._whole, self._cached = len(self), False, {}
        if extra_iterations == 0:
            return 0
        self._estimate, self._whole = self._isam.calculateEstimate(), True
        for done in range(1, extra_iterations + 1):
            before = self._estimate
            self._update()
            self._estimate = self._isam.calculateEstimate()
            if settled_m > 0 and self._largest_move_m(before) <= settled_m:
                return done
        return extra_iterations

    def _update(self, *new) -> None:
        """One iSAM2 update; an ill-posed system becomes IllPosedGraph, the last good estimate kept."""
        good = self._estimate if self._whole else None
        try:
            self._isam.update(*new)
        except (RuntimeError, IndexError) as error:  # GTSAM's IndeterminantLinearSystemException arrives as RuntimeError
            near = re.search(r"near variable\s+(\d+)", str(error))
            where = f"near node {near.group(1)}" if near else "(GTSAM: " + " ".join(str(error).split())[:160] + ")"
            self.failed = (f"the pose graph is ill-posed {where}: a node no relation pins, or a relation too large to "
                           f"linearise; the last good estimate of {self._seen} nodes is kept")
            self._estimate = good if good is not None else self._good_estimate()
            self._whole, self._cached = True, {}
            raise IllPosedGraph(self.failed) from error

    def _good_estimate(self):
        """The nodes optimised before the failed update, as iSAM2 last solved them (else their guesses)."""
        values = self._gtsam.Values()
        for k in range(self._seen):
            try:
                p = self._isam.calculateEstimatePose2(k)
            except (RuntimeError, IndexError):
                g = self.guesses[k]
                p = self._gtsam.Pose2(g.x, g.y, g.psi)
            values.insert(k, p)
        return values

    @property
    def good_nodes(self) -> int:
        """Nodes whose optimised pose is known: all of them unless the graph became ill-posed."""
        return self._seen

    def _largest_move_m(self, before) -> float:
        """How far the node that moved most moved from ``before`` (a gtsam.Values) to the estimate, m."""
        moved = 0.0
        for k in range(self._seen):
            a, b = before.atPose2(k), self._estimate.atPose2(k)
            moved = max(moved, math.hypot(a.x() - b.x(), a.y() - b.y()))
        return moved

    def pose(self, k: int) -> Pose2:
        """Node ``k``'s optimised pose (its guess before the first optimise that saw it)."""
        if k >= self._seen:
            return self.guesses[k]
        if self._whole:
            p = self._estimate.atPose2(k)
            return Pose2(p.x(), p.y(), p.theta())
        if k not in self._cached:
            p = self._isam.calculateEstimatePose2(k)
            self._cached[k] = Pose2(p.x(), p.y(), p.theta())
        return self._cached[k]

    def doubt(self, k: int) -> tuple[float, float]:
        """Node ``k``'s one-sigma doubt from iSAM2's marginal covariance: the position's along
        its worst direction (m) and the heading's (rad). Infinite before it was optimised."""
        if k >= self._seen or self.failed is not None:
            return math.inf, math.inf
        cov = self._isam.marginalCovariance(k)
        return math.sqrt(max(np.linalg.eigvalsh(cov[:2, :2])[-1], 0.0)), math.sqrt(max(cov[2, 2], 0.0))

    def poses(self) -> list[Pose2]:
        """Every node's optimised pose (one pass over iSAM2's estimate); after an ill-posed
        update, the last good estimate and the guesses of the nodes it did not take."""
        if not self._whole and self._seen:
            self._estimate, self._whole = self._isam.calculateEstimate(), True
        return [self.pose(k) for k in range(len(self))]

    def write_g2o(self, path: str | Path) -> Path:
        """The graph at its estimate as a g2o file: VERTEX_SE2 id x y theta, EDGE_SE2 i j dx dy
        dtheta and the upper triangle of the information (1/sigma^2), nine significant digits
        (GTSAM's writer keeps six: a tenth of a millimetre at 100 m). g2o and GTSAM's readG2o
        read it; a robust relation is written with its plain information, as g2o has no kernel
        in the file. Written atomically: a reader never sees half a graph."""
        lines = [f"VERTEX_SE2 {k} {p.x:.9g} {p.y:.9g} {p.psi:.9g}" for k, p in enumerate(self.poses())]
        for r in self.relations:
            sx, sy, spsi = (1.0 / s**2 for s in r.sigmas)
            lines.append(f"EDGE_SE2 {r.i} {r.j} {r.pose.x:.9g} {r.pose.y:.9g} {r.pose.psi:.9g} "
                         f"{sx:.9g} 0 0 {sy:.9g} 0 {spsi:.9g}")
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text("\n".join(lines) + "\n")
        tmp.replace(path)
        return path


__all__ = ["IllPosedGraph", "PoseGraph", "Relation"]
