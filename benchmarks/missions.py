"""The mission benchmark of the real-buildings issue: full missions (SLAM, planner, inverse
simulation, the disturbed helicopter) with the default settings, on a mix of worlds:

- generated: each generator x world seeds 0..seeds-1 (walls with two faces, doors of 0.8 to
  1.2 m, furniture);
- map file: the same buildings written as map_server files and flown back from them, with
  the generator's start and goal (a twin of each generated world);
- log: the walls the shared logs (intel, aces, mit-csail) saw at their reference poses, with
  the start and goal `rotornav world LOG` gives them (skipped when ../shared/data is absent).

    python benchmarks/missions.py [--seeds 10] [--kinds office,maze,...] [--noise-seed 0]
                                  [--only generated,file,log] [--jobs 2] [--json FILE]

Prints one row per flight, the map-file twins' SLAM RMS ratio (geometric mean and its
standard error) and a summary with the issue's targets. --json writes every row and the
summary (atomically; a run with the same file resumes, skipping the flights it holds).
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from rotornav.config import WORLD_KINDS, Settings
from rotornav.files import write_text_atomic
from rotornav.mission import fly_mission
from rotornav.world import generate, load, write_world_map

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "slam"
LOGS = ("intel", "aces", "mit-csail")


def build_world(label: str, folder: str):
    """The world of one row: 'kind-seed' (generated), 'file:kind-seed' (its map-file twin)
    or 'log:name'."""
    settings = Settings()
    if label.startswith("log:"):
        from rotornav.io.logs import open_log
        from rotornav.world import world_from_log

        name = label[4:]
        log = open_log(DATA / f"{name}-corrected.log.gz")
        return world_from_log([r.scan for r in log], [r.reference for r in log], settings.vehicle.radius_m,
                              settings.world.log_cell_m, settings.world.log_min_hits, name,
                              settings.world.map_straighten_px)
    source = label.removeprefix("file:")
    kind, seed = source.rsplit("-", 1)
    world = generate(kind, int(seed), settings.vehicle.radius_m)
    if label.startswith("file:"):
        path = write_world_map(world, Path(folder) / f"{source}.yaml", settings.world.map_resolution_m)
        world = load(path).with_endpoints(world.start, world.goal)
    return world


def fly(label: str, noise_seed: int, folder: str) -> dict:
    world = build_world(label, folder)
    r = fly_mission(world, world.start, world.goal, Settings(), seed=noise_seed).summary()
    r["label"] = label
    r["kind"] = "log" if label.startswith("log:") else "file" if label.startswith("file:") else "generated"
    return r


def row(r: dict) -> str:
    return (f"{r['label']:20s} {r['outcome']:11s} {r['flight_time_s']:7.1f} {r['length_ratio']:6.3f} "
            f"{r['slam_position_rms_m'] * 100:10.2f} {r['slam_position_max_m'] * 100:10.2f} {r['slam_heading_rms_deg']:8.3f} "
            f"{r['replans']:7d} {r['real_time_factor']:6.1f}")


def twin_ratio(rows: list[dict]) -> dict:
    """SLAM RMS of each map-file world over its generated twin's: geometric mean and its
    standard error (from the logs' spread), over the pairs that both have."""
    by = {r["label"]: r for r in rows}
    logs = [math.log(by[f"file:{lab}"]["slam_position_rms_m"] / by[lab]["slam_position_rms_m"])
            for lab in by if not lab.startswith(("file:", "log:")) and f"file:{lab}" in by]
    if len(logs) < 2:
        return {}
    g = math.exp(float(np.mean(logs)))
    return {"pairs": len(logs), "geometric_mean": g, "standard_error": g * float(np.std(logs, ddof=1)) / math.sqrt(len(logs))}


def summarise(rows: list[dict]) -> dict:
    pos = np.array([r["slam_position_rms_m"] for r in rows])
    big = np.array([r["slam_position_max_m"] for r in rows])
    gen_ok = [r["length_ratio"] for r in rows if r["kind"] == "generated" and r["outcome"] == "reached"]
    connected = [r for r in rows if r.get("optimal_length_m") is not None and math.isfinite(r.get("optimal_length_m") or math.nan)]
    return {
        "flights": len(rows),
        "by_kind": {k: {o: sum(r["outcome"] == o for r in rows if r["kind"] == k) for o in sorted({r["outcome"] for r in rows})}
                    for k in ("generated", "file", "log")},
        "reached_of_connected": sum(r["outcome"] == "reached" for r in connected) / max(1, len(connected)),
        "collisions": [r["label"] for r in rows if r["outcome"] == "collision"],
        "unreachable_but_connected": [r["label"] for r in connected if r["outcome"] == "unreachable"],
        "slam_position_rms_cm": {"median": float(np.median(pos)) * 100, "p95": float(np.percentile(pos, 95)) * 100},
        "largest_error_at_most_10cm_share": float(np.mean(big <= 0.10)),
        "slam_heading_rms_deg_median": float(np.median([r["slam_heading_rms_deg"] for r in rows])),
        "length_ratio_generated_median": float(np.median(gen_ok)) if gen_ok else None,
        "real_time_factor_min": float(np.min([r["real_time_factor"] for r in rows])),
        "map_file_twin_ratio": twin_ratio(rows),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=10, help="world seeds 0..N-1 of each generator")
    ap.add_argument("--kinds", default=",".join(WORLD_KINDS))
    ap.add_argument("--noise-seed", type=int, default=0, help="the flights' seed (wind, command and laser noise)")
    ap.add_argument("--only", default="generated,file,log", help="which world kinds to fly: generated, file, log")
    ap.add_argument("--jobs", type=int, default=2, help="flights flown at once")
    ap.add_argument("--json", help="write every row and the summary to this file; resumes from it")
    args = ap.parse_args()
    only = set(args.only.split(","))
    if only - {"generated", "file", "log"}:
        ap.error(f"--only takes generated, file and log, got {args.only}")
    generated = [f"{k}-{s}" for k in args.kinds.split(",") for s in range(args.seeds)]
    labels = (generated if "generated" in only else []) + ([f"file:{g}" for g in generated] if "file" in only else [])
    if "log" in only:
        if DATA.exists():
            labels += [f"log:{name}" for name in LOGS]
        else:
            print(f"no shared logs at {DATA}: the log worlds are skipped")
    done: dict[str, dict] = {}
    if args.json and Path(args.json).exists():
        done = {r["label"]: r for r in json.loads(Path(args.json).read_text())["flights"]}
        print(f"resuming: {len(done)} of {len(labels)} flights already in {args.json}")
    print(f"{'world':20s} {'outcome':11s} {'time s':>7s} {'ratio':>6s} {'pos RMS cm':>10s} {'pos max cm':>10s} "
          f"{'head RMS':>8s} {'replans':>7s} {'RTF':>6s}")
    rows = [done[lab] for lab in labels if lab in done]
    for r in rows:
        print(row(r))
    todo = [lab for lab in labels if lab not in done]
    with tempfile.TemporaryDirectory() as folder, ProcessPoolExecutor(args.jobs) as pool:
        for r in pool.map(fly, todo, [args.noise_seed] * len(todo), [folder] * len(todo)):
            rows.append(r)
            print(row(r), flush=True)
            if args.json:
                write_text_atomic(Path(args.json), json.dumps({"flights": rows}, indent=1, default=str))
    summary = summarise(rows)
    print(json.dumps(summary, indent=2))
    if args.json:
        write_text_atomic(Path(args.json), json.dumps({"summary": summary, "flights": rows}, indent=1, default=str))


if __name__ == "__main__":
    main()
