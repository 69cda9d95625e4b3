"""Draws a mission as the paper's Fig. 7: three snapshots of the map and the plans with the
estimated and true trajectories, the commands, and the SLAM errors over time."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornav.geometry import wrap_angle  # noqa: E402
from rotornav.viz import map_style as ms  # noqa: E402
from rotornav.viz.figure import save_png  # noqa: E402


def _chosen(snapshots):
    """The first snapshot, one from the middle of the flight (a turn in its middle third if
    any, else the one nearest half time), the last."""
    first, last = snapshots[0], snapshots[-1]
    inner = [s for s in snapshots[1:-1] if first.time_s < s.time_s < last.time_s]
    if not inner:
        return [first, last, last] if len(snapshots) > 1 else [first] * 3
    span = last.time_s - first.time_s
    turns = [s for s in inner if s.status == "turn" and abs(s.time_s - first.time_s - span / 2) <= span / 6]
    middle = min(turns or inner, key=lambda s: abs(s.time_s - first.time_s - span / 2))
    return [first, middle, last]


SNAPSHOT_LAYERS = ("walls", "map", "astar", "field", "true", "estimated", "disc", "start", "goal")


def draw_snapshot(ax, world, snap, goal, radius_m: float, obstacle_hits: int = 1, start=None,
                  track: tuple[np.ndarray, np.ndarray] | None = None) -> None:
    """The map as it was at ``snap``: the true walls (light), the SLAM map's cells hit
    ``obstacle_hits`` times or more, the A* cells and field path of that plan, the true and
    estimated paths so far (``track``: (true, estimated) n x 2 instead of the snapshot's),
    the rotor disc, start and goal."""
    true_xy, est_xy = track if track is not None else (snap.true_xy, snap.estimated_xy)
    ms.draw_walls(ax, world)
    ms.draw_hits(ax, snap.counts, snap.x0, snap.y0, snap.cell_m, obstacle_hits)
    ms.draw_path(ax, snap.waypoints, "astar")
    ms.draw_path(ax, snap.field_xy, "field")
    ms.draw_path(ax, true_xy, "true")
    ms.draw_path(ax, est_xy, "estimated")
    if start is not None:
        ms.draw_start(ax, start.x, start.y, start.psi, radius_m)
    if len(true_xy):
        ms.draw_disc(ax, *true_xy[-1], radius_m)
    ms.draw_goal(ax, *goal)
    ms.map_axes(ax, world.bounds, title=f"t = {snap.time_s:.1f} s: {snap.status}")


def plot_flight(world, result, path: str | Path, radius_m: float, obstacle_hits: int = 1) -> Path:
    """flight.png: the map and the plan at three moments, as the paper's Fig. 7a."""
    fig, axes = ms.panels(world.bounds, 3)
    for ax, snap in zip(axes, _chosen(result.snapshots)):
        draw_snapshot(ax, world, snap, result.goal, radius_m, obstacle_hits, result.start)
    fig.suptitle(f"{result.world_name}: {result.outcome}, {result.flown_length_m:.1f} m flown in {result.flight_time_s:.1f} s, "
                 f"{result.replans} replans, {result.hovers} hover{'s' if result.hovers != 1 else ''}")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    ms.legend_below(fig, SNAPSHOT_LAYERS, ncol=5)
    return save_png(fig, path)


def plot_commands(telemetry: dict, path: str | Path) -> Path:
    """commands.png: the tail-rotor collective with the heading, then the other commands,
    computed and applied (as the paper's Fig. 7b)."""
    t = telemetry["t"]
    fig, axes = plt.subplots(5, 1, figsize=(11, 12), sharex=True)
    order = ("theta_tr", "theta0", "theta1c", "theta1s")
    for ax, name in zip([axes[0], *axes[2:]], order):
        ax.plot(t, np.degrees(telemetry[f"{name}_applied"]), color="0.55", lw=0.7, label="applied")
        ax.plot(t, np.degrees(telemetry[name]), color="tab:red", lw=1.0, label="computed")
        ax.set_ylabel(f"{name}, deg")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[1].plot(t, np.degrees(np.unwrap(telemetry["psi"])), color="tab:purple", label="true")
    axes[1].plot(t, np.degrees(np.unwrap(telemetry["psi_est"])), "--", color="k", lw=0.8, label="estimated")
    axes[1].set_ylabel("heading, deg")
    axes[1].legend(loc="upper right", fontsize=8)
    axes[1].grid(alpha=0.3)
    axes[-1].set_xlabel("t, s")
    return save_png(fig, path)


def plot_errors(result, path: str | Path) -> Path:
    """errors.png: estimated minus true x, y (cm) and heading (deg) at each SLAM update."""
    t = result.slam_t
    d = result.slam_estimated - result.slam_true
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for ax, values, label in ((axes[0], d[:, 0] * 100, "x error, cm"), (axes[1], d[:, 1] * 100, "y error, cm"),
                              (axes[2], np.degrees(wrap_angle(d[:, 2])), "heading error, deg")):
        ax.plot(t, values, lw=0.9)
        bad = ~result.slam_matched
        if bad.any():
            ax.plot(t[bad], values[bad], "x", color="tab:red", ms=4, label="no match")
            ax.legend(loc="upper right", fontsize=8)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t, s")
    s = result.summary()
    fig.suptitle(f"SLAM error: position RMS {s['slam_position_rms_m'] * 100:.2f} cm (max {s['slam_position_max_m'] * 100:.2f}), "
                 f"heading RMS {s['slam_heading_rms_deg']:.3f} deg")
    return save_png(fig, path)


def animate_flight(world, result, path: str | Path, radius_m: float, obstacle_hits: int = 1, fps: int = 10) -> Path:
    """The flight a frame per second of flight time: the map and the plan as they were then,
    the true and estimated paths growing; an MP4 where ``path`` ends in .mp4 (needs ffmpeg),
    else a GIF (Pillow)."""
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    from rotornav.files import write_bytes_atomic

    T = result.telemetry
    snaps = result.snapshots
    times = np.array([s.time_s for s in snaps])
    fig, ax = ms.panels(world.bounds, 1, width_in=9.0)
    ax = ax[0]
    frames = list(range(0, len(T["t"]), 10)) + [len(T["t"]) - 1]

    def draw(i):
        ax.clear()
        snap = snaps[max(0, int(np.searchsorted(times, T["t"][i], side="right")) - 1)]  # the last plan made by then
        track = (np.column_stack((T["x"][: i + 1], T["y"][: i + 1])), np.column_stack((T["x_est"][: i + 1], T["y_est"][: i + 1])))
        draw_snapshot(ax, world, snap, result.goal, radius_m, obstacle_hits, result.start, track)
        ax.set_title(f"{result.world_name}, t = {T['t'][i]:.1f} s: {T['regime'][i]}", fontsize=10)
        return ()

    fig.tight_layout(rect=(0, 0.07, 1, 1))
    ms.legend_below(fig, SNAPSHOT_LAYERS, ncol=5)
    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    mp4 = Path(path).suffix == ".mp4"
    tmp = Path(path).with_suffix(".tmp.mp4" if mp4 else ".tmp.gif")
    anim.save(tmp, writer=FFMpegWriter(fps=fps) if mp4 else PillowWriter(fps=fps))
    plt.close(fig)
    data = tmp.read_bytes()
    tmp.unlink()
    return write_bytes_atomic(path, data)
