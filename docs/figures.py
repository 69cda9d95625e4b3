"""Regenerates every figure in docs/ (and so the README's), each from the command and seed
written beside it here. The commands are the ones the README and docs/ show; each runs into a scratch
folder and its PNG is copied into docs/ under the figure's name.

    python docs/figures.py                 # every figure (about 10 minutes on 2 cores)
    python docs/figures.py --only fly_office,world_office
    python docs/figures.py --check         # each command in a short form, nothing copied (CI)
    python docs/figures.py --list

Figures from the shared logs are skipped, saying so, when ../shared/data is absent.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
LOGS = ROOT.parent / "shared" / "data" / "slam"


@dataclass(frozen=True)
class Figures:
    """Figures made by one run: the commands (``{out}`` is the scratch folder, ``{log}`` the
    simulated log, ``{data}`` the shared logs), the PNGs they write there by figure name, and
    a short form of the commands for --check ([]: the commands themselves)."""

    commands: list[list[str]]
    outputs: dict[str, str]
    check: list[list[str]] = field(default_factory=list)
    needs_data: bool = False


ROTORNAV = [sys.executable, "-m", "rotornav.cli"]
CAMPAIGN = ["--worlds", "office,maze,warehouse,pillars,dead-end", "--world-seeds", "0..4", "--seeds", "0,1",
            "--set", "mission.wind_sigma_mps=0.1,0.3"]
SLAM_SIM = [sys.executable, str(ROOT / "benchmarks" / "slam_sim.py")]

FIGURES = [
    Figures([[*ROTORNAV, "fly", "--out", "{out}"]], {"fly_office": "flight.png", "fly_office_errors": "errors.png"}),
    Figures([[*ROTORNAV, "world", "office", "--out", "{out}/office"],
             [*ROTORNAV, "fly", "--world", "{out}/office/world.yaml", "--out", "{out}/fly"]],
            {"world_office": "office/world.png", "fly_office_map_file": "fly/flight.png"}),
    Figures([[*ROTORNAV, "plan", "--world", "dead-end", "--explore", "--out", "{out}"]], {"explore_dead_end": "explore.png"}),
    Figures([[*ROTORNAV, "maneuver", "slalom", "--out", "{out}"]], {"maneuver_slalom": "maneuver.png"}),
    Figures([[*ROTORNAV, "maneuver", "pirouette", "--wind", "0.2", "--command-noise", "0.02", "--seed", "0", "--out", "{out}"]],
            {"maneuver_pirouette": "maneuver.png"}),
    Figures([[*ROTORNAV, "campaign", "--out", "{out}", *CAMPAIGN]],
            {"campaign_success": "success.png", "campaign_errors": "errors.png"},
            check=[[*ROTORNAV, "campaign", "--out", "{out}", "--worlds", "maze", "--world-seeds", "0", "--seeds", "0",
                    "--set", "mission.wind_sigma_mps=0.1,0.3"]]),
    Figures([[*SLAM_SIM, "--preflight", "20", "--anchor-rest-scans", "--plot", "{out}/drift.png"]], {"slam_drift": "drift.png"},
            check=[[*SLAM_SIM, "--scans", "200", "--plot", "{out}/drift.png"]]),
    Figures([[*ROTORNAV, "slam", "{data}/mit-csail-corrected.log.gz", "--out", "{out}"]], {"slam_mit_csail": "map.png"},
            needs_data=True),
    Figures([[*ROTORNAV, "slam", "{data}/intel-corrected.log.gz", "--out", "{out}/slam"],
             [*ROTORNAV, "world", "{data}/intel-corrected.log.gz", "--out", "{out}/world"]],
            {"slam_intel": "slam/map.png", "world_intel": "world/world.png"},
            check=[[*ROTORNAV, "world", "{data}/intel-corrected.log.gz", "--out", "{out}/world"]], needs_data=True),
    Figures([[*ROTORNAV, "slam", f"{{data}}/{name}-corrected.log.gz", "--submaps", "30", "--out", f"{{out}}/{name}"]
             for name in ("intel", "aces", "mit-csail")],
            {"slam_intel_graph": "intel/map.png", "slam_aces_graph": "aces/map.png", "slam_mit_csail_graph": "mit-csail/map.png"},
            check=[[*ROTORNAV, "slam", "{log}", "--submaps", "30", "--out", "{out}/simulated"]],
            needs_data=True),
]


def simulated_log(path: Path) -> Path:
    """The simulated CARMEN log that --check runs global SLAM on without the shared data: 400 scans 5 cm apart along a lap
    of the default office (seed 0), a 181-beam, 180 deg laser with 3 mm noise (noise seed 0),
    the true poses as the reference."""
    import numpy as np

    from rotornav.bench import lap_poses
    from rotornav.io.carmen import write_carmen
    from rotornav.io.laser_log import LogRecord
    from rotornav.sensors.laser import LaserRangeFinder
    from rotornav.world import generate

    world = generate("office", 0)
    laser = LaserRangeFinder(fov_deg=180, increment_deg=1.0, range_noise=0.003)
    rng = np.random.default_rng(0)
    poses = lap_poses(world, 0.05)[:400]
    return write_carmen(path, [LogRecord(laser.scan(world, p, rng, stamp=0.1 * k), p) for k, p in enumerate(poses)])


def make(job: Figures, check: bool, scratch: Path) -> str:
    """Runs a job's commands in a folder of ``scratch``; copies its PNGs into docs/ unless checking."""
    if job.needs_data and not LOGS.is_dir():
        return f"skipped: {LOGS} is absent"
    out = scratch / "-".join(job.outputs)
    out.mkdir(parents=True)
    log = scratch / "office-lap.log"
    if "{log}" in str(job.commands + job.check) and not log.exists():
        simulated_log(log)
    for command in (job.check or job.commands) if check else job.commands:
        argv = [a.format(out=out, log=log, data=LOGS) for a in command]
        done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
        if done.returncode not in (0, 1):  # 1: a flight that did not reach its goal still draws its figure
            raise SystemExit(f"{' '.join(argv)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    said = []
    for name, made in job.outputs.items():
        if check and job.check:
            continue  # the short form writes what it writes; that it ran is the check
        if not (out / made).exists():
            raise SystemExit(f"{name}: {out / made} was not written")
        if not check:
            shutil.copyfile(out / made, DOCS / f"{name}.png")
        said.append(f"docs/{name}.png" if not check else name)
    return ("wrote " if not check else "ran ") + (", ".join(said) or "the short form")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", help="comma-separated figure names")
    parser.add_argument("--check", action="store_true", help="run each command in a short form; copy nothing")
    parser.add_argument("--list", action="store_true", help="print each figure and its commands")
    args = parser.parse_args()
    chosen = FIGURES
    if args.only:
        names = set(args.only.split(","))
        unknown = names - {n for job in FIGURES for n in job.outputs}
        if unknown:
            parser.error(f"unknown figure(s) {', '.join(sorted(unknown))}; see --list")
        chosen = [job for job in FIGURES if names & set(job.outputs)]
    if args.list:
        for job in chosen:
            shown = ["rotornav " + " ".join(c[3:]) if c[:3] == ROTORNAV else "python " + " ".join(c[1:]) for c in job.commands]
            print(", ".join(f"{n}.png" for n in job.outputs) + "\n    " + "\n    ".join(shown))
        return
    with tempfile.TemporaryDirectory() as tmp:
        for job in chosen:
            t0 = time.perf_counter()
            print(f"{', '.join(job.outputs)}: {make(job, args.check, Path(tmp))} ({time.perf_counter() - t0:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
