"""Draws a flown manoeuvre laid out as the paper's Fig. 5 and 6: (a) the desired and the
obtained trajectory, (b) the commands, (c) the attitude angles."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornav.config import CONTROL_NAMES  # noqa: E402
from rotornav.viz.figure import save_png  # noqa: E402

_LABELS = {"theta0": r"$\theta_0$ collective", "theta1c": r"$\theta_{1c}$ lateral cyclic",
           "theta1s": r"$\theta_{1s}$ longitudinal cyclic", "theta_tr": r"$\theta_{tr}$ tail collective"}


BAND = dict(color="tab:orange", alpha=0.18, lw=0)  # the ADS-33 desired-performance tolerance


def plot_maneuver(table: dict[str, np.ndarray], path: str | Path, title: str = "", bands: dict | None = None) -> Path:
    """``table``: the columns of maneuver.csv (SI units, rad); ``bands``: the ADS-33
    tolerances to shade (maneuvers.tolerance_bands), about the desired track, altitude and heading."""
    bands = bands or {}
    t = table["t"]
    fig = plt.figure(figsize=(15, 9))
    grid = fig.add_gridspec(4, 3, width_ratios=(1.3, 1, 1), hspace=0.45, wspace=0.28)
    top = fig.add_subplot(grid[0:3, 0])
    if "track_m" in bands:
        top.fill_between(table["x_des"], table["y_des"] - bands["track_m"], table["y_des"] + bands["track_m"],
                         label=f"ADS-33 track, +-{100 * bands['track_m']:.1f} cm", **BAND)
    if "circle_m" in bands:
        (cx, cy), r, tol = bands["center"], bands["radius_m"], bands["circle_m"]
        a = np.linspace(0, 2 * np.pi, 200)
        top.fill(np.concatenate((cx + (r + tol) * np.cos(a), cx + (r - tol) * np.cos(a[::-1]))),
                 np.concatenate((cy + (r + tol) * np.sin(a), cy + (r - tol) * np.sin(a[::-1]))),
                 label=f"ADS-33 circle, +-{100 * tol:.1f} cm", **BAND)
    top.plot(table["x_des"], table["y_des"], "k--", lw=1.2, label="desired")
    top.plot(table["x"], table["y"], color="tab:blue", lw=1.6, alpha=0.85, label="obtained")
    top.plot(table["x"][0], table["y"][0], "o", color="tab:green", label="start")
    span_x, span_y = np.ptp(table["x_des"]), np.ptp(table["y_des"])
    if span_y > 0.2 * span_x:  # a pirouette: true shape; a slalom's small offsets would vanish
        top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x east, m")
    top.set_ylabel("y north, m")
    top.set_title("(a) trajectory")
    top.legend(loc="best", fontsize=8)
    alt = fig.add_subplot(grid[3, 0])
    if "altitude_m" in bands:
        alt.axhspan(-100 * bands["altitude_m"], 100 * bands["altitude_m"], label="ADS-33 altitude", **BAND)
        alt.legend(fontsize=7, loc="upper right")
    alt.plot(t, (table["z"] - table["z_des"]) * 100, color="tab:blue")
    alt.set_xlabel("t, s")
    alt.set_ylabel("z - z_des, cm")
    alt.grid(alpha=0.3)
    for i, name in enumerate(CONTROL_NAMES):
        ax = fig.add_subplot(grid[i, 1])
        ax.plot(t, np.degrees(table[name]), color="tab:red", lw=1.2, label="computed")
        ax.plot(t, np.degrees(table[f"{name}_applied"]), color="0.4", lw=0.8, alpha=0.8, label="applied")
        ax.set_ylabel(f"{_LABELS[name]}, deg", fontsize=8)
        ax.grid(alpha=0.3)
        if i == 0:
            ax.set_title("(b) commands")
            ax.legend(fontsize=7, loc="best")
    ax.set_xlabel("t, s")
    rows = (("phi", "roll (right down)"), ("theta", "pitch (nose up)"))
    for i, (key, label) in enumerate(rows):
        ax = fig.add_subplot(grid[i, 2])
        ax.plot(t, np.degrees(table[key]), color="tab:purple")
        ax.set_ylabel(f"{label}, deg", fontsize=8)
        ax.grid(alpha=0.3)
        if i == 0:
            ax.set_title("(c) attitude")
    ax = fig.add_subplot(grid[2, 2])
    psi_des = np.degrees(np.unwrap(table["psi_des"]))
    if "heading_deg" in bands:
        ax.fill_between(t, psi_des - bands["heading_deg"], psi_des + bands["heading_deg"],
                        label=f"ADS-33 heading, +-{bands['heading_deg']:g} deg", **BAND)
    ax.plot(t, psi_des, "k--", lw=1.2, label="desired")
    ax.plot(t, np.degrees(np.unwrap(table["psi"])), color="tab:purple", label="obtained")
    ax.set_ylabel("heading, deg", fontsize=8)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(grid[3, 2])
    for key, label in (("beta1c", r"$\beta_{1c}$ fwd"), ("beta1s", r"$\beta_{1s}$ right"), ("beta0", r"$\beta_0$ coning")):
        ax.plot(t, np.degrees(table[key]), lw=1, label=label)
    ax.set_ylabel("flapping, deg", fontsize=8)
    ax.set_xlabel("t, s")
    ax.legend(fontsize=7, loc="best", ncol=3)
    ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    return save_png(fig, path)
