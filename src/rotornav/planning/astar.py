"""A* on a blocked/free raster (C++): 8-connected, diagonals of sqrt 2, no corner cutting."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotornav import _core

HEURISTICS = {"euclidean": 0, "octile": 1}


class NoPathError(ValueError):
    """No path joins the start to the goal over free cells."""


@dataclass(frozen=True)
class AStarPath:
    """A shortest path: cells (K x 2 of row, col) from start to goal, its length in cells,
    and the nodes A* expanded."""

    cells: np.ndarray
    length: float
    expanded: int


def _cell(name: str, value, shape) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a (row, col) pair of integers, got {value!r}") from None
    if not (0 <= r < shape[0] and 0 <= c < shape[1]):
        raise ValueError(f"{name} {(r, c)} lies outside the {shape[0]} x {shape[1]} grid")
    return r, c


def astar(blocked, start, goal, heuristic: str = "euclidean", jump_points: bool = False) -> AStarPath:
    """Shortest 8-connected path over the free cells of ``blocked`` (2D bool, rows x cols)
    from cell ``start`` to cell ``goal`` (row, col). A straight step costs 1, a diagonal
    sqrt(2), and a diagonal needs both side cells free. With ``jump_points``, jump point
    search: the same optimal length from far fewer expansions (``expanded`` then counts
    jump points). Raises NoPathError when the goal cannot be reached (start or goal
    blocked, or the grid empty)."""
    b = np.asarray(blocked)
    if b.ndim != 2:
        raise ValueError(f"blocked must be a 2D array (rows, cols), got shape {b.shape}")
    if b.size == 0:
        raise NoPathError(f"the grid is empty (shape {b.shape}): no cell to start from")
    if b.dtype != np.bool_:
        raise ValueError(f"blocked must be a bool array (True = blocked), got dtype {b.dtype}")
    if heuristic not in HEURISTICS:
        raise ValueError(f"heuristic must be one of {', '.join(HEURISTICS)}, got {heuristic!r}")
    s, g = _cell("start", start, b.shape), _cell("goal", goal, b.shape)
    if b[s]:
        raise NoPathError(f"start cell {s} is blocked")
    if b[g]:
        raise NoPathError(f"goal cell {g} is blocked")
    # bool and uint8 share their layout: a view, not a copy.
    found, length, cells, expanded = _core.astar(np.ascontiguousarray(b).view(np.uint8), *s, *g, HEURISTICS[heuristic],
                                              bool(jump_points))
    if not found:
        raise NoPathError(f"no path from {s} to {g} over the free cells")
    return AStarPath(cells, float(length), int(expanded))
