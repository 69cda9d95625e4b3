"""rotornav's A* side by side with pyastar2d (PyPI) on the same Moving AI queries.

    pip install pyastar2d && python benchmarks/astar_vs_pyastar2d.py [--queries 200] [--json FILE]

pyastar2d counts a diagonal step as 1 (its weights are per cell) and cuts corners, so its
lengths differ; the comparison is time per query (both called from Python, medians) and,
for rotornav, time per expanded node. rotornav runs its jump point search (the planner's
default), or plain A* with --plain; both give the optimal length, checked here against
the scenarios' published lengths.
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
    ap.add_argument("--plain", action="store_true", help="plain A* instead of the jump point search (the planner's default)")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    result = {}
    for name in MAPS:
        blocked = read_movingai(DATA / "maps" / f"{name}.map")
        problems = read_scenarios(DATA / "scen" / f"{name}.map.scen")
        sample = [problems[i] for i in rng.choice(len(problems), min(args.queries, len(problems)), replace=False)]
        weights = np.where(blocked, np.inf, 1.0).astype(np.float32)
        ours, theirs, per_node, worst = [], [], [], 0.0
        for p in sample:
            s, g = (p.start[1], p.start[0]), (p.goal[1], p.goal[0])
            t0 = time.perf_counter()
            path = astar(blocked, s, g, "octile", jump_points=not args.plain)
            t1 = time.perf_counter()
            pyastar2d.astar_path(weights, s, g, allow_diagonal=True)
            t2 = time.perf_counter()
            ours.append(t1 - t0)
            theirs.append(t2 - t1)
            per_node.append((t1 - t0) / max(1, path.expanded))
            worst = max(worst, abs(path.length - p.optimal_length))
        result[name] = {
            "queries": len(sample),
            "rotornav_ms_median": 1e3 * float(np.median(ours)),
            "pyastar2d_ms_median": 1e3 * float(np.median(theirs)),
            "speedup": float(np.median(theirs) / np.median(ours)),
            "rotornav_ns_per_expanded_node": 1e9 * float(np.median(per_node)),
            "rotornav_worst_length_error": worst,
        }
        r = result[name]
        print(f"{name:24s} rotornav {r['rotornav_ms_median']:7.3f} ms  pyastar2d {r['pyastar2d_ms_median']:7.3f} ms  "
              f"x{r['speedup']:.2f}  {r['rotornav_ns_per_expanded_node']:.0f} ns/node  max length error {worst:.2e}", flush=True)
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")


if __name__ == "__main__":
    main()
