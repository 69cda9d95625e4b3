"""A diagnostic of the mission's SLAM error: each flight twice, once as it is and once with
every matched scan drawn into the map at the vehicle's true pose instead of its estimate.

    python benchmarks/map_at_truth.py [--flights warehouse-6:0,maze-2:1,...] [--json FILE]

Everything else is the same: the scan is matched at the estimate, the match is fused with the
prediction, and the controller flies the estimate. Only where the hits land changes. Where the
error falls to a fraction of itself, it came from the map leaning with the estimate (an error
drawn into the map stays); where it does not, from the matches and the filter themselves.
This is a diagnostic, not a mode: no vehicle knows its true pose.
"""

from __future__ import annotations

import argparse
import contextlib
import json

from rotornav.config import Settings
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
    ap.add_argument("--flights", default=FLIGHTS, help="KIND-WORLDSEED:NOISESEED, comma separated")
    ap.add_argument("--json", help="also write the figures to this file")
    args = ap.parse_args()
    settings, rows = Settings(), []
    print(f"{'flight':16s} {'RMS cm':>7s} {'max cm':>7s} {'at truth: RMS':>14s} {'max':>6s}")
    for item in args.flights.split(","):
        spec, seed = item.rsplit(":", 1)
        kind, world_seed = spec.rsplit("-", 1)
        world = generate(kind, int(world_seed))
        flown = fly_mission(world, world.start, world.goal, settings, seed=int(seed)).summary()
        with map_at_truth():
            truth = fly_mission(world, world.start, world.goal, settings, seed=int(seed)).summary()
        row = {"flight": item, "rms_m": flown["slam_position_rms_m"], "max_m": flown["slam_position_max_m"],
               "rms_at_truth_m": truth["slam_position_rms_m"], "max_at_truth_m": truth["slam_position_max_m"]}
        rows.append(row)
        print(f"{item:16s} {row['rms_m'] * 100:7.2f} {row['max_m'] * 100:7.2f} {row['rms_at_truth_m'] * 100:14.2f} "
              f"{row['max_at_truth_m'] * 100:6.2f}", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
