"""Writing a figure: one PNG, written atomically, the figure closed."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from rotornav.files import write_bytes_atomic  # noqa: E402


def save_png(fig, path: str | Path, dpi: int = 110) -> Path:
    """Saves ``fig`` to ``path`` (whole or not at all) and closes it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return write_bytes_atomic(path, buf.getvalue())
