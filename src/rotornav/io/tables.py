"""Tables of named columns as CSV files (a header row, then one row per sample)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from rotornav.files import write_text_atomic


def write_csv(path: str | Path, columns: dict[str, np.ndarray], units: dict[str, str] | None = None) -> Path:
    """Writes equal-length columns as CSV, atomically; floats with 9 significant digits. A
    column with a unit in ``units`` is headed ``name_unit`` (``x`` in m: ``x_m``; mps is m/s)."""
    lengths = {len(v) for v in columns.values()}
    if len(lengths) != 1:
        raise ValueError(f"columns differ in length: {sorted(lengths)}")
    units = units or {}
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([f"{name}_{units[name]}" if name in units and not name.endswith(f"_{units[name]}") else name
                     for name in columns])
    for row in zip(*columns.values()):
        writer.writerow([f"{v:.9g}" if isinstance(v, (float, np.floating)) else v for v in row])
    return write_text_atomic(path, buf.getvalue())


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """The numeric columns of a CSV written by :func:`write_csv`."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file, expected a header row")
    header, body = rows[0], rows[1:]
    data = np.array(body, dtype=float) if body else np.zeros((0, len(header)))
    return {name: data[:, i] for i, name in enumerate(header)}
