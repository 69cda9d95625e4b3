"""The mission figures of issue 6: full missions (SLAM, planner, inverse simulation, the
disturbed helicopter) on the default world and on generated worlds of every kind.

    python benchmarks/missions.py [--seeds 10] [--kinds office,maze,...] [--noise-seed 0] [--json FILE]

The world seeds are 0..seeds-1; --noise-seed is every flight's own seed (wind, command and
laser noise): the figures move with it, so compare changes over several.

Prints one line per world and a summary: outcomes, SLAM errors, flown / optimal length
(median and quantiles), real-time factor and the modules' time shares.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from rotornav.config import WORLD_KINDS, Settings
from rotornav.mission import fly_mission
from rotornav.world import generate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--kinds", default=",".join(WORLD_KINDS))
    ap.add_argument("--noise-seed", type=int, default=0, help="the flights' seed (wind, command and laser noise)")
    ap.add_argument("--json", help="also write every mission's summary to this file")
    args = ap.parse_args()
    settings = Settings()
    worlds = [("default", generate("office", 0))]
    worlds += [(f"{k}-{s}", generate(k, s)) for k in args.kinds.split(",") for s in range(args.seeds)]
    rows = []
    print(f"{'world':14s} {'outcome':11s} {'time s':>7s} {'ratio':>6s} {'pos RMS cm':>10s} {'pos max cm':>10s} "
          f"{'head RMS':>8s} {'1st/4th q cm':>12s} {'replans':>7s} {'hovers':>6s} {'RTF':>6s}")
    for label, world in worlds:
        r = fly_mission(world, world.start, world.goal, settings, seed=args.noise_seed).summary()
        r["label"] = label
        rows.append(r)
        print(f"{label:14s} {r['outcome']:11s} {r['flight_time_s']:7.1f} {r['length_ratio']:6.3f} "
              f"{r['slam_position_rms_m'] * 100:10.2f} {r['slam_position_max_m'] * 100:10.2f} {r['slam_heading_rms_deg']:8.3f} "
              f"{r['slam_position_rms_first_quarter_m'] * 100:5.2f}/{r['slam_position_rms_last_quarter_m'] * 100:5.2f} "
              f"{r['replans']:7d} {r['hovers']:6d} {r['real_time_factor']:6.1f}", flush=True)
    ok = [r for r in rows if r["outcome"] == "reached"]
    ratio = np.array([r["length_ratio"] for r in ok])
    shares = {k: float(np.mean([r["time_share"][k] for r in rows])) for k in rows[0]["time_share"]}
    summary = {
        "missions": len(rows),
        "outcomes": {o: sum(r["outcome"] == o for r in rows) for o in sorted({r["outcome"] for r in rows})},
        "reached_fraction": len(ok) / len(rows),
        "collisions": sum(r["outcome"] == "collision" for r in rows),
        "slam_position_rms_m": {"median": float(np.median([r["slam_position_rms_m"] for r in rows])),
                                "max": float(np.max([r["slam_position_rms_m"] for r in rows]))},
        "slam_position_max_m": float(np.max([r["slam_position_max_m"] for r in rows])),
        "slam_heading_rms_deg": {"median": float(np.median([r["slam_heading_rms_deg"] for r in rows])),
                                 "max": float(np.max([r["slam_heading_rms_deg"] for r in rows]))},
        "length_ratio": {q: float(np.percentile(ratio, p)) for q, p in (("p10", 10), ("median", 50), ("p90", 90), ("max", 100))} if len(ratio) else {},
        "real_time_factor": {"median": float(np.median([r["real_time_factor"] for r in rows])),
                             "min": float(np.min([r["real_time_factor"] for r in rows]))},
        "time_share": shares,
    }
    print(json.dumps(summary, indent=2))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"summary": summary, "missions": rows}, f, indent=1, default=str)


if __name__ == "__main__":
    main()
