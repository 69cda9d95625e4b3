"""Draws plans: the A* cells and the field trajectory over the walls, and three snapshots
of an exploration (as the paper's Fig. 7a)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from rotornav.viz.figure import save_png  # noqa: E402
from rotornav.viz.world_plot import draw_world  # noqa: E402


def plot_plan(world, waypoints: np.ndarray, trajectory: np.ndarray, path: str | Path, radius_m: float, title: str = "") -> Path:
    """Walls, the A* cells (dots) and the field trajectory (line) of a plan on a known map."""
    xmin, ymin, xmax, ymax = world.bounds
    fig, ax = plt.subplots(figsize=(10, max(3.0, min(10.0, 10 * (ymax - ymin + 1) / (xmax - xmin + 1))) + 0.8))
    draw_world(ax, world, radius_m)
    if len(waypoints):
        ax.plot(waypoints[:, 0], waypoints[:, 1], ".", color="tab:blue", ms=3, label="A* cells")
    if len(trajectory):
        ax.plot(trajectory[:, 0], trajectory[:, 1], "-", color="tab:red", lw=1.5, label="field trajectory")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=4, fontsize=8, frameon=False)
    ax.set_title(title)
    return save_png(fig, path)


def plot_exploration(world, exploration, path: str | Path, radius_m: float) -> Path:
    """Three snapshots of an exploration: the start, the first turn or dead end (or the
    middle), the end. Each shows the true walls (light), the map seen so far (dark), the A*
    cells, the field trajectory and the path flown."""
    snaps = exploration.snapshots
    inner = snaps[1:-1] or snaps
    middle = next((s for s in inner if s.plan.status == "turn"), inner[len(inner) // 2])
    chosen = [snaps[0], middle, snaps[-1]]
    fig, axes = plt.subplots(3, 1, figsize=(10, 13))
    for ax, snap in zip(axes, chosen):
        ax.add_collection(LineCollection(world.segments.reshape(-1, 2, 2), colors="0.8", linewidths=1.0))
        counts, x0, y0 = snap.counts
        rows, cols = np.nonzero(counts)
        if len(rows):
            ax.plot(x0 + (cols + 0.5) * snap.cell_m, y0 + (rows + 0.5) * snap.cell_m, ",", color="k")
        plan = snap.plan
        if len(plan.waypoints):
            ax.plot(plan.waypoints[:, 0], plan.waypoints[:, 1], ".", color="tab:blue", ms=2, label="A* cells")
        if plan.field is not None:
            ax.plot(plan.field.states[:, 0], plan.field.states[:, 1], "-", color="tab:red", lw=1.5, label="field trajectory")
        if plan.waypoint is not None:
            ax.plot(*plan.waypoint, "o", mfc="none", color="tab:red", label="intermediate goal")
        flown = snap.flown
        if len(flown):
            ax.plot(flown[:, 1], flown[:, 2], "-", color="tab:green", lw=1.2, label="flown")
        ax.add_patch(plt.Circle((snap.pose.x, snap.pose.y), radius_m, color="tab:green", alpha=0.4))
        ax.plot(*exploration.goal, "*", color="tab:red", ms=12)
        xmin, ymin, xmax, ymax = world.bounds
        ax.set_xlim(xmin - 0.5, xmax + 0.5)
        ax.set_ylim(ymin - 0.5, ymax + 0.5)
        ax.set_aspect("equal")
        label = plan.status + (f" ({plan.reason})" if plan.reason else "")
        ax.set_title(f"t = {snap.time_s:.1f} s: {label}", fontsize=10)
    axes[0].legend(loc="upper right", fontsize=7)
    fig.suptitle(f"{world.name}: {exploration.outcome}, {exploration.flown_length_m:.1f} m flown, {exploration.replans} replans")
    return save_png(fig, path)
