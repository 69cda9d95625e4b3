"""A diagnostic of the mission's SLAM error: each flight twice, once as it is and once with
every matched scan drawn into the map at the vehicle's true pose instead of its estimate.

    python benchmarks/map_at_truth.py [--flights warehouse-6:0,maze-2:1,...|all] [--noise-seed 0] [--json FILE]

Everything else is the same: the scan is matched at the estimate, the match is fused with the
prediction, and the controller flies the estimate. Only where the hits land changes. Where the
error falls to a fraction of itself, it came from the map leaning with the estimate (an error
drawn into the map stays); where it does not, from the matches and the filter themselves.
This is a diagnostic, not a mode: no vehicle knows its true pose.

With the map at the truth nothing can drift, so the last quarter's error against the first's
there tells how much of the error's growth over a flight is the places the flight goes
(the start is known and mapped by twenty scans at rest; the end is seen once) and not drift.
``--flights all`` flies the 51 missions of benchmarks/missions.py with ``--noise-seed``.
"""

from __future__ import annotations

import argparse
import contextlib
import json

import numpy as np

from rotornav.config import WORLD_KINDS, Settings
from rotornav.mission import fly_mission
from rotornav.sim.simulator import Simulator
from rotornav.slam.slam import Slam
from rotornav.world import generate

FLIGHTS = "warehouse-6:0,warehouse-6:1,warehouse-2:0,warehouse-1:0,warehouse-4:0,maze-2:1,maze-9:0,office-1:0,dead-end-0:1"


@contextlib.contextmanager
def map_at_truth():
    """While active, Slam.update draws a scan into the map at the pose the simulator last
    scanned from (the truth), whatever the match or the filter said."""
    truth = {}
    scan, update = Simulator.scan, Slam.update

    def scan_remembering_the_pose(sim):
        truth["pose"] = sim.pose
        return scan(sim)

    def update_mapping_at_truth(slam, *args, **kwargs):
        integrate = slam.grid.integrate
        if not slam.grid.empty:  # the first scan seeds the map at the known start, the truth anyway
            slam.grid.integrate = lambda s, _pose: integrate(s, truth["pose"])
        try:
            return update(slam, *args, **kwargs)
        finally:
            slam.grid.integrate = integrate

    Simulator.scan, Slam.update = scan_remembering_the_pose, update_mapping_at_truth
    try:
        yield
    finally:
        Simulator.scan, Slam.update = scan, update


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--flights", default=FLIGHTS, help="KIND-WORLDSEED:NOISESEED, comma separated, or 'all'")
    ap.add_argument("--noise-seed", type=int, default=0, help="the noise seed of every flight with --flights all")
    ap.add_argument("--json", help="also write the figures to this file")
    args = ap.parse_args()
    if args.flights == "all":  # the default world, then every kind's seeds 0..9, as benchmarks/missions.py
        flights = [("default", "office", 0, args.noise_seed)] + [
            (f"{k}-{w}", k, w, args.noise_seed) for k in WORLD_KINDS for w in range(10)]
    else:
        flights = []
        for item in args.flights.split(","):
            spec, seed = item.rsplit(":", 1)
            kind, world_seed = spec.rsplit("-", 1)
            flights.append((item, kind, int(world_seed), int(seed)))
    settings, rows = Settings(), []
    print(f"{'flight':16s} {'RMS cm':>7s} {'max cm':>7s} {'1st/4th q':>11s} | {'at truth: RMS':>14s} {'max':>6s} {'1st/4th q':>11s}")
    for label, kind, world_seed, seed in flights:
        world = generate(kind, world_seed)
        flown = fly_mission(world, world.start, world.goal, settings, seed=seed).summary()
        with map_at_truth():
            truth = fly_mission(world, world.start, world.goal, settings, seed=seed).summary()
        row = {"flight": label, "noise_seed": seed}
        for prefix, r in (("", flown), ("at_truth_", truth)):
            row |= {f"{prefix}rms_m": r["slam_position_rms_m"], f"{prefix}max_m": r["slam_position_max_m"],
                    f"{prefix}first_quarter_m": r["slam_position_rms_first_quarter_m"],
                    f"{prefix}last_quarter_m": r["slam_position_rms_last_quarter_m"]}
        rows.append(row)
        q = lambda p: f"{row[p + 'first_quarter_m'] * 100:5.2f}/{row[p + 'last_quarter_m'] * 100:5.2f}"  # noqa: E731
        print(f"{label:16s} {row['rms_m'] * 100:7.2f} {row['max_m'] * 100:7.2f} {q('')} | "
              f"{row['at_truth_rms_m'] * 100:14.2f} {row['at_truth_max_m'] * 100:6.2f} {q('at_truth_')}", flush=True)
    summary = {}
    for prefix in ("", "at_truth_"):
        med = lambda k: float(np.median([r[prefix + k] for r in rows]))  # noqa: E731
        summary[prefix.rstrip("_") or "as_flown"] = {
            "rms_m_median": med("rms_m"), "max_m_max": float(max(r[prefix + "max_m"] for r in rows)),
            "first_quarter_m_median": med("first_quarter_m"), "last_quarter_m_median": med("last_quarter_m"),
            "last_quarter_not_above_first": sum(r[prefix + "last_quarter_m"] <= r[prefix + "first_quarter_m"] for r in rows)}
    summary["flights"] = len(rows)
    print(json.dumps(summary, indent=2))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"summary": summary, "flights": rows}, f, indent=1)


if __name__ == "__main__":
    main()
