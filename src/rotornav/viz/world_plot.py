"""Draws a world: its walls, the default start pose and the goal."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures are files; no screen is needed
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from rotornav.viz import map_style as ms  # noqa: E402
from rotornav.viz.figure import save_png  # noqa: E402
from rotornav.world.world import World  # noqa: E402


def draw_world(ax, world: World, radius_m: float | None = None, more: tuple[str, ...] = ()) -> None:
    """Draws walls, start (a disc of the vehicle's radius with a heading arrow) and goal on
    ``ax``, with a legend that also names the map_style layers ``more`` drawn over them."""
    ax.add_collection(LineCollection(world.segments.reshape(-1, 2, 2), colors="k", linewidths=1.0))
    if world.start is not None:
        ms.draw_start(ax, world.start.x, world.start.y, world.start.psi, radius_m or 0.276)
    if world.goal is not None:
        ms.draw_goal(ax, *world.goal)
    xmin, ymin, xmax, ymax = world.bounds
    ms.map_axes(ax, world.bounds, pad_m=0.02 * max(xmax - xmin, ymax - ymin, 1.0))
    ax.legend(handles=[Line2D([], [], color="k", lw=1.5, label="walls"),
                       *ms.legend_handles([k for k, there in (("start", world.start), ("goal", world.goal)) if there is not None]),
                       *ms.legend_handles(more)],
              loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)


def plot_world(world: World, path: str | Path, radius_m: float | None = None, title: str | None = None) -> Path:
    """Writes a PNG of ``world`` to ``path``."""
    fig, axes = ms.panels(world.bounds, 1)
    draw_world(axes[0], world, radius_m)
    axes[0].set_title(title or f"{world.name}: {len(world)} wall segments")
    axes[0].grid(True, linewidth=0.3, alpha=0.5)
    return save_png(fig, path)
