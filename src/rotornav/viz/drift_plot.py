"""The simulated flight's drift figure: a flight's SLAM error beside its map-at-truth twin's."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rotornav.viz.figure import plt, save_png


def _errors(flight: dict) -> np.ndarray:
    """(n, 2) position errors, m, from bench.slam_flight(..., per_scan=True)."""
    p = flight.get("per_scan")
    if p is None:
        raise ValueError("the flight has no per-scan errors: fly it with per_scan=True")
    return np.column_stack((p["x_error_m"], p["y_error_m"]))


def _running_mean(v: np.ndarray, window: int) -> np.ndarray:
    """Mean over the last ``window`` rows (fewer at the start), row by row."""
    c = np.cumsum(np.vstack((np.zeros((1, v.shape[1])), v)), axis=0)
    n = np.arange(1, len(v) + 1)
    lo = np.maximum(0, n - window)
    return (c[n] - c[lo]) / (n - lo)[:, None]


def map_offset_m(flown: dict, twin: dict, window: int = 200) -> np.ndarray:
    """The offset the map's own error adds, scan by scan: the norm of the mean over the last
    ``window`` scans of ``flown``'s position error less ``twin``'s (its map-at-truth twin), m.
    The matches' scatter cancels in the mean; element window - 1 is the first ``window``
    scans', the last element the last ``window`` scans'."""
    a, b = _errors(flown), _errors(twin)
    if a.shape != b.shape:
        raise ValueError(f"the flight and its twin differ in length ({len(a)} and {len(b)} scans): fly both with the same scans and seed")
    return np.hypot(*_running_mean(a - b, window).T)


def drift_figure(flown: dict, twin: dict, path: str | Path, window: int = 200) -> Path:
    """Two panels against the scan index: the position error of ``flown`` and of ``twin`` (the
    same flight with the map drawn at the true poses: bench.slam_flight(map_at_truth=True)),
    as RMS over ``window`` scans; and the norm of the mean over ``window`` scans of the flown
    error less the twin's, the offset the map's own error adds. The first and last ``window``
    scans, which the issue's drift test compares, are shaded."""
    offset = 100 * map_offset_m(flown, twin, window)
    a, b = _errors(flown), _errors(twin)
    n = np.arange(1, len(a) + 1)
    rms = lambda e: 100 * np.sqrt(_running_mean((e**2).sum(axis=1, keepdims=True), window)[:, 0])  # noqa: E731
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for ax in (top, bottom):
        ax.axvspan(1, window, color="0.92")
        ax.axvspan(len(a) - window + 1, len(a), color="0.92")
        ax.grid(alpha=0.3)
    top.plot(n, rms(a), label=f"as flown ({100 * np.sqrt((a**2).sum(axis=1).mean()):.2f} cm RMS)")
    top.plot(n, rms(b), label=f"map at the truth ({100 * np.sqrt((b**2).sum(axis=1).mean()):.2f} cm RMS)")
    top.set_ylabel(f"position error, cm\n(RMS over {window} scans)")
    top.legend(loc="upper left", fontsize=8)
    top.set_title(f"{flown['world']}, noise seed {flown['seed']}: shaded, the first and last {window} scans", fontsize=9)
    bottom.plot(n, offset, color="C3")
    bottom.set_ylabel(f"offset the map adds, cm\n(mean over {window} scans)")
    bottom.set_xlabel("scan")
    return save_png(fig, path)


__all__ = ["drift_figure", "map_offset_m"]
