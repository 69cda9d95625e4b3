"""Draws a campaign: success rate against each varied parameter (with its 95 % interval)
and the distributions of the SLAM error and the length ratio."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornav.viz.figure import save_png  # noqa: E402


def plot_success(rows: list[dict], path: str | Path) -> Path:
    """success.png: one panel per varied parameter, success rate per value with the Wilson
    95 % interval as error bars."""
    parameters = list(dict.fromkeys(r["parameter"] for r in rows)) or ["(none)"]
    fig, axes = plt.subplots(len(parameters), 1, figsize=(9, 3.4 * len(parameters)), squeeze=False)
    fig.subplots_adjust(hspace=0.55)
    for ax, parameter in zip(axes[:, 0], parameters):
        group = [r for r in rows if r["parameter"] == parameter]
        labels = [str(r["value"]) for r in group]
        rate = np.array([r["success_rate"] for r in group]) * 100
        lo = rate - np.array([r["success_low"] for r in group]) * 100
        hi = np.array([r["success_high"] for r in group]) * 100 - rate
        x = np.arange(len(group))
        ax.errorbar(x, rate, yerr=[lo, hi], fmt="o", capsize=4)
        ax.set_xticks(x, labels, rotation=30 if len(labels) > 6 else 0, fontsize=8)
        ax.set_ylim(-5, 105)
        ax.set_ylabel("goal reached, %")
        ax.set_title(f"success against {parameter} (runs per value: {', '.join(str(r['runs']) for r in group)})", fontsize=9)
        ax.grid(alpha=0.3)
    return save_png(fig, path)


def plot_errors_distribution(records: list[dict], parameter: str, path: str | Path) -> Path:
    """errors.png: box plots of the SLAM position error RMS and of the length ratio, per
    value of the first varied parameter."""
    def value(r):
        return r["set"].get(parameter) if parameter in r["set"] else r.get(parameter)

    values = sorted({str(value(r)) for r in records})
    slam = [[100 * r["metrics"]["slam_position_rms_m"] for r in records if str(value(r)) == v and r["metrics"]] for v in values]
    ratio = [[r["metrics"]["length_ratio"] for r in records if str(value(r)) == v and r["outcome"] == "reached"] for v in values]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for ax, data, label in ((axes[0], slam, "SLAM position error RMS, cm"), (axes[1], ratio, "flown / optimal length")):
        shown = [d if d else [np.nan] for d in data]
        ax.boxplot(shown)
        ax.set_xticks(np.arange(1, len(values) + 1), values)
        ax.set_ylabel(label)
        ax.set_xlabel(parameter)
        ax.grid(alpha=0.3)
        ax.tick_params(axis="x", labelsize=8)
    return save_png(fig, path)
