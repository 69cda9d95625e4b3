"""Run folders: where a command's outputs go when the user names none."""

from __future__ import annotations

import datetime as _dt
import os
from pathlib import Path


def make_run_dir(out: str | Path | None, label: str, root: str | Path = "runs") -> Path:
    """``out`` created if given; otherwise a new dated folder ``root/YYYY-MM-DD_HHMMSS_label``
    with ``root/latest`` pointing at it."""
    if out is not None:
        path = Path(out)
        if path.exists() and not path.is_dir():
            raise ValueError(f"--out {path} exists and is not a folder")
        path.mkdir(parents=True, exist_ok=True)
        return path
    root = Path(root)
    stamp = _dt.datetime.now().strftime("%Y-%m-%d_%H%M%S")
    path = root / f"{stamp}_{label}"
    n = 1
    while path.exists():  # two runs in the same second
        n += 1
        path = root / f"{stamp}_{label}_{n}"
    path.mkdir(parents=True)
    latest = root / "latest"
    tmp = root / f".latest.{os.getpid()}"
    tmp.unlink(missing_ok=True)
    tmp.symlink_to(path.name)
    os.replace(tmp, latest)  # atomic: latest always points at a whole folder
    return path
