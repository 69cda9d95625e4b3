"""How every map figure draws its layers, so that they all read alike: the true walls, the
SLAM map, the plans, the paths, the rotor disc, start and goal, in metres, with one legend
that names each layer shown."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

# One style per layer. The true path is a broad pale band and the estimate a thin dark dashed
# line on it, so that both show where they lie on top of each other (centimetres apart).
STYLES: dict[str, dict] = {
    "walls": dict(color="0.70", lw=0.9),
    "astar": dict(color="tab:blue", marker=".", ms=2.5, ls="none"),
    "field": dict(color="tab:red", lw=1.4),
    "true": dict(color="tab:green", lw=4.0, alpha=0.45, solid_capstyle="round"),
    "estimated": dict(color="k", lw=0.9, ls=(0, (4, 2))),
    "reference": dict(color="tab:green", lw=3.0, alpha=0.5),
    "waypoint": dict(marker="o", mfc="none", color="tab:red", ms=7, ls="none"),
}
LABELS: dict[str, str] = {
    "walls": "true walls", "map": "SLAM map (cells hit, darker: more hits)", "astar": "A* cells",
    "field": "potential-field path", "true": "true path", "estimated": "estimated path (SLAM)",
    "reference": "reference path (the log's)", "waypoint": "intermediate goal", "disc": "rotor disc", "start": "start",
    "goal": "goal",
}
MAP_CMAP = "Greys"


def draw_walls(ax, world) -> None:
    """The true walls, as thin light lines under everything else."""
    ax.add_collection(LineCollection(world.segments.reshape(-1, 2, 2), colors=STYLES["walls"]["color"],
                                     linewidths=STYLES["walls"]["lw"], zorder=1))


def draw_hits(ax, counts: np.ndarray, x0: float, y0: float, cell_m: float, threshold: int = 1) -> None:
    """A hit-count map (rows along y from ``y0``, columns along x from ``x0``, m): the cells hit
    at least ``threshold`` times, grey to black with the log of their hits, so that a wall
    is a dark line and the range noise around it a pale fringe."""
    counts = np.asarray(counts, dtype=float)
    shown = np.where(counts >= threshold, np.log1p(counts), np.nan)
    if not np.isfinite(shown).any():
        return
    top = max(float(np.nanpercentile(shown, 95)), 1e-9)
    extent = (x0, x0 + counts.shape[1] * cell_m, y0, y0 + counts.shape[0] * cell_m)
    # The scale starts below zero: a cell hit just often enough is already mid-grey, plainly a wall.
    ax.imshow(shown, origin="lower", extent=extent, cmap=MAP_CMAP, vmin=-0.8 * top, vmax=top,
              interpolation="nearest", zorder=2)


def draw_path(ax, xy, kind: str) -> None:
    """A path (n x 2, m) in the style of ``kind`` (astar, field, true, estimated, reference)."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(xy):
        ax.plot(xy[:, 0], xy[:, 1], zorder=4 if kind in ("true", "reference") else 5, **STYLES[kind])


def draw_disc(ax, x: float, y: float, radius_m: float) -> None:
    """The rotor disc at (x, y), to scale."""
    ax.add_patch(plt.Circle((x, y), radius_m, facecolor="tab:green", edgecolor="darkgreen", alpha=0.45, zorder=6))


def draw_start(ax, x: float, y: float, psi: float | None = None, radius_m: float = 0.276) -> None:
    """The start: a blue disc of the rotor's size, with an arrow along the heading when known."""
    ax.add_patch(plt.Circle((x, y), radius_m, facecolor="tab:blue", edgecolor="tab:blue", alpha=0.35, zorder=6))
    if psi is not None:
        ax.annotate("", xy=(x + 2.5 * radius_m * math.cos(psi), y + 2.5 * radius_m * math.sin(psi)), xytext=(x, y),
                    arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.5), zorder=7)


def draw_goal(ax, x: float, y: float) -> None:
    ax.plot(x, y, marker="*", color="tab:red", mec="darkred", ms=13, ls="none", zorder=7)


def map_axes(ax, bounds, pad_m: float = 0.3, title: str = "") -> None:
    """Equal aspect in metres, tight to ``bounds`` (xmin, ymin, xmax, ymax) plus ``pad_m``."""
    xmin, ymin, xmax, ymax = bounds
    ax.set_xlim(xmin - pad_m, xmax + pad_m)
    ax.set_ylim(ymin - pad_m, ymax + pad_m)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(title, fontsize=10)


def legend_handles(kinds) -> list:
    """Proxy artists naming each layer in ``kinds``, in that order."""
    handles = []
    for kind in kinds:
        label = LABELS[kind]
        if kind == "map":
            handles.append(Patch(facecolor="0.25", edgecolor="none", label=label))
        elif kind == "walls":
            handles.append(Line2D([], [], color=STYLES["walls"]["color"], lw=2.0, label=label))
        elif kind == "disc":
            handles.append(Line2D([], [], marker="o", color="tab:green", alpha=0.45, ms=9, ls="none", label=label))
        elif kind == "start":
            handles.append(Line2D([], [], marker="o", color="tab:blue", alpha=0.45, ms=9, ls="none", label=label))
        elif kind == "goal":
            handles.append(Line2D([], [], marker="*", color="tab:red", mec="darkred", ms=12, ls="none", label=label))
        else:
            style = dict(STYLES[kind])
            style.pop("solid_capstyle", None)
            handles.append(Line2D([], [], label=label, **style))
    return handles


def legend_below(fig, kinds, ncol: int = 4) -> None:
    """One legend for the whole figure, under its panels."""
    fig.legend(handles=legend_handles(kinds), loc="lower center", ncol=ncol, fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 0.0))


def panels(bounds, count: int, width_in: float = 10.0):
    """A figure of ``count`` map panels of ``bounds``: side by side for a squarish map, one
    above the other for a long one (a corridor), each at equal aspect. Returns (fig, axes)."""
    xmin, ymin, xmax, ymax = bounds
    aspect = (ymax - ymin + 0.6) / (xmax - xmin + 0.6)
    if aspect > 0.45 and count > 1:
        panel_w = width_in * 1.4 / count
        fig, axes = plt.subplots(1, count, figsize=(width_in * 1.4, panel_w * aspect + 1.6), squeeze=False)
    else:
        fig, axes = plt.subplots(count, 1, figsize=(width_in, count * (width_in * aspect + 0.9) + 1.2), squeeze=False)
    return fig, list(axes.ravel())


__all__ = ["LABELS", "STYLES", "draw_disc", "draw_goal", "draw_hits", "draw_path", "draw_start", "draw_walls",
           "legend_below", "legend_handles", "map_axes", "panels"]
