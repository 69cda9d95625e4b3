"""Draws a SLAM map (the grid's hit counts) with trajectories over it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rotornav.geometry import Pose2
from rotornav.viz import map_style as ms
from rotornav.viz.figure import save_png

DRAWN_CELLS = 900  # across the map's longer side: a cell drawn is a pixel or more, so a wall shows as a line


def map_bounds(grid, trajectories: dict[str, list[Pose2]], pad_m: float = 1.0) -> tuple[float, float, float, float]:
    """What a map figure shows: the trajectories and the cells hit, less the 0.5 % of hits
    farthest out (a stray long return would stretch the axes over empty space), plus ``pad_m``."""
    xs, ys = [], []
    if not grid.empty:
        pooled, x0, y0, cell = grid.pooled_counts(max(grid.cell_m, 0.1))
        rows, cols = np.nonzero(pooled >= grid.hit_threshold)
        if len(rows):
            xs += list(np.percentile(x0 + (cols + 0.5) * cell, [0.5, 99.5]))
            ys += list(np.percentile(y0 + (rows + 0.5) * cell, [0.5, 99.5]))
    for poses in trajectories.values():
        xs += [p.x for p in poses]
        ys += [p.y for p in poses]
    if not xs:
        return (-1.0, -1.0, 1.0, 1.0)
    return (min(xs) - pad_m, min(ys) - pad_m, max(xs) + pad_m, max(ys) + pad_m)


def draw_grid(ax, grid, bounds=None) -> None:
    """The cells at or over the grid's threshold, darker with more hits (log scale), each
    drawn cell the max of the grid's cells in it (thin walls stay whole)."""
    if grid.empty:
        return
    xmin, ymin, xmax, ymax = bounds or grid.bounds
    factor = max(1, round(max(xmax - xmin, ymax - ymin) / DRAWN_CELLS / grid.cell_m))
    pooled, x0, y0, cell = grid.pooled_counts(factor * grid.cell_m)
    ms.draw_hits(ax, pooled, x0, y0, cell, grid.hit_threshold)


def plot_map(grid, path: str | Path, trajectories: dict[str, list[Pose2]], title: str = "") -> Path:
    """Writes a PNG of the map with each named trajectory drawn over it: the first as the
    estimate (thin, dashed, dark), a second as the reference (a broad pale band)."""
    bounds = map_bounds(grid, trajectories)
    fig, axes = ms.panels(bounds, 1, width_in=9.0)
    ax = axes[0]
    draw_grid(ax, grid, bounds)
    kinds = ["map"]
    for kind, (name, poses) in zip(("estimated", "reference"), trajectories.items()):
        if poses:
            ms.draw_path(ax, [[p.x, p.y] for p in poses], kind)
            kinds.append(kind)
    ms.map_axes(ax, bounds, pad_m=0.0, title=title)
    ax.legend(handles=ms.legend_handles(kinds), loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3, fontsize=8,
              frameon=False)
    return save_png(fig, path)
