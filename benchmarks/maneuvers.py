"""The manoeuvre figures of issue 5: both ADS-33 manoeuvres flown by inverse simulation on
the nonlinear model, for each model the inverse simulation can integrate, without
disturbances and in the paper's gusts and command noise over several seeds.

    python benchmarks/maneuvers.py [--seeds 10] [--json FILE]

Prints one line per case (median over the seeds where there are disturbances) and a JSON
summary with every run's metrics.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from rotornav.config import Settings
from rotornav.control import InverseSimulation
from rotornav.maneuvers import MANEUVERS, fly, metrics, trajectory


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--json", help="also write every run's metrics to this file")
    args = ap.parse_args()
    cases = [("calm", 0.0, 0.0, [0]), ("gusts 0.2 m/s, noise 2 %", 0.2, 0.02, list(range(1, args.seeds + 1))),
             ("gusts 0.2 m/s, noise 0.5 deg", 0.2, 0.0, list(range(1, args.seeds + 1)))]
    runs = []
    print(f"{'model':12s} {'case':30s} {'manoeuvre':10s} {'pos RMS cm':>10s} {'pos max cm':>10s} "
          f"{'head RMS':>9s} {'head max':>9s} {'alt.':>5s} {'ADS-33 met':>11s}")
    for model in ("linear-aero", "linear", "nonlinear"):
        for label, wind, noise, seeds in cases:
            settings = Settings()
            settings.control.model = model
            settings.maneuver.wind_sigma_mps, settings.maneuver.command_noise = wind, noise
            settings.maneuver.command_noise_deg = 0.5 if "deg" in label else 0.0
            controller = InverseSimulation(settings.vehicle, settings.control)
            for name in MANEUVERS:
                traj = trajectory(name, settings)
                ms = [metrics(fly(traj, settings, np.random.default_rng(s), controller), settings) for s in seeds]
                runs += [{"model": model, "case": label, "seed": s, **m} for s, m in zip(seeds, ms)]
                med = lambda key: float(np.median([m[key] for m in ms]))  # noqa: E731
                alt = max(max(m["control_alternations"].values()) for m in ms)
                met = sum(m["ads33_met"] for m in ms)
                print(f"{model:12s} {label:30s} {name:10s} {med('position_rms_m') * 100:10.2f} "
                      f"{med('position_max_m') * 100:10.2f} {med('heading_rms_deg'):9.2f} {med('heading_max_deg'):9.2f} "
                      f"{alt:5d} {met:>6d} / {len(ms):<3d}", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(runs, f, indent=1, default=str)


if __name__ == "__main__":
    main()
