"""Every scenario of the shared Moving AI maps, solved by rotornav's A*: the length against
the published optimum (octile, no corner cutting) and the time.

    python benchmarks/movingai_astar.py [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from rotornav.planning import astar
from rotornav.world.movingai import read_movingai
from rotornav.world.movingai import read_scenarios

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "movingai"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", help="also write the result to this file")
    ap.add_argument("--plain", action="store_true", help="plain A* instead of the jump point search")
    args = ap.parse_args()
    result, total, worst_all = {}, 0, 0.0
    for scen in sorted((DATA / "scen").rglob("*.scen")):
        problems = read_scenarios(scen)
        blocked = read_movingai(next((DATA / "maps").rglob(problems[0].map_name)))
        errors, times = [], []
        for p in problems:
            t0 = time.perf_counter()
            path = astar(blocked, (p.start[1], p.start[0]), (p.goal[1], p.goal[0]), "octile", jump_points=not args.plain)
            times.append(time.perf_counter() - t0)
            errors.append(abs(path.length - p.optimal_length))
        worst = float(np.max(errors))
        result[scen.name] = {"scenarios": len(problems), "largest_error": worst,
                             "within_1e-2": int(np.sum(np.array(errors) < 1e-2)), "ms_median": 1e3 * float(np.median(times))}
        total += len(problems)
        worst_all = max(worst_all, worst)
        print(f"{scen.name:34s} {len(problems):6d} scenarios, largest error {worst:.2e}, {result[scen.name]['ms_median']:.2f} ms median", flush=True)
    summary = {"scenarios": total, "largest_error": worst_all, "files": result}
    print(json.dumps({"scenarios": total, "largest_error": worst_all}))
    if args.json:
        Path(args.json).write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    main()
