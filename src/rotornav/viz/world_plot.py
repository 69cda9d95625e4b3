"""Draws a world: its walls, the default start pose and the goal."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures are files; no screen is needed
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from rotornav.viz.figure import save_png  # noqa: E402
from rotornav.world.world import World  # noqa: E402


def draw_world(ax, world: World, radius_m: float | None = None) -> None:
    """Draws walls, start (a disc of the vehicle's radius with a heading arrow) and goal on ``ax``."""
    ax.add_collection(LineCollection(world.segments.reshape(-1, 2, 2), colors="k", linewidths=1.2, label="walls"))
    if world.start is not None:
        s = world.start
        r = radius_m or 0.276
        ax.add_patch(Circle((s.x, s.y), r, facecolor="tab:blue", alpha=0.35, edgecolor="tab:blue"))
        ax.annotate("", xy=(s.x + 2.5 * r * math.cos(s.psi), s.y + 2.5 * r * math.sin(s.psi)), xytext=(s.x, s.y),
                    arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.5))
        ax.plot([], [], "o", color="tab:blue", alpha=0.5, label="start")
    if world.goal is not None:
        ax.plot(*world.goal, marker="*", color="tab:red", markersize=14, linestyle="none", label="goal")
    xmin, ymin, xmax, ymax = world.bounds
    pad = 0.05 * max(xmax - xmin, ymax - ymin, 1.0)
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")


def plot_world(world: World, path: str | Path, radius_m: float | None = None, title: str | None = None) -> Path:
    """Writes a PNG of ``world`` to ``path``."""
    xmin, ymin, xmax, ymax = world.bounds
    aspect = (ymax - ymin + 1) / (xmax - xmin + 1)
    fig, ax = plt.subplots(figsize=(10, max(3.0, min(10.0, 10 * aspect)) + 0.8))
    draw_world(ax, world, radius_m)
    ax.set_title(title or f"{world.name}: {len(world)} wall segments")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, fontsize=8, frameon=False)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    return save_png(fig, path)
