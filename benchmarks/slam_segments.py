"""How often SLAM on the recorded logs holds on, with each failure's cost kept local.

    python benchmarks/slam_segments.py [--length 60] [--every 30] [--set KEY=VALUE ...] [--json FILE]

A run over a whole log ends in whatever its first unrecoverable failure leaves (a wrong
match that enters the map spoils every later one), so its matched share swings with
small changes. Here SLAM restarts every ``--every`` scans from the reference pose (the
recorded-log preset, laser only) and runs ``--length`` scans; over all those segments it
counts the scans matched and the consecutive relations that agree with the reference
poses within 10 cm and 2 deg. ``--set slam.predict_max_scale=1000`` and the like compare
settings (dotted keys into the settings, as in ``rotornav config``).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
from pathlib import Path

import numpy as np

from rotornav.campaign import nested_setting, parse_sets
from rotornav.config import Settings, merged, settings_from_dict
from rotornav.io.logs import LaserLog, open_log
from rotornav.config import read_preset
from rotornav.replay import replay

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "slam"
LOGS = ["intel", "aces", "mit-csail"]


def _settings(overrides: list[str]) -> Settings:
    """The recorded-log preset with KEY=VALUE overrides (as the campaign's --set reads them)."""
    tree = read_preset("recorded-log")
    for key, values in parse_sets(overrides).items():
        tree = merged(tree, nested_setting(key, values[0]))
    return settings_from_dict(tree, "--set")


def segments(name: str, settings: Settings, length: int, every: int) -> dict:
    log = open_log(DATA / f"{name}-corrected.log.gz")
    # Each segment is a log of its own for replay, seeded at its first reference pose, with
    # no map restarts inside it.
    settings = settings.model_copy(update={"slam": settings.slam.model_copy(update={"restart_after": 0})})
    matched, good, starts = [], [], list(range(0, len(log) - length, every))
    for s in starts:
        part = LaserLog(log.path, log.records[s:s + length], stamps_usable=log.stamps_usable)
        estimates, refs = replay(part, settings).estimates, [r.reference for r in part]
        for k in range(1, length):
            matched.append(estimates[k].matched)
            d, r = estimates[k - 1].pose.between(estimates[k].pose), refs[k - 1].between(refs[k])
            turn = math.degrees(math.remainder(d.psi - r.psi, 2 * math.pi))
            good.append(math.hypot(d.x - r.x, d.y - r.y) < 0.1 and abs(turn) < 2.0)
    return {"segments": len(starts), "scans": len(matched), "matched_fraction": float(np.mean(matched)),
            "good_relation_fraction": float(np.mean(good))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--length", type=int, default=60, help="scans per segment")
    ap.add_argument("--every", type=int, default=30, help="a segment starts every this many scans")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a settings override (repeatable)")
    ap.add_argument("--json", help="also write the result to this file")
    args = ap.parse_args()
    if not DATA.is_dir():
        raise SystemExit(f"no recorded logs at {DATA}")
    settings = _settings(args.set)
    result = {"length": args.length, "every": args.every, "overrides": args.set, "logs": {}}
    for name in LOGS:
        r = result["logs"][name] = segments(name, settings, args.length, args.every)
        print(f"{name:10s} {r['segments']:3d} segments  matched {100 * r['matched_fraction']:5.1f} %  "
              f"relations within 10 cm and 2 deg {100 * r['good_relation_fraction']:5.1f} %", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
