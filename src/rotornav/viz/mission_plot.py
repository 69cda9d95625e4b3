"""Draws a mission as the paper's Fig. 7: three snapshots of the map and the plans with the
estimated and true trajectories, the commands, and the SLAM errors over time."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from rotornav.geometry import wrap_angle  # noqa: E402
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


def draw_snapshot(ax, world, snap, goal, radius_m: float, legend: bool = False) -> None:
    """The true walls (light), the map seen so far (dark), A* cells, field path, trajectories."""
    ax.add_collection(LineCollection(world.segments.reshape(-1, 2, 2), colors="0.82", linewidths=1.0))
    rows, cols = np.nonzero(snap.counts)
    if len(rows):
        ax.plot(snap.x0 + (cols + 0.5) * snap.cell_m, snap.y0 + (rows + 0.5) * snap.cell_m, ",", color="k")
    if len(snap.waypoints):
        ax.plot(snap.waypoints[:, 0], snap.waypoints[:, 1], ".", color="tab:blue", ms=2, label="A* cells")
    if len(snap.field_xy):
        ax.plot(snap.field_xy[:, 0], snap.field_xy[:, 1], "-", color="tab:red", lw=1.5, label="field path")
    if len(snap.true_xy):
        ax.plot(snap.true_xy[:, 0], snap.true_xy[:, 1], "-", color="tab:green", lw=1.4, label="true")
        ax.plot(snap.estimated_xy[:, 0], snap.estimated_xy[:, 1], "--", color="tab:purple", lw=1.0, label="estimated")
        x, y = snap.true_xy[-1]
        ax.add_patch(plt.Circle((x, y), radius_m, color="tab:green", alpha=0.35))
    ax.plot(*goal, "*", color="tab:red", ms=12)
    xmin, ymin, xmax, ymax = world.bounds
    ax.set_xlim(xmin - 0.5, xmax + 0.5)
    ax.set_ylim(ymin - 0.5, ymax + 0.5)
    ax.set_aspect("equal")
    ax.set_title(f"t = {snap.time_s:.1f} s: {snap.status}", fontsize=10)
    if legend:
        ax.legend(loc="upper right", fontsize=7)


def plot_flight(world, result, path: str | Path, radius_m: float) -> Path:
    """flight.png: three snapshots, as the paper's Fig. 7a."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 13))
    for i, (ax, snap) in enumerate(zip(axes, _chosen(result.snapshots))):
        draw_snapshot(ax, world, snap, result.goal, radius_m, legend=i == 0)
    fig.suptitle(f"{result.world_name}: {result.outcome}, {result.flown_length_m:.1f} m flown in {result.flight_time_s:.1f} s, "
                 f"{result.replans} replans, {result.hovers} hovers")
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


def animate_flight(world, result, path: str | Path, radius_m: float, fps: int = 10) -> Path:
    """The true and estimated trajectories growing over the final map, one frame a second
    of flight: an MP4 where ``path`` ends in .mp4 (needs ffmpeg), else a GIF (Pillow)."""
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    from rotornav.files import write_bytes_atomic

    T = result.telemetry
    snap = result.snapshots[-1]
    fig, ax = plt.subplots(figsize=(9, 5))
    draw_snapshot(ax, world, snap, result.goal, radius_m)
    true_line, = ax.plot([], [], "-", color="tab:green", lw=1.6)
    est_line, = ax.plot([], [], "--", color="tab:purple", lw=1.0)
    disc = plt.Circle((T["x"][0], T["y"][0]), radius_m, color="tab:blue", alpha=0.5)
    ax.add_patch(disc)
    frames = list(range(0, len(T["t"]), 10)) + [len(T["t"]) - 1]

    def draw(i):
        true_line.set_data(T["x"][: i + 1], T["y"][: i + 1])
        est_line.set_data(T["x_est"][: i + 1], T["y_est"][: i + 1])
        disc.center = (T["x"][i], T["y"][i])
        ax.set_title(f"t = {T['t'][i]:.1f} s  {T['regime'][i]}")
        return true_line, est_line, disc

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    mp4 = Path(path).suffix == ".mp4"
    tmp = Path(path).with_suffix(".tmp.mp4" if mp4 else ".tmp.gif")
    anim.save(tmp, writer=FFMpegWriter(fps=fps) if mp4 else PillowWriter(fps=fps))
    plt.close(fig)
    data = tmp.read_bytes()
    tmp.unlink()
    return write_bytes_atomic(path, data)
