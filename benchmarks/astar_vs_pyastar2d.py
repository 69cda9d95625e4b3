"""rotornav's A* side by side with pyastar2d (PyPI) on the same Moving AI queries.

    pip install pyastar2d && python benchmarks/astar_vs_pyastar2d.py [--queries 200] [--maps A,B] [--no-expansions] [--json FILE]

The default maps are the speed issue's four (maze512-1, random512-25, 64room, den312d); `--maps
all` adds the other mazes and random maps. The summary line is the geometric mean over the maps
of pyastar2d's median time over ours (above 1: ours faster). `--no-expansions` skips the count
of pyastar2d's expansions (a Python copy of its loop, the slow part of a run).

pyastar2d counts a diagonal step as 1 (its weights are per cell) and cuts corners, so it
solves an easier problem and its lengths differ. The comparison is time per query (all called
from Python, medians, the three searches taking turns on each query) and time per expanded
node. pyastar2d does not report its expansions, so they are counted by a copy of its loop
(`pyastar2d_expansions`, with libstdc++'s heap, so that ties pop in the same order); the
copy's path must equal pyastar2d's cell for cell on every query, or the script stops.
rotornav runs both its searches: plain A* (the planner's) and jump point search
(optimal_length's); both give the optimal length, checked here against the scenarios'
published lengths.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from rotornav.planning import astar
from rotornav.world.movingai import read_movingai
from rotornav.world.movingai import read_scenarios

# pyastar2d keeps its open list in a std::priority_queue: libstdc++'s sift-up and its
# pop_heap, which walks the hole down to a leaf before sifting the last entry up.
def _sift_up(heap: list, hole: int, value: tuple) -> None:
    parent = (hole - 1) // 2
    while hole > 0 and heap[parent][0] > value[0]:
        heap[hole] = heap[parent]
        hole, parent = parent, (parent - 1) // 2
    heap[hole] = value


def _heap_push(heap: list, value: tuple) -> None:
    heap.append(value)
    _sift_up(heap, len(heap) - 1, value)


def _heap_pop(heap: list) -> None:
    value, heap[-1] = heap[-1], heap[0]
    n, hole, child = len(heap) - 1, 0, 0
    while child < (n - 1) // 2:
        child = 2 * (child + 1)
        if heap[child][0] > heap[child - 1][0]:
            child -= 1
        heap[hole], hole = heap[child], child
    if n % 2 == 0 and child == (n - 2) // 2:
        child = 2 * (child + 1)
        heap[hole], hole = heap[child - 1], child - 1
    _sift_up(heap, hole, value)
    heap.pop()


def pyastar2d_expansions(blocked: np.ndarray, start: tuple, goal: tuple) -> tuple[np.ndarray | None, int]:
    """pyastar2d's search with unit weights and diagonals, step for step: its path (K x 2,
    or None) and the entries it popped and expanded (it keeps no closed set)."""
    rows, cols = blocked.shape
    free = ~blocked.ravel()
    s, t = start[0] * cols + start[1], goal[0] * cols + goal[1]
    tr, tc = divmod(t, cols)
    cost, parent, heap, pops = {s: 0}, {}, [(0, s)], 0
    while heap and heap[0][1] != t:
        u = heap[0][1]
        _heap_pop(heap)
        pops += 1
        r, c = divmod(u, cols)
        for dr, dc in ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)):  # its neighbour order
            rr, cc = r + dr, c + dc
            v = rr * cols + cc
            if 0 <= rr < rows and 0 <= cc < cols and free[v] and cost[u] + 1 < cost.get(v, np.inf):
                cost[v], parent[v] = cost[u] + 1, u
                _heap_push(heap, (cost[v] + max(abs(rr - tr), abs(cc - tc)), v))  # its L-inf heuristic
    if not heap:
        return None, pops
    path = [t]
    while path[-1] != s:
        path.append(parent[path[-1]])
    return np.array([divmod(v, cols) for v in reversed(path)]), pops


DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "movingai"
MAPS = ["mazes/maze512-1-0", "random/random512-25-0", "rooms/64room_000", "dao/den312d"]
MORE = ["mazes/maze512-8-0", "mazes/maze512-32-0", "random/random512-10-0", "random/random512-40-0"]


def main() -> None:
    import pyastar2d

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--queries", type=int, default=200, help="queries per map (seeded sample)")
    ap.add_argument("--maps", default="", help="comma-separated map names (as in MAPS), or 'all'")
    ap.add_argument("--no-expansions", action="store_true", help="time only; do not count pyastar2d's expansions")
    ap.add_argument("--json", help="also write the result to this file")
    args = ap.parse_args()
    maps = MAPS + MORE if args.maps == "all" else (args.maps.split(",") if args.maps else MAPS)
    rng = np.random.default_rng(0)
    result = {}
    for name in maps:
        blocked = read_movingai(DATA / "maps" / f"{name}.map")
        problems = read_scenarios(DATA / "scen" / f"{name}.map.scen")
        sample = [problems[i] for i in rng.choice(len(problems), min(args.queries, len(problems)), replace=False)]
        weights = np.where(blocked, np.inf, 1.0).astype(np.float32)
        times = {"jump_points": [], "plain": [], "pyastar2d": []}
        per_node = {"jump_points": [], "plain": [], "pyastar2d": []}
        expanded = {"jump_points": [], "plain": [], "pyastar2d": []}
        worst = 0.0
        for p in sample:
            s, g = (p.start[1], p.start[0]), (p.goal[1], p.goal[0])
            for variant, jump in (("jump_points", True), ("plain", False)):
                t0 = time.perf_counter()
                path = astar(blocked, s, g, "octile", jump_points=jump)
                dt = time.perf_counter() - t0
                times[variant].append(dt)
                per_node[variant].append(dt / max(1, path.expanded))
                expanded[variant].append(path.expanded)
                worst = max(worst, abs(path.length - p.optimal_length))
            t0 = time.perf_counter()
            theirs_path = pyastar2d.astar_path(weights, s, g, allow_diagonal=True)
            dt = time.perf_counter() - t0
            times["pyastar2d"].append(dt)
            if args.no_expansions:
                pops = 0
            else:
                copy_path, pops = pyastar2d_expansions(blocked, s, g)
                if copy_path is None or not np.array_equal(copy_path, theirs_path):
                    raise SystemExit(f"{name} {s} -> {g}: the copy of pyastar2d's loop took another path; its count is void")
            per_node["pyastar2d"].append(dt / max(1, pops))
            expanded["pyastar2d"].append(pops)
        theirs = np.median(times["pyastar2d"])
        r = result[name] = {"queries": len(sample), "rotornav_worst_length_error": worst}
        for variant in ("jump_points", "plain", "pyastar2d"):
            r[f"{variant}_ms_median"] = 1e3 * float(np.median(times[variant]))
            r[f"{variant}_speedup"] = float(theirs / np.median(times[variant]))
            r[f"{variant}_expanded_median"] = float(np.median(expanded[variant]))
            r[f"{variant}_ns_per_expanded_node"] = 1e9 * float(np.median(per_node[variant]))
            # Without each call's fixed cost (pyastar2d clears two arrays of the map's size per
            # query): the slope of time over expansions, fitted over the queries.
            if variant == "pyastar2d" and args.no_expansions:  # not counted: no per-node figures
                r["pyastar2d_expanded_median"] = r["pyastar2d_ns_per_expanded_node"] = r["pyastar2d_ns_per_expanded_node_slope"] = math.nan
            else:
                r[f"{variant}_ns_per_expanded_node_slope"] = 1e9 * float(np.polyfit(expanded[variant], times[variant], 1)[0])
        print(f"{name:24s} jump points {r['jump_points_ms_median']:7.3f} ms (x{r['jump_points_speedup']:.2f})  "
              f"plain {r['plain_ms_median']:7.3f} ms (x{r['plain_speedup']:.2f}, {r['plain_ns_per_expanded_node']:.0f}/{r['plain_ns_per_expanded_node_slope']:.0f} ns/node)  "
              f"pyastar2d {r['pyastar2d_ms_median']:7.3f} ms ({r['pyastar2d_ns_per_expanded_node']:.0f}/{r['pyastar2d_ns_per_expanded_node_slope']:.0f} ns/node)  "
              f"expanded: plain {r['plain_expanded_median']:.0f}, pyastar2d {r['pyastar2d_expanded_median']:.0f}  "
              f"max length error {worst:.2e}", flush=True)
    for variant in ("plain", "jump_points"):
        g = float(np.exp(np.mean([np.log(result[name][f"{variant}_speedup"]) for name in maps])))
        result[f"{variant}_speedup_geometric_mean"] = g
        print(f"{variant}: pyastar2d's time over ours, geometric mean over {len(maps)} maps: {g:.2f}")
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")


if __name__ == "__main__":
    main()
