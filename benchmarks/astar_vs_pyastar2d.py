"""rotornav's A* side by side with pyastar2d (PyPI) on the same Moving AI queries.

    pip install pyastar2d && python benchmarks/astar_vs_pyastar2d.py [--queries 200] [--json FILE]

pyastar2d counts a diagonal step as 1 (its weights are per cell) and cuts corners, so its
lengths differ; the comparison is time per query (all called from Python, medians, the three
searches taking turns on each query) and, for rotornav, time per expanded node. rotornav
runs both its searches: plain A* (the planner's) and jump point search (optimal_length's);
both give the optimal length, checked here against the scenarios' published lengths.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from rotornav.planning import astar
from rotornav.world.loaders import read_movingai
from rotornav.world.movingai import read_scenarios

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "movingai"
MAPS = ["mazes/maze512-1-0", "mazes/maze512-8-0", "mazes/maze512-32-0", "random/random512-10-0", "random/random512-25-0", "random/random512-40-0"]


def main() -> None:
    import pyastar2d

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--queries", type=int, default=200, help="queries per map (seeded sample)")
    ap.add_argument("--json", help="also write the result to this file")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    result = {}
    for name in MAPS:
        blocked = read_movingai(DATA / "maps" / f"{name}.map")
        problems = read_scenarios(DATA / "scen" / f"{name}.map.scen")
        sample = [problems[i] for i in rng.choice(len(problems), min(args.queries, len(problems)), replace=False)]
        weights = np.where(blocked, np.inf, 1.0).astype(np.float32)
        times = {"jump_points": [], "plain": [], "pyastar2d": []}
        per_node = {"jump_points": [], "plain": []}
        worst = 0.0
        for p in sample:
            s, g = (p.start[1], p.start[0]), (p.goal[1], p.goal[0])
            for variant, jump in (("jump_points", True), ("plain", False)):
                t0 = time.perf_counter()
                path = astar(blocked, s, g, "octile", jump_points=jump)
                dt = time.perf_counter() - t0
                times[variant].append(dt)
                per_node[variant].append(dt / max(1, path.expanded))
                worst = max(worst, abs(path.length - p.optimal_length))
            t0 = time.perf_counter()
            pyastar2d.astar_path(weights, s, g, allow_diagonal=True)
            times["pyastar2d"].append(time.perf_counter() - t0)
        theirs = np.median(times["pyastar2d"])
        r = result[name] = {"queries": len(sample), "pyastar2d_ms_median": 1e3 * float(theirs), "rotornav_worst_length_error": worst}
        for variant in ("jump_points", "plain"):
            r[f"{variant}_ms_median"] = 1e3 * float(np.median(times[variant]))
            r[f"{variant}_speedup"] = float(theirs / np.median(times[variant]))
            r[f"{variant}_ns_per_expanded_node"] = 1e9 * float(np.median(per_node[variant]))
        print(f"{name:24s} jump points {r['jump_points_ms_median']:7.3f} ms (x{r['jump_points_speedup']:.2f})  "
              f"plain {r['plain_ms_median']:7.3f} ms (x{r['plain_speedup']:.2f}, {r['plain_ns_per_expanded_node']:.0f} ns/node)  "
              f"pyastar2d {r['pyastar2d_ms_median']:7.3f} ms  max length error {worst:.2e}", flush=True)
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")


if __name__ == "__main__":
    main()
