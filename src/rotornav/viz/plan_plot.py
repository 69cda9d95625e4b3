"""Draws plans: the A* cells and the field trajectory over the walls, and three snapshots
of an exploration (as the paper's Fig. 7a)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornav.viz import map_style as ms  # noqa: E402
from rotornav.viz.figure import save_png  # noqa: E402
from rotornav.viz.world_plot import draw_world  # noqa: E402


def plot_plan(world, waypoints: np.ndarray, trajectory: np.ndarray, path: str | Path, radius_m: float, title: str = "") -> Path:
    """Walls, the A* cells (dots) and the field trajectory (line) of a plan on a known map."""
    fig, axes = ms.panels(world.bounds, 1)
    ax = axes[0]
    draw_world(ax, world, radius_m, more=("astar", "field"))
    ms.draw_path(ax, waypoints, "astar")
    ms.draw_path(ax, trajectory, "field")
    ax.set_title(title)
    return save_png(fig, path)


def plot_exploration(world, exploration, path: str | Path, radius_m: float) -> Path:
    """Three snapshots of an exploration: the start, the first turn or dead end (or the
    middle), the end. Each shows the true walls (light), the map seen so far (dark), the A*
    cells, the field trajectory, its intermediate goal and the path flown."""
    snaps = exploration.snapshots
    inner = snaps[1:-1] or snaps
    middle = next((s for s in inner if s.plan.status == "turn"), inner[len(inner) // 2])
    fig, axes = ms.panels(world.bounds, 3)
    for ax, snap in zip(axes, [snaps[0], middle, snaps[-1]]):
        counts, x0, y0 = snap.counts
        ms.draw_walls(ax, world)
        ms.draw_hits(ax, counts, x0, y0, snap.cell_m)
        plan = snap.plan
        ms.draw_path(ax, plan.waypoints, "astar")
        if plan.field is not None:
            ms.draw_path(ax, plan.field.states[:, :2], "field")
        if plan.waypoint is not None:
            ax.plot(*plan.waypoint, zorder=6, **ms.STYLES["waypoint"])
        ms.draw_path(ax, snap.flown[:, 1:3] if len(snap.flown) else [], "true")
        ms.draw_start(ax, exploration.snapshots[0].pose.x, exploration.snapshots[0].pose.y, None, radius_m)
        ms.draw_disc(ax, snap.pose.x, snap.pose.y, radius_m)
        ms.draw_goal(ax, *exploration.goal)
        label = plan.status + (f" ({plan.reason})" if plan.reason else "")
        ms.map_axes(ax, world.bounds, title=f"t = {snap.time_s:.1f} s: {label}")
    fig.suptitle(f"{world.name}: {exploration.outcome}, {exploration.flown_length_m:.1f} m flown, {exploration.replans} replans")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    ms.legend_below(fig, ("walls", "map", "astar", "field", "waypoint", "true", "disc", "start", "goal"), ncol=5)
    return save_png(fig, path)
