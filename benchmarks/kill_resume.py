"""Kill a campaign with SIGKILL at random moments, then resume it: every mission exactly once,
results equal to an uninterrupted run, and no worker left flying 5 s after each kill.

    python benchmarks/kill_resume.py [--kills 20] [--seed 0] [--out DIR]

The campaign: dead-end worlds 0..29 x noise seeds 0..9, flights of 10 s, 2 workers (300 missions,
about half a second each). Prints each kill (when, results on disk, workers alive 5 s later) and
the verdict; exits 1 on any failure.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rotornav.campaign import Campaign, comparable, read_results, run_campaign

WORLD_SEEDS, SEEDS, FLIGHT_S = list(range(30)), list(range(10)), 10


def children(pid: int) -> set[int]:
    """Every process below ``pid`` (Linux's /proc children lists, down the tree)."""
    found, todo = set(), [pid]
    while todo:
        for task in Path(f"/proc/{todo.pop()}/task").glob("*"):
            try:
                kids = {int(c) for c in (task / "children").read_text().split()}
            except OSError:
                continue
            todo += list(kids - found)
            found |= kids
    return found


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kills", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0, help="seed of the kill times")
    parser.add_argument("--out", type=Path, help="folder for the campaigns [a temporary one]")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    root = args.out or Path(tempfile.mkdtemp(prefix="kill_resume_"))
    out, results = root / "killed", root / "killed" / "results.jsonl"
    cmd = [sys.executable, "-m", "rotornav.cli", "campaign", "--out", str(out), "--worlds", "dead-end",
           "--world-seeds", ",".join(map(str, WORLD_SEEDS)), "--seeds", ",".join(map(str, SEEDS)),
           "--set", f"mission.max_time_s={FLIGHT_S}", "--workers", "2"]
    total, failures = len(WORLD_SEEDS) * len(SEEDS), []
    for k in range(args.kills):
        if results.exists() and len(read_results(results)) >= total:
            break
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wait_s = float(rng.uniform(2.0, 5.0))  # past the start-up (about 1.5 s), a few missions in
        time.sleep(wait_s)
        workers = children(proc.pid)
        proc.kill()
        proc.wait()
        time.sleep(5.0)
        left = [w for w in workers if alive(w)]
        done = len(read_results(results)) if results.exists() else 0
        print(f"kill {k + 1:2d} at {wait_s:4.1f} s: {done}/{total} results on disk, {len(workers)} workers, {len(left)} alive 5 s later")
        if left:
            failures.append(f"kill {k + 1}: workers {left} outlived their campaign")
    finished = subprocess.run(cmd, capture_output=True, text=True)
    if finished.returncode != 0:
        failures.append(f"the resume failed: {finished.stderr[-500:]}")
    kept = read_results(results)
    ids = [r["id"] for r in kept]
    if len(ids) != total or len(set(ids)) != total:
        failures.append(f"{len(ids)} records, {len(set(ids))} distinct, for {total} missions")
    whole = run_campaign(Campaign(["dead-end"], WORLD_SEEDS, SEEDS, {"mission.max_time_s": [FLIGHT_S]}), root / "whole", "local", 2)
    equal = sorted(json.dumps(comparable(r)) for r in kept) == sorted(json.dumps(comparable(r)) for r in whole)
    if not equal:
        failures.append("the resumed results differ from the uninterrupted run's")
    print(f"resumed: {len(ids)} records, {len(set(ids))} distinct missions of {total}; "
          f"equal to the uninterrupted run: {'yes' if equal else 'no'}")
    for f in failures:
        print("FAIL", f)
    raise SystemExit(1 if failures else 0)


if __name__ == "__main__":
    main()
