"""Global SLAM: the paper's matcher against bounded submaps, loop closures against finished
ones, and a pose graph (GTSAM iSAM2) that holds the whole trajectory together.

Two frames. The local chain (Slam, as the paper's SLAM) matches each scan against the active
submap and never jumps; the graph's frame is where its optimised poses live. A finished
submap keeps its grid in the local frame it was built in; where the graph now puts the nodes
it was built from says how it sits in the graph's frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from rotornav.config import GridSettings, MatcherSettings, SlamSettings
from rotornav.geometry import GridFrame, Pose2
from rotornav.sensors.laser import LaserScan
from rotornav.slam.grid import OccupancyGrid, crossed_cells
from rotornav.slam.matcher import ScanMatcher
from rotornav.slam.pose_graph import PoseGraph, Relation
from rotornav.slam.slam import Estimate, ScanMatch, Slam


@dataclass
class Submap:
    """A hit-count grid of a bounded run of scans (local frame) and the graph nodes it holds."""

    grid: OccupancyGrid
    nodes: list[int] = field(default_factory=list)
    local: list[Pose2] = field(default_factory=list)  # the nodes' local poses, as mapped
    matcher: ScanMatcher | None = None  # once frozen: the closures' matcher, its field built once

    def in_graph(self, graph: PoseGraph) -> Pose2:
        """The move from this submap's local frame into the graph's, from its middle node."""
        k = len(self.nodes) // 2
        return graph.pose(self.nodes[k]).compose(self.local[k].inverse())


@dataclass
class ClosureTry:
    """One closure searched: node ``node``'s scan in submap ``submap``, the fit (its inliers'
    mean error in sigmas and their share) and how far it moved the scan from the graph's pose
    (m, against the gate it had); ``measured`` is the scan's pose in node ``anchor``'s frame.
    ``verdict``: "accepted", "fit" or "gate" (rejected by either), or "alone" (a good fit
    that no other agreed with, yet: never applied)."""

    node: int
    submap: int
    anchor: int
    measured: Pose2
    error: float
    inlier_fraction: float
    moved_m: float
    gate_m: float
    verdict: str


@dataclass
class Closures:
    """Loop closures: searched, accepted into the graph, and rejected by the verification."""

    log: list[ClosureTry] = field(default_factory=list)

    def count(self, verdict: str) -> int:
        return sum(c.verdict == verdict for c in self.log)

    def summary(self) -> dict:
        """Tried, accepted, and rejected by each check (fit, gate, no agreeing second)."""
        n = {v: self.count(v) for v in ("accepted", "fit", "gate", "alone")}
        return {"tried": len(self.log), "accepted": n["accepted"], "rejected": len(self.log) - n["accepted"],
                "rejected_fit": n["fit"], "rejected_gate": n["gate"], "unconfirmed": n["alone"]}


def _distance_m(a: Pose2, b: Pose2) -> float:
    return math.hypot(a.x - b.x, a.y - b.y)


class GlobalSlam:
    """``add(scan, guess)`` per scan of a log, the guess in the local frame (``predict``);
    ``poses()`` the optimised trajectory in the graph's frame (the first scan's pose is the
    anchor). A mission uses it as it uses Slam: ``match``, ``integrate``, ``add_seed_scan`` and
    ``grid`` (the whole map, in the local frame it flies by)."""

    def __init__(self, settings: SlamSettings | None = None, grid: GridSettings | None = None) -> None:
        self.settings = settings if settings is not None else SlamSettings()
        g = self.settings.graph
        if g.submap_scans < 2:
            raise ValueError(f"slam.graph.submap_scans must be at least 2 for global SLAM, got {g.submap_scans}")
        # No re-anchoring: it moves the map and its poses under the submaps and the graph built on them;
        # the graph's first node holds the start instead.
        self.local = Slam(self.settings.model_copy(update={"anchor_scans": 0}), grid)
        self.graph = PoseGraph(g.robust_k, g.robust_kernel)
        self.submaps: list[Submap] = [Submap(self.local.grid)]
        self.closures = Closures()
        # Closures search as far as the drift may have gone: the field's levels are built for the widest.
        # No pull towards the guess: a closure is where the scan fits, however far the drift took the graph.
        widest = {"coarse_xy_m": max(g.closure_window_m, g.closure_window_max_m, g.reconnect_window_m), "coarse_psi_deg": g.closure_window_deg,
                  "coarse_prior_xy": 0.0, "coarse_prior_psi": 0.0}
        self._closure_settings = self.settings.matcher.model_copy(update=widest)
        self._younger: Submap | None = None  # the next submap, begun when the active one is half full
        self._scans: list[LaserScan] = []  # every node's scan, for the map drawn at the optimised poses
        self._node_local: list[Pose2] = []  # every node's local pose
        self._node_of: list[int | None] = []  # every estimate's node (None: the scan joined no node)
        self._unmatched = 0
        self._cut: dict[int, int] = {}  # submaps left by a restart, not yet joined again: tries left
        self.map_moves = 0  # optimisations after an accepted closure: each may move the map under a planner
        self._map = OccupancyGrid(self.local.grid.settings)  # the whole map in the local frame (``grid``)
        self._map_nodes, self._map_stale = 0, False  # nodes drawn into it; redraw at the next read

    def predict(self, stamp: float | None = None, model: str = "velocity") -> Pose2:
        """The local chain's guess for the next scan (Slam.predict), local frame."""
        return self.local.predict(stamp, model)

    def add(self, scan: LaserScan, guess: Pose2) -> Estimate:
        """One scan of a log: matched against the active submap from ``guess`` (a run of
        unmatched scans starts a new submap instead, tied by the motion alone), then joined
        to the graph (``integrate``)."""
        first = not self.graph.guesses
        usable = int(scan.valid.sum()) >= self.settings.matcher.min_points  # a blind scan (a blackout) is no sign of being lost
        if not first and usable and 0 < self.settings.restart_after <= self._unmatched:
            return self._join(scan, self._restart(scan, guess))  # lost: a new submap at the guess
        estimate = self.local.update(scan, guess)
        self._unmatched = 0 if estimate.matched else self._unmatched + usable
        return self._join(scan, estimate)

    # The mission's interface, as Slam's: match, then integrate at the pose the caller settled on.

    def match(self, scan: LaserScan, guess: Pose2, max_shift_m: float | None = None, guess_cov=None) -> ScanMatch:
        """``scan`` matched against the active submap from ``guess`` (local frame; Slam.match)."""
        return self.local.match(scan, guess, max_shift_m, guess_cov)

    def integrate(self, scan: LaserScan, pose: Pose2, match: ScanMatch | None = None) -> Estimate:
        """``scan`` at ``pose`` (local frame) into the active submap (Slam.integrate), then its
        node into the graph, with the closures that are due."""
        return self._join(scan, self.local.integrate(scan, pose, match))

    def add_seed_scan(self, scan: LaserScan) -> None:
        """A scan at rest at the start pose, into the first submap (Slam.add_seed_scan)."""
        self.local.add_seed_scan(scan)

    @property
    def grid(self) -> OccupancyGrid:
        """The whole map in the local chain's frame, for a planner that flies by the local
        estimate: every node's scan at its optimised pose, moved so that the last node sits
        at its local pose. Redrawn when a closure moved the graph; between, the new nodes are
        drawn at their local poses (the chain's and the graph's steps agree there)."""
        if self._map_stale:
            self._map, self._map_nodes, self._map_stale = OccupancyGrid(self.local.grid.settings), 0, False
            poses = self.poses()
            if poses:
                to_local = self._node_local[len(poses) - 1].compose(poses[-1].inverse())
                poses = [to_local.compose(p) for p in poses]
        else:
            poses = self._node_local
        self._map_nodes = max(self._map_nodes, self._draw(self._map, poses, self._map_nodes))
        return self._map

    def _draw(self, grid: OccupancyGrid, poses: list[Pose2], start: int = 0) -> int:
        """Node ``start`` and those after it drawn into ``grid`` at ``poses``; returns the
        number of nodes ``grid`` now holds."""
        end = min(len(self._scans), len(poses))
        for k in range(start, end):
            grid.integrate(self.local._as_mapped(self._scans[k]), poses[k])
        return end

    def _join(self, scan: LaserScan, estimate: Estimate) -> Estimate:
        """The estimate's node and its relation to the last node join the graph (a scan
        neither matched nor mapped joins nothing: it says nothing better than its guess); the
        submap may finish; closures may be tried, and then the graph optimised again."""
        g, first = self.settings.graph, not self.graph.guesses
        if not first and not estimate.matched and not estimate.map_updated:
            self._node_of.append(None)
            return estimate
        self._add_node(scan, estimate, first)
        self._node_of.append(len(self.graph) - 1)
        if estimate.map_updated:
            self._insert(scan, estimate.pose, len(self.graph) - 1)
        k, closed = len(self.graph) - 1, 0
        self.graph.optimise()  # the new node's pose and doubt, for the closures' search
        if self._cut:
            closed += self._reconnect(scan, k)
        if g.closure_every > 0 and len(self.graph) % g.closure_every == 0:
            closed += self._try_closures(scan, k)
        if closed:
            self.graph.optimise(g.closure_iterations, g.closure_settled_m)
            self.map_moves += 1
            self._map_stale = True
        return estimate

    def _add_node(self, scan: LaserScan, estimate: Estimate, first: bool) -> None:
        """The scan's node, guessed where the local chain puts it, moved into the graph's frame."""
        g = self.settings.graph
        if first:
            self.graph.add_node(estimate.pose)
        else:
            k = len(self.graph) - 1
            last_local = self._node_local[-1]
            step = last_local.between(estimate.pose)
            self.graph.add_node(self.graph.pose(k).compose(step))
            if estimate.matched:
                d = math.hypot(step.x, step.y)  # a match's error grows with the way it spans
                sxy = g.scan_sigma_m + g.scan_sigma_per_m * d
                sigmas = (sxy, sxy, math.radians(g.scan_sigma_deg + g.scan_sigma_deg_per_m * d))
                kind = "scan"
            else:
                sigmas = (g.motion_sigma_m, g.motion_sigma_m, math.radians(g.motion_sigma_deg))
                kind = "motion"
            self.graph.add_relation(Relation(k, k + 1, step, sigmas, kind))
        self._node_local.append(estimate.pose)
        self._scans.append(scan)

    def _freeze(self, sub: Submap) -> None:
        """A finished submap: its closures' matcher, the coarse start's field built once."""
        if sub.nodes and sub.matcher is None:
            sub.matcher = ScanMatcher(self._closure_settings)
            sub.matcher.freeze(sub.grid)

    def _insert(self, scan: LaserScan, pose: Pose2, node: int) -> None:
        """A mapped scan joins the active submap (the local chain put it in its grid) and, once
        that is half full, the next one too (as Cartographer's): so the scan after a switch is
        matched against a submap of half its scans, never against one scan's map."""
        active, half = self.submaps[-1], max(1, self.settings.graph.submap_scans // 2)
        active.nodes.append(node)
        active.local.append(pose)
        if self._younger is not None:
            self._younger.grid.integrate(self.local._as_mapped(scan), pose)
            self._younger.nodes.append(node)
            self._younger.local.append(pose)
        elif len(active.nodes) >= half:
            self._younger = Submap(OccupancyGrid(self.local.grid.settings))
        if len(active.nodes) >= self.settings.graph.submap_scans:
            self._freeze(active)
            self.local.grid = self._younger.grid  # the matcher builds its coarse field anew for a new grid
            self.submaps.append(self._younger)
            self._younger = None

    def _restart(self, scan: LaserScan, guess: Pose2) -> Estimate:
        """After unmatched scans: the active submap is finished and a new one seeded at the guess."""
        self._freeze(self.submaps[-1])
        if self.submaps[-1].nodes and self.settings.graph.reconnect_scans > 0:
            self._cut[len(self.submaps) - 1] = self.settings.graph.reconnect_scans
        tried = self.local.match(scan, guess).result  # rejected for its share, a low-overlap match still beats the guess
        if tried is not None and math.isfinite(tried.error) and tried.inliers >= self.settings.min_inliers \
                and tried.inlier_error <= self.settings.max_error:
            guess = tried.pose
        estimate = self.local.restart(scan, guess)
        self.submaps.append(Submap(self.local.grid))
        self._younger = None  # it was built in the lost frame too: its scans are in the submap finished
        self._unmatched = 0
        return estimate

    def _reconnect(self, scan: LaserScan, k: int) -> int:
        """After a restart: node ``k``'s scan against each submap the restarts left, searched
        as widely as the motion guess may be wrong, until one joins (or its tries run out)."""
        g = self.settings.graph
        wide = self._closure_settings.model_copy(update={"coarse_xy_m": g.reconnect_window_m, "coarse_psi_deg": g.reconnect_window_deg})
        found = [self._search(scan, k, s, wide, 3 * g.motion_sigma_m * (1 + self._restarts_since(s))) for s in self._cut]
        joined = self._decide(found)
        for c in found:
            self._cut[c.submap] -= 1
            if c.verdict == "accepted" or self._cut[c.submap] <= 0:
                del self._cut[c.submap]
        return joined

    def _restarts_since(self, s_index: int) -> int:
        """How many other restarts lie between submap ``s_index`` and the active one (each adds a motion guess)."""
        return sum(1 for i in self._cut if i > s_index)

    def _try_closures(self, scan: LaserScan, k: int) -> int:
        """Searches node ``k``'s scan in each finished submap that may lie near it, as far as
        the graph doubts the two (iSAM2's marginals of the scan and of the submap's middle,
        closure_sigmas of them), then joins those that pass the checks. Returns how many joined."""
        g = self.settings.graph
        here, (doubt_k, doubt_psi_k) = self.graph.pose(k), self.graph.doubt(k)
        found = []
        for s_index, sub in enumerate(self.submaps[:-1]):
            if sub.matcher is None or k - sub.nodes[-1] < g.submap_scans or s_index in self._cut:
                continue  # a submap of the last scans is the scan's own map: the chain holds it already
            middle = sub.nodes[len(sub.nodes) // 2]
            doubt_s, doubt_psi_s = self.graph.doubt(middle)
            doubt_m, doubt_deg = g.closure_sigmas * (doubt_k + doubt_s), g.closure_sigmas * math.degrees(doubt_psi_k + doubt_psi_s)
            if not math.isfinite(doubt_m + doubt_deg) or _distance_m(self.graph.pose(middle), here) > g.closure_radius_m + doubt_m:
                continue
            searched = self._closure_settings.model_copy(update={
                "coarse_xy_m": min(g.closure_window_max_m, g.closure_window_m + doubt_m),
                "coarse_psi_deg": min(180.0, g.closure_window_deg + doubt_deg)})
            found.append(self._search(scan, k, s_index, searched, g.closure_gate_m + doubt_m))
        return self._decide(found)

    def _search(self, scan: LaserScan, k: int, s_index: int, searched: MatcherSettings, gate_m: float) -> ClosureTry:
        """Node ``k``'s scan searched in submap ``s_index`` from where the graph puts it; the fit
        judged (error, inlier share and count) and the move against ``gate_m``. Logged."""
        g, sub = self.settings.graph, self.submaps[s_index]
        guess = sub.in_graph(self.graph).inverse().compose(self.graph.pose(k))  # the scan's pose in the submap's grid
        sub.matcher.settings = searched
        match = sub.matcher.match(scan, guess, sub.grid)
        moved = _distance_m(match.pose, guess)
        good = (math.isfinite(match.error) and match.inlier_error <= g.closure_max_error
                and match.inlier_fraction >= g.closure_min_inlier_fraction and match.inliers >= self.settings.min_inliers)
        o = min(range(len(sub.nodes)), key=lambda i: _distance_m(sub.local[i], match.pose))
        measured = sub.local[o].between(match.pose)  # from the submap's nearest node: least of its own drift between
        verdict = "fit" if not good else "gate" if moved > gate_m else "alone"
        found = ClosureTry(k, s_index, sub.nodes[o], measured, match.inlier_error, match.inlier_fraction, moved, gate_m, verdict)
        self.closures.log.append(found)
        return found

    def _decide(self, found: list[ClosureTry]) -> int:
        """Joins each good closure of ``found`` that another closure of a different scan agrees
        with and none contradicts (see _agreement); the agreeing one joins with it. Both enter
        the graph as robust relations. Returns how many of ``found`` joined."""
        g, joined = self.settings.graph, 0
        sigmas = (g.closure_sigma_m, g.closure_sigma_m, math.radians(g.closure_sigma_deg))
        for c in found:
            if c.verdict != "alone":
                continue
            partner, contradicted = self._agreement(c)
            if partner is None or contradicted:
                continue
            for d in (partner, c):
                if d.verdict != "accepted":
                    self.graph.add_relation(Relation(d.anchor, d.node, d.measured, sigmas, "closure", robust=True))
                    d.verdict = "accepted"
            joined += 1
        return joined

    def _agreement(self, found: ClosureTry) -> tuple[ClosureTry | None, bool]:
        """Another good closure that agrees with ``found``, and whether any contradicts it. Two
        closures can be compared where both of their ends lie close along the scan chain (within
        closure_pair_nodes), which is precise over a short way: they agree when the loop they
        make with the chain closes within closure_agree_m and _deg. One closure alone may be an
        alias (a corridor, a row of doors); two of different scans agreeing rarely are; a scan
        whose closures to neighbouring submaps disagree has matched at least one of them wrongly."""
        g, partner, contradicted = self.settings.graph, None, False
        here = self.graph.pose(found.anchor).compose(found.measured)
        for c in reversed(self.closures.log):
            if found.node - c.node > g.closure_pair_nodes:
                break
            if c is found or c.verdict not in ("alone", "accepted") or abs(c.anchor - found.anchor) > g.closure_pair_nodes:
                continue
            there = self.graph.pose(c.anchor).compose(c.measured)
            off = here.between(there).between(self.graph.pose(found.node).between(self.graph.pose(c.node)))
            if math.hypot(off.x, off.y) <= g.closure_agree_m and abs(math.degrees(off.psi)) <= g.closure_agree_deg:
                if c.node != found.node:  # one scan's closures to two submaps are one scan's word
                    partner = partner or c
            else:
                contradicted = True
        return partner, contradicted

    def summary(self) -> dict:
        """Submaps, the map's moves by closures, and the closures tried, accepted and rejected."""
        return {"submaps": len(self.submaps), "map_moves": self.map_moves, "closures": self.closures.summary()}

    def poses(self) -> list[Pose2]:
        """Every node's optimised pose, graph frame; once the graph is ill-posed
        (``graph.failed``), those of the last good estimate only."""
        return self.graph.poses()[: self.graph.good_nodes]

    def estimates(self) -> list[Estimate]:
        """The local chain's estimates with the optimised poses of the scans that became nodes."""
        return self._optimised(self.local.estimates)

    def _optimised(self, estimates: list[Estimate]) -> list[Estimate]:
        poses, out, last = self.poses(), [], None
        for e, k in zip(estimates, self._node_of):
            if k is not None and k >= len(poses):
                break  # the graph became ill-posed here: the last good trajectory ends before
            if k is not None:
                last = k
                out.append(replace(e, pose=poses[k]))
            else:  # not a node: moved as the last node was
                fix = poses[last].compose(self._node_local[last].inverse()) if last is not None else Pose2()
                out.append(replace(e, pose=fix.compose(e.pose)))
        return out

    def free_space(self, frame: GridFrame, shape: tuple[int, int]) -> np.ndarray:
        """The cells of raster ``frame`` x ``shape`` that a node's beams crossed at its optimised pose."""
        poses = self.poses()
        return crossed_cells(self._scans[: len(poses)], poses, frame, shape)

    def whole_map(self) -> OccupancyGrid:
        """The map drawn from every node's scan at its optimised pose."""
        grid = OccupancyGrid(self.local.grid.settings)
        self._draw(grid, self.poses())
        return grid


__all__ = ["ClosureTry", "Closures", "GlobalSlam", "Submap"]
