"""Shared test helpers: the data folder and independent brute-force geometry in numpy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data"


@pytest.fixture
def shared_data() -> Path:
    """../shared/data relative to the project root; skips when it is absent."""
    if not DATA.is_dir():
        pytest.skip(f"shared data folder {DATA} is absent (tests that read real data need ../shared/data)")
    return DATA


def brute_ray_distances(segments: np.ndarray, ox: float, oy: float, angles: np.ndarray) -> np.ndarray:
    """Nearest intersection of each ray with any segment, by solving the 2 x 2 system
    o + t d = a + s (b - a) for every ray-segment pair (inf where none has t >= 0, s in [0, 1])."""
    d = np.stack((np.cos(angles), np.sin(angles)), axis=1)  # (R, 2)
    a = segments[:, :2]
    e = segments[:, 2:] - a  # (S, 2)
    # Matrix [d, -e] per pair, right-hand side a - o.
    m = np.empty((len(angles), len(segments), 2, 2))
    m[:, :, :, 0] = d[:, None, :]
    m[:, :, :, 1] = -e[None, :, :]
    rhs = np.broadcast_to((a - np.array([ox, oy]))[None, :, :], (len(angles), len(segments), 2))
    det = m[:, :, 0, 0] * m[:, :, 1, 1] - m[:, :, 0, 1] * m[:, :, 1, 0]
    ok = np.abs(det) > 1e-12
    sol = np.full(rhs.shape, np.nan)
    sol[ok] = np.linalg.solve(m[ok], rhs[ok][..., None])[..., 0]
    t, s = sol[..., 0], sol[..., 1]
    with np.errstate(invalid="ignore"):
        hit = ok & (t >= 0) & (s >= 0) & (s <= 1)
    return np.where(hit, t, np.inf).min(axis=1) if len(segments) else np.full(len(angles), np.inf)


def brute_point_distances(segments: np.ndarray, xs: np.ndarray, ys: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """Distance from each point to the nearest segment, by projecting onto every segment."""
    out = np.full(len(xs), np.inf)
    a = segments[:, :2]
    e = segments[:, 2:] - a
    len2 = np.maximum((e**2).sum(axis=1), 1e-300)
    for i in range(0, len(xs), chunk):
        p = np.stack((xs[i : i + chunk], ys[i : i + chunk]), axis=1)[:, None, :]  # (P, 1, 2)
        s = np.clip(((p - a) * e).sum(axis=2) / len2, 0.0, 1.0)
        q = a + s[..., None] * e
        out[i : i + chunk] = np.sqrt(((p - q) ** 2).sum(axis=2)).min(axis=1)
    return out


def sample_points(segments: np.ndarray, step: float) -> np.ndarray:
    """Points along each segment, its ends included, at most ``step`` apart: a k-d tree of them
    reads a distance to the segments at most step / 2 too long."""
    pts = []
    for x0, y0, x1, y1 in segments:
        n = max(2, int(np.ceil(np.hypot(x1 - x0, y1 - y0) / step)) + 1)
        t = np.linspace(0.0, 1.0, n)
        pts.append(np.column_stack((x0 + t * (x1 - x0), y0 + t * (y1 - y0))))
    return np.vstack(pts)


def random_segments(rng: np.random.Generator, n: int, size: float = 20.0) -> np.ndarray:
    """n random segments of 0.2 to 6 m in a size x size square."""
    a = rng.uniform(0, size, (n, 2))
    ang = rng.uniform(-np.pi, np.pi, n)
    length = rng.uniform(0.2, 6.0, n)
    b = a + np.stack((np.cos(ang), np.sin(ang)), axis=1) * length[:, None]
    return np.hstack((a, b))
