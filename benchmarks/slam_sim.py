"""The SLAM accuracy figure of issue 3: a scripted flight of 2000 scans (2.5 cm apart)
through a generated office, Hokuyo defaults with 1.5 % range noise, each guess off the
truth by up to 0.2 m and 5 deg. Prints the errors against the simulator's truth as JSON.

    python benchmarks/slam_sim.py [--scans 2000] [--world-seed 0] [--seed 0] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from rotornav import LaserRangeFinder, Pose2
from rotornav.bench import lap_poses
from rotornav.slam.slam import Slam
from rotornav.world import generate


def run(scans: int, world_seed: int, seed: int) -> dict:
    world = generate("office", world_seed)
    poses = lap_poses(world, 0.025)
    poses = (poses * (scans // len(poses) + 1))[:scans]  # laps again when one lap is short
    laser, rng, slam = LaserRangeFinder(), np.random.default_rng(seed), Slam()
    slam.update(laser.scan(world, poses[0], rng), poses[0])  # the known start seeds the map
    pos, head = [], []
    t0 = time.perf_counter()
    for p in poses[1:]:
        r, a = 0.2 * math.sqrt(rng.random()), rng.uniform(-math.pi, math.pi)
        guess = Pose2(p.x + r * math.cos(a), p.y + r * math.sin(a), p.psi + math.radians(rng.uniform(-5, 5)))
        e = slam.update(laser.scan(world, p, rng), guess)
        d = p.between(e.pose)
        pos.append(math.hypot(d.x, d.y))
        head.append(abs(math.degrees(d.psi)))
    wall = time.perf_counter() - t0
    pos, head = np.array(pos), np.array(head)
    rms = lambda v: float(np.sqrt(np.mean(v**2)))  # noqa: E731
    times = np.array([e.time_s for e in slam.estimates[1:]]) * 1e3
    return {
        "world": world.name, "scans": scans, "seed": seed,
        "matched": int(sum(e.matched for e in slam.estimates)),
        "position_rms_m": rms(pos), "position_max_m": float(pos.max()),
        "heading_rms_deg": rms(head), "heading_max_deg": float(head.max()),
        "first_200_position_rms_m": rms(pos[:200]), "last_200_position_rms_m": rms(pos[-200:]),
        "first_200_heading_rms_deg": rms(head[:200]), "last_200_heading_rms_deg": rms(head[-200:]),
        "update_ms_median": float(np.median(times)), "update_ms_p95": float(np.percentile(times, 95)),
        "wall_time_s": wall,
    }


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scans", type=int, default=2000)
    ap.add_argument("--world-seed", type=int, default=0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="also write the result to this file")
    args = ap.parse_args()
    result = run(args.scans, args.world_seed, args.seed)
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
