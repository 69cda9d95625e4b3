"""Draws a SLAM map (the grid's hit counts) with trajectories over it."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornav.geometry import Pose2  # noqa: E402
from rotornav.viz.figure import save_png  # noqa: E402


def draw_grid(ax, grid, resolution_m: float | None = None) -> None:
    """The cells at or over the grid's threshold, darker with more hits (log scale)."""
    if grid.empty:
        return
    # Max-pooled to the drawing resolution so thin walls stay visible.
    pooled, x0, y0, cell = grid.pooled_counts(resolution_m or max(grid.cell_m, 0.05))
    pooled = pooled.astype(float)
    shown = np.where(pooled >= grid.hit_threshold, np.log1p(pooled), np.nan)
    extent = (x0, x0 + pooled.shape[1] * cell, y0, y0 + pooled.shape[0] * cell)
    ax.imshow(shown, origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=np.nanmax(shown) if np.isfinite(shown).any() else 1,
              interpolation="nearest")


def plot_map(grid, path: str | Path, trajectories: dict[str, list[Pose2]], title: str = "") -> Path:
    """Writes a PNG of the map with each named trajectory drawn over it."""
    fig, ax = plt.subplots(figsize=(10, 9))
    draw_grid(ax, grid)
    styles = {0: dict(color="tab:red", lw=1.2), 1: dict(color="tab:blue", lw=1.0, ls="--")}
    for k, (name, poses) in enumerate(trajectories.items()):
        if poses:
            xy = np.array([[p.x, p.y] for p in poses])
            ax.plot(xy[:, 0], xy[:, 1], label=name, **styles.get(k, {}))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    if trajectories:
        ax.legend(loc="upper right", fontsize=8)
    return save_png(fig, path)
