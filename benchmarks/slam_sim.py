"""The SLAM accuracy figure of issue 3: a scripted flight of 2000 scans (2.5 cm apart)
through a generated office, Hokuyo defaults with 1.5 % range noise, each guess off the
truth by up to 0.2 m and 5 deg. Prints the errors against the simulator's truth as JSON.

One flight is one draw of the laser's noise, and flights differ by several times with the
draw (the map's heading is set by the first matches against a map of one scan), so
``--seeds N`` flies noise seeds 0..N-1 and adds the distribution over them.

    python benchmarks/slam_sim.py [--scans 2000] [--world-seed 0] [--seed 0] [--seeds N]
                                  [--preflight N [--anchor-rest-scans]] [--map-at-truth] [--submaps N]
                                  [--plot FILE] [--jobs 2] [--json FILE]

``--map-at-truth`` is a diagnostic: each matched scan enters the map at its true pose, so the
map cannot drift, and what error is left is the matches' own (the same noise seed draws the
same scans and guesses, so a flight and its map-at-truth twin pair). ``--plot FILE`` flies one
flight and its twin and draws both errors along the flight, and the offset the map's own
error adds (the flight's error less the twin's, averaged over 200 scans), to FILE (PNG).
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from functools import partial

import numpy as np

from rotornav.bench import slam_flight
from rotornav.config import SlamSettings
from rotornav.viz.drift_plot import drift_figure, map_offset_m


def spread(rows: list[dict], key: str) -> dict:
    """Median, 90th percentile and max of one figure over the flights."""
    v = np.array([r[key] for r in rows])
    return {"median": float(np.median(v)), "p90": float(np.percentile(v, 90)), "max": float(v.max())}


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scans", type=int, default=2000)
    ap.add_argument("--world-seed", type=int, default=0)
    ap.add_argument("--seed", type=int, default=0, help="the noise seed of a single flight")
    ap.add_argument("--seeds", type=int, default=0, help="fly noise seeds 0..N-1 instead and report their distribution")
    ap.add_argument("--preflight", type=int, default=0, help="scans taken at rest at the start pose before the flight, as the mission takes them (0: the first scan alone seeds the map)")
    ap.add_argument("--anchor-rest-scans", action="store_true", help="the preflight scans join the re-anchoring (slam.anchor_rest_scans)")
    ap.add_argument("--map-at-truth", action="store_true", help="diagnostic: matched scans enter the map at their true poses (no drift possible; no re-anchoring)")
    ap.add_argument("--plot", help="one flight and its map-at-truth twin: draw their errors along the flight to this PNG")
    ap.add_argument("--submaps", type=int, default=0, help="global SLAM: scans in each submap, with closures and the pose graph (0: the paper's one map)")
    ap.add_argument("--jobs", type=int, default=2, help="processes for --seeds")
    ap.add_argument("--json", help="also write the result to this file")
    args = ap.parse_args()
    settings = SlamSettings(anchor_rest_scans=args.anchor_rest_scans)
    settings = settings.model_copy(update={"graph": settings.graph.model_copy(update={"submap_scans": args.submaps})})
    if args.plot and (args.seeds > 0 or args.map_at_truth):
        ap.error("--plot flies one flight and its twin: leave out --seeds and --map-at-truth")
    if args.plot:
        fly = partial(slam_flight, args.scans, args.world_seed, args.seed, settings, args.preflight, per_scan=True)
        with ProcessPoolExecutor(2) as pool:
            flown, twin = pool.map(fly, (False, True))
        drift_figure(flown, twin, args.plot)
        offset = map_offset_m(flown, twin, 200)
        result = {"flown": {k: v for k, v in flown.items() if k != "per_scan"},
                  "map_at_truth": {k: v for k, v in twin.items() if k != "per_scan"},
                  "map_offset_first_200_m": float(offset[199]), "map_offset_last_200_m": float(offset[-1])}
        print(f"wrote {args.plot}", flush=True)
    elif args.seeds <= 0:
        result = slam_flight(args.scans, args.world_seed, args.seed, settings, args.preflight, args.map_at_truth)
    else:
        fly = partial(slam_flight, args.scans, args.world_seed, settings=settings, preflight_scans=args.preflight,
                      map_at_truth=args.map_at_truth)
        with ProcessPoolExecutor(max(1, args.jobs)) as pool:
            rows = list(pool.map(fly, range(args.seeds)))
        for r in rows:
            print(f"seed {r['seed']:3d}: position RMS {100 * r['position_rms_m']:5.2f} cm (max {100 * r['position_max_m']:5.1f}), "
                  f"heading RMS {r['heading_rms_deg']:.3f} deg, first/last 200 {100 * r['first_200_position_rms_m']:.2f}"
                  f"/{100 * r['last_200_position_rms_m']:.2f} cm, {r['matched']}/{r['scans']} matched", flush=True)
        keys = ("position_rms_m", "position_max_m", "heading_rms_deg", "first_200_position_rms_m",
                "last_200_position_rms_m", "update_ms_median")
        result = {"world_seed": args.world_seed, "scans": args.scans, "seeds": args.seeds, "preflight_scans": args.preflight, "anchor_rest_scans": args.anchor_rest_scans,
                  "map_at_truth": args.map_at_truth,
                  "spread": {k: spread(rows, k) for k in keys},
                  "last_200_not_above_first_200": int(sum(r["last_200_position_rms_m"] <= r["first_200_position_rms_m"] for r in rows)),
                  "flights": rows}
    text = json.dumps(result, indent=2)
    print(text if args.seeds <= 0 else json.dumps({k: v for k, v in result.items() if k != "flights"}, indent=2))
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
