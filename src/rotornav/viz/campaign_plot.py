"""Draws a campaign: success rate against each varied parameter (with its 95 % interval)
and the distributions of the SLAM error and the length ratio."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rotornav.viz.figure import save_png  # noqa: E402


REPLICATES = ("world_seed", "seed")  # varied to repeat a mission, not as a factor: no panel of their own


def _factors(parameters: list[str]) -> list[str]:
    """The varied parameters worth a panel: the settings first (what a campaign compares),
    then the world kind; the seeds only when nothing else varies."""
    sets = [p for p in parameters if p not in ("world", *REPLICATES)]
    return sets + [p for p in parameters if p == "world"] or list(parameters) or ["world"]


def plot_success(rows: list[dict], path: str | Path) -> Path:
    """success.png: one panel per varied setting (and the world kind), the success rate per
    value with the Wilson 95 % interval as error bars and the missions per value."""
    parameters = _factors(list(dict.fromkeys(r["parameter"] for r in rows)))
    fig, axes = plt.subplots(len(parameters), 1, figsize=(9, 3.2 * len(parameters)), squeeze=False)
    for ax, parameter in zip(axes[:, 0], parameters):
        group = [r for r in rows if r["parameter"] == parameter]
        labels = [f"{r['value']}\n(n = {r['runs']})" for r in group]
        rate = np.array([r["success_rate"] for r in group]) * 100
        lo = rate - np.array([r["success_low"] for r in group]) * 100
        hi = np.array([r["success_high"] for r in group]) * 100 - rate
        x = np.arange(len(group))
        ax.errorbar(x, rate, yerr=[lo, hi], fmt="o", capsize=4, label="reached, with its 95 % interval")
        ax.set_xticks(x, labels, fontsize=8)
        ax.set_xlim(-0.5, len(group) - 0.5)
        ax.set_ylim(-5, 105)
        ax.set_xlabel(parameter)
        ax.set_ylabel("goal reached, %")
        ax.grid(alpha=0.3)
    axes[0, 0].set_title(f"success by each varied parameter ({sum(r['runs'] for r in rows if r['parameter'] == parameters[0])} missions)",
                         fontsize=10)
    axes[0, 0].legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return save_png(fig, path)


def plot_errors_distribution(records: list[dict], parameters: list[str], path: str | Path) -> Path:
    """errors.png: per varied setting (and the world kind) a row of box plots, the SLAM
    position error RMS and the flown / optimal length of the reached missions, per value,
    each box with its number of missions."""
    def value(r, parameter):
        return r["set"].get(parameter) if parameter in r["set"] else r.get(parameter)

    factors = _factors(parameters)
    fig, axes = plt.subplots(len(factors), 2, figsize=(12, 3.6 * len(factors)), squeeze=False)
    for row, parameter in zip(axes, factors):
        values = list(dict.fromkeys(str(value(r, parameter)) for r in records))
        slam = [[100 * r["metrics"]["slam_position_rms_m"] for r in records if str(value(r, parameter)) == v and r["metrics"]]
                for v in values]
        ratio = [[r["metrics"]["length_ratio"] for r in records if str(value(r, parameter)) == v and r["outcome"] == "reached"]
                 for v in values]
        for ax, data, label in ((row[0], slam, "SLAM position error RMS, cm"), (row[1], ratio, "flown / optimal length (reached)")):
            ax.boxplot([d if d else [np.nan] for d in data])
            ax.set_xticks(np.arange(1, len(values) + 1), [f"{v}\n(n = {len(d)})" for v, d in zip(values, data)], fontsize=8)
            ax.set_ylabel(label)
            ax.set_xlabel(parameter)
            ax.grid(alpha=0.3)
    fig.suptitle(f"{len(records)} missions: the box spans the middle half of the missions, the whiskers the farthest within 1.5 times its height, circles those beyond", fontsize=10)
    fig.tight_layout()
    return save_png(fig, path)
