"""Run folders: where a command's outputs go, written whole or not at all.

A command writes into a hidden folder beside its output folder (``make_run_dir``); when it
ends (``finish_run_dirs``), the folder moves into place whole, replacing the outputs of an
earlier run there (so none of them stays behind), or, when the command failed or was
stopped, it is kept beside it as ``NAME.incomplete``. An output folder that holds files
rotornav did not write is never replaced: the command refuses it before any work.
"""

from __future__ import annotations

import datetime as _dt
import os
import shutil
from pathlib import Path

MARKER = ".rotornav-run"  # in every folder rotornav wrote: what it may replace on a rerun
_pending: list[tuple[Path, Path, Path | None]] = []  # (being written, final place, runs/ root for its 'latest')


def _check_out(path: Path) -> None:
    """Refuses an --out that a run could not write or must not replace."""
    if path.exists() and not path.is_dir():
        raise ValueError(f"--out {path} exists and is not a folder")
    if path.is_dir() and any(path.iterdir()) and not (path / MARKER).exists():
        raise ValueError(f"--out {path} holds files rotornav did not write: choose a new or empty folder")
    parent = path.parent
    while not parent.exists():
        parent = parent.parent
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"--out {path}: cannot write in {parent} (permission denied)")
    here = Path.cwd()
    if path.absolute() == here or path.absolute() in here.parents:
        raise ValueError(f"--out {path} is the current folder or holds it: choose a folder inside it")


def make_run_dir(out: str | Path | None, label: str, root: str | Path = "runs") -> Path:
    """The folder a command writes into, to be moved to ``out`` (or, without one, to a new
    dated folder ``root/YYYY-MM-DD_HHMMSS_label``, with ``root/latest`` pointing at it) by
    ``finish_run_dirs``. Raises ValueError naming --out when it cannot be used."""
    latest_root = None
    if out is not None:
        final = Path(out)
        _check_out(final)
    else:
        latest_root = Path(root)
        stamp = _dt.datetime.now().strftime("%Y-%m-%d_%H%M%S")
        final, n = latest_root / f"{stamp}_{label}", 1
        while final.exists():  # two runs in the same second
            n += 1
            final = latest_root / f"{stamp}_{label}_{n}"
        _check_out(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    _keep_orphans(final)
    work = final.parent / f".{final.name}.writing-{os.getpid()}"
    if work.exists():
        shutil.rmtree(work)
    work.mkdir()
    (work / MARKER).write_text("written by rotornav\n")
    _pending.append((work, final, latest_root))
    return work


def _keep_orphans(final: Path) -> None:
    """A folder a killed run was writing (its process is gone: kill -9, a power cut) is kept
    as NAME.incomplete, as a failed run's is, instead of lying hidden beside NAME forever."""
    for orphan in final.parent.glob(f".{final.name}.writing-*"):
        pid = orphan.name.rsplit("-", 1)[-1]
        if not pid.isdigit() or Path(f"/proc/{pid}").exists() or not (orphan / MARKER).exists():
            continue  # still being written (or not one of ours)
        kept = final.with_name(final.name + ".incomplete")
        if kept.exists():
            shutil.rmtree(kept)
        os.replace(orphan, kept)


def final_place(work: Path) -> Path:
    """Where the folder ``work`` (from make_run_dir) goes when its command completes."""
    return next((final for w, final, _ in _pending if w == work), work)


def finish_run_dirs(complete: bool) -> list[Path]:
    """Moves each folder begun by make_run_dir into place (``complete``), or beside it as
    NAME.incomplete; returns where they went."""
    placed = []
    while _pending:
        work, final, latest_root = _pending.pop()
        if not work.exists():
            continue
        target = final if complete else final.with_name(final.name + ".incomplete")
        old = None
        if target.exists():  # an earlier run's outputs (checked to be rotornav's): out of the way first
            old = target.with_name(f".{target.name}.old-{os.getpid()}")
            os.replace(target, old)
        os.replace(work, target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        if complete and latest_root is not None:
            latest, tmp = latest_root / "latest", latest_root / f".latest.{os.getpid()}"
            tmp.unlink(missing_ok=True)
            tmp.symlink_to(target.name)
            os.replace(tmp, latest)  # atomic: latest always points at a whole folder
        placed.append(target)
    return placed
