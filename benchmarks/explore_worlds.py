"""The exploration figure of issue 4: the planner alone (a point vehicle with perfect
position and the laser) flies from start to goal in generated worlds it does not know.

    python benchmarks/explore_worlds.py [--seeds 20] [--kinds office,maze,...] [--json FILE]

Prints one line per world and a JSON summary: outcomes, the flown / optimal length ratio
(median and quantiles), the largest curvature and the smallest clearance of the rotor disc.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from rotornav.config import WORLD_KINDS, Settings
from rotornav.explore import explore
from rotornav.world import generate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--kinds", default=",".join(WORLD_KINDS))
    ap.add_argument("--json", help="also write the summary to this file")
    args = ap.parse_args()
    settings = Settings()
    rows = []
    for kind in args.kinds.split(","):
        for seed in range(args.seeds):
            world = generate(kind, seed)
            result = explore(world, world.start, world.goal, settings, np.random.default_rng(seed))
            row = {"world": world.name, **result.summary(), "min_disc_clearance_m": result.min_clearance_m - settings.vehicle.radius_m}
            rows.append(row)
            print(f"{world.name:14s} {row['outcome']:11s} ratio {row['length_ratio']:.3f} replans {row['replans']:3d} "
                  f"curvature {row['max_curvature_per_m']:.2f}/m disc clearance {row['min_disc_clearance_m']:.3f} m", flush=True)
    ratios = np.array([r["length_ratio"] for r in rows if r["outcome"] == "reached"])
    summary = {
        "worlds": len(rows),
        "reached": sum(r["outcome"] == "reached" for r in rows),
        "outcomes": {o: sum(r["outcome"] == o for r in rows) for o in sorted({r["outcome"] for r in rows})},
        "length_ratio": {q: float(np.quantile(ratios, v)) for q, v in (("p10", 0.1), ("median", 0.5), ("p90", 0.9), ("max", 1.0))} if len(ratios) else {},
        "max_curvature_per_m": max(r["max_curvature_per_m"] for r in rows),
        "curvature_limit_per_m": 1.0 / settings.planner.min_turn_radius_m,
        "min_disc_clearance_m": min(r["min_disc_clearance_m"] for r in rows),
        "failed": [f"{r['world']}: {r['outcome']}: {r['reason']}" for r in rows if r["outcome"] != "reached"],
    }
    text = json.dumps(summary, indent=2)
    print(text)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
