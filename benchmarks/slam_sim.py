"""The SLAM accuracy figure of issue 3: a scripted flight of 2000 scans (2.5 cm apart)
through a generated office, Hokuyo defaults with 1.5 % range noise, each guess off the
truth by up to 0.2 m and 5 deg. Prints the errors against the simulator's truth as JSON.

    python benchmarks/slam_sim.py [--scans 2000] [--world-seed 0] [--seed 0] [--json FILE]
"""

from __future__ import annotations

import argparse
import json

from rotornav.bench import slam_flight


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scans", type=int, default=2000)
    ap.add_argument("--world-seed", type=int, default=0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="also write the result to this file")
    args = ap.parse_args()
    result = slam_flight(args.scans, args.world_seed, args.seed)
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
