"""Worlds from map files (map_server YAML + image, Moving AI .map) and back to map files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rotornav import _core
from rotornav.geometry import GridFrame
from rotornav.world.contours import place_pixels, straight_walls
from rotornav.io.map_server import MapFileError, read_map, write_map
from rotornav.world.movingai import read_movingai
from rotornav.world.world import World

def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Runs of True along each row of a 2D mask: (row, first col, last col + 1)."""
    rows = mask.shape[0]
    padded = np.zeros((rows, mask.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    step = np.diff(padded, axis=1)
    starts = np.argwhere(step == 1)
    ends = np.argwhere(step == -1)
    return starts[:, 0], starts[:, 1], ends[:, 1]


def walls_from_occupancy(
    occupied: np.ndarray, resolution_m: float, origin_x: float = 0.0, origin_y: float = 0.0,
    origin_yaw: float = 0.0, outside_occupied: bool = False,
) -> np.ndarray:
    """Wall segments (N x 4, m) along the edges between occupied and free pixels, each
    straight run of edges merged into one segment.

    ``occupied`` has row 0 at the lowest y; pixel (row, col) covers
    [col, col + 1] x [row, row + 1] pixels from the origin, rotated by ``origin_yaw``
    about it. ``outside_occupied`` makes the image border a wall where free pixels meet it.
    """
    occ = np.asarray(occupied, dtype=bool)
    padded = np.pad(occ, 1, constant_values=outside_occupied)
    # Edges on the horizontal line y = k between pixel rows k - 1 and k.
    horizontal = padded[1:, 1:-1] != padded[:-1, 1:-1]
    k, c0, c1 = _runs(horizontal)
    h = np.column_stack((c0, k, c1, k))
    # Edges on the vertical line x = k between pixel columns k - 1 and k (runs along rows).
    vertical = (padded[1:-1, 1:] != padded[1:-1, :-1]).T
    k, r0, r1 = _runs(vertical)
    v = np.column_stack((k, r0, k, r1))
    return place_pixels(np.vstack((h, v)), resolution_m, origin_x, origin_y, origin_yaw)


def load(path: str | Path, cell_m: float = 0.5, straighten_px: float | None = None) -> World:
    """A world from a map file: map_server ``.yaml`` (with its PGM/PNG image; its outlines
    simplified to within ``straighten_px`` pixels, default WorldSettings.map_straighten_px)
    or Moving AI ``.map`` (cells of ``cell_m`` m, lower-left corner at the origin, outside
    blocked; its cells are the truth, their edges are kept)."""
    from rotornav.config import WorldSettings

    path = Path(path)
    if straighten_px is None:
        straighten_px = WorldSettings().map_straighten_px
    if not path.exists():
        raise MapFileError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix in (".yaml", ".yml"):
        m = read_map(path)
        if straighten_px > 0:
            segments = straight_walls(m.occupied, m.resolution_m, m.origin_x, m.origin_y, m.origin_yaw, straighten_px)
        else:
            segments = walls_from_occupancy(m.occupied, m.resolution_m, m.origin_x, m.origin_y, m.origin_yaw)
        return World(segments, name=path.stem)
    if suffix == ".map":
        if not (cell_m > 0):
            raise ValueError(f"Moving AI cell size must be positive, got {cell_m}")
        blocked = read_movingai(path)
        segments = walls_from_occupancy(blocked[::-1], cell_m, outside_occupied=True)
        return World(segments, name=path.stem)
    raise MapFileError(f"{path}: unknown map format '{suffix}' (use map_server .yaml or Moving AI .map)")


def _closed_polygons(segments: np.ndarray, tol_m: float = 1e-9) -> tuple[list[slice], np.ndarray]:
    """The runs of consecutive segments that close on themselves, at least three sides each (a
    generator's wall, desk or post; a traced contour): their slices of ``segments``, and a mask
    of the segments that lie in none (walls of one face, open lines)."""
    n = len(segments)
    def meets(a: np.ndarray, b: np.ndarray) -> bool:
        return abs(a[0] - b[0]) <= tol_m and abs(a[1] - b[1]) <= tol_m
    loops, loose, i = [], np.ones(n, dtype=bool), 0
    while i < n:
        j = i
        while not (j > i + 1 and meets(segments[j, 2:], segments[i, :2])) and j + 1 < n and meets(segments[j, 2:], segments[j + 1, :2]):
            j += 1
        if j > i + 1 and meets(segments[j, 2:], segments[i, :2]):
            loops.append(slice(i, j + 1))
            loose[i:j + 1] = False
            i = j + 1
        else:
            i += 1
    return loops, loose


def _polygon_spans(sides: np.ndarray, frame: GridFrame, rows: int, cols: int) -> np.ndarray:
    """The pixel spans inside the closed polygon of ``sides`` (K x 4): (row, first col, end col)
    of the pixels whose centres lie inside, by the even-odd rule along each row of centres.
    Each side crosses the rows whose centre lies in [its lower y, its upper y), so that a vertex
    on a row counts once; the work goes with the crossings, not with rows x sides."""
    res = frame.cell_m
    xa, ya, xb, yb = sides.T
    lo, hi = np.minimum(ya, yb), np.maximum(ya, yb)
    first = np.ceil((lo - frame.y0) / res - 0.5).astype(np.int64)  # rows with lo <= centre y < hi
    end = np.ceil((hi - frame.y0) / res - 0.5).astype(np.int64)
    count = np.maximum(end - first, 0)
    if count.sum() == 0:
        return np.zeros((0, 3), dtype=np.int64)
    side = np.repeat(np.arange(len(sides)), count)
    row = first[side] + (np.arange(len(side)) - np.repeat(np.cumsum(count) - count, count))
    yc = frame.y0 + (row + 0.5) * res
    x = xa[side] + (yc - ya[side]) * (xb[side] - xa[side]) / (yb[side] - ya[side])  # level sides cross no row
    order = np.lexsort((x, row))
    row, x = row[order], x[order]
    rank = np.arange(len(row)) - np.searchsorted(row, row)  # a crossing's place along its row
    enter, leave = rank % 2 == 0, rank % 2 == 1  # inside from the 1st crossing to the 2nd, ...
    r, x_in, x_out = row[enter], x[enter], x[leave]
    c_in = np.clip(np.ceil((x_in - frame.x0) / res - 0.5), 0, cols).astype(np.int64)
    c_out = np.clip(np.ceil((x_out - frame.x0) / res - 0.5), 0, cols).astype(np.int64)
    keep = (r >= 0) & (r < rows) & (c_out > c_in)
    return np.column_stack((r[keep], c_in[keep], c_out[keep]))


def _inside(px: np.ndarray, py: np.ndarray, sides: np.ndarray, chunk: int = 1 << 22) -> np.ndarray:
    """Whether each point (px, py) lies inside the closed polygon of ``sides`` (K x 4), by the
    even-odd rule, in chunks of at most ``chunk`` point-side pairs."""
    xa, ya, xb, yb = sides.T
    dy = np.where(yb == ya, 1.0, yb - ya)  # a level side never crosses: any non-zero divisor
    out = np.zeros(len(px), dtype=bool)
    step = max(1, chunk // max(1, len(sides)))
    for i in range(0, len(px), step):
        x, y = px[i:i + step, None], py[i:i + step, None]
        crosses = (ya > y) != (yb > y)
        out[i:i + step] = np.sum(crosses & (x < xa + (y - ya) * (xb - xa) / dy), axis=1) % 2 == 1
    return out


def _nesting_depths(segments: np.ndarray, loops: list[slice]) -> np.ndarray:
    """For each closed polygon, how many of the others hold every one of its vertices: 0 for a
    generator's walls and furniture (they overlap at corners, never hold one another), 1 for a
    map's free space inside its walls, 2 for furniture standing in it."""
    boxes = np.array([[segments[p, 0].min(), segments[p, 1].min(), segments[p, 0].max(), segments[p, 1].max()]
                      for p in loops]).reshape(-1, 4)
    depth = np.zeros(len(loops), dtype=int)
    for b, part in enumerate(loops):  # the loops whose boxes lie in b's, then their vertices against b
        held = np.nonzero((boxes[:, 0] >= boxes[b, 0]) & (boxes[:, 1] >= boxes[b, 1])
                          & (boxes[:, 2] <= boxes[b, 2]) & (boxes[:, 3] <= boxes[b, 3]))[0]
        held = held[held != b]
        if not len(held):
            continue
        owner = np.concatenate([np.full(loops[a].stop - loops[a].start, k) for k, a in enumerate(held)])
        vertices = np.concatenate([segments[loops[a], :2] for a in held])
        outside = np.bincount(owner, ~_inside(vertices[:, 0], vertices[:, 1], segments[part]), len(held))
        depth[held[outside == 0]] += 1
    return depth


def world_raster(world: World, resolution_m: float, margin_m: float = 1.0):
    """The walls rasterised: (occupied, x0, y0) with row 0 at the lowest y. A pixel is occupied
    when its centre lies inside a wall's closed polygon (one held inside another, as a map's
    free space is inside its walls, is a hole in it), so that a face is drawn within half a
    pixel of where it is, both ways (marking every pixel an outline passes through drew each
    face up to a pixel outside itself: doors a pixel narrower each side, walls hollow). A
    polygon too small to hold a pixel centre (a chair's leg) and a wall of one face (no
    polygon) occupy the pixels they pass through. The raster spans the walls plus a margin."""
    frame, rows, cols = GridFrame.covering(world.bounds, resolution_m, margin_m)
    if rows * cols > 400_000_000:
        raise ValueError(f"a {rows} x {cols} map is too large; choose a resolution coarser than {resolution_m} m")
    segments = world.segments
    loops, loose = _closed_polygons(segments)
    # A polygon held by an odd number of others is a hole (a map's free space within its walls):
    # its pixels count -1, the others' +1, and a pixel is a wall where the count is above 0.
    depth = _nesting_depths(segments, loops)
    edges = np.zeros((rows, cols + 1), dtype=np.int32)  # the count's steps along each row
    outlined = [segments[loose]]
    for part, d in zip(loops, depth):
        inside = _polygon_spans(segments[part], frame, rows, cols)
        if not len(inside):
            outlined.append(segments[part])
            continue
        sign = 1 if d % 2 == 0 else -1
        np.add.at(edges, (inside[:, 0], inside[:, 1]), sign)
        np.add.at(edges, (inside[:, 0], inside[:, 2]), -sign)
    occupied = np.cumsum(edges[:, :cols], axis=1) > 0
    lines = np.concatenate(outlined)
    if len(lines):
        occupied |= _core.rasterize_segments(lines, frame.x0, frame.y0, resolution_m, rows, cols).astype(bool)
    return occupied, frame.x0, frame.y0


def write_world_map(world: World, yaml_path: str | Path, resolution_m: float = 0.05, margin_m: float = 1.0) -> Path:
    """Writes the walls of ``world`` as map_server YAML + PGM at ``resolution_m``."""
    occupied, x0, y0 = world_raster(world, resolution_m, margin_m)
    return write_map(yaml_path, occupied, resolution_m, (x0, y0))


def world_from_spec(spec: str, seed: int = 0, radius_m: float = 0.276, movingai_cell_m: float = 0.5,
                    straighten_px: float | None = None, margin_m: float = 0.0) -> World:
    """A world from a generator kind (with ``seed``) or a map file path; a map file gets
    default endpoints: two far-apart points of its largest free region for a disc of
    ``radius_m`` plus ``margin_m`` (the planner's margins, so that the mission plans from and
    to them with its margin). Raises ValueError (or MapFileError) saying what is wrong."""
    from rotornav.config import WORLD_KINDS
    from rotornav.world.generators import generate
    from rotornav.world.raster import default_endpoints

    if spec in WORLD_KINDS:
        return generate(spec, seed, radius_m)
    path = Path(spec)
    if not path.exists():
        raise ValueError(f"'{spec}' is neither a world kind ({', '.join(WORLD_KINDS)}) nor an existing map file")
    world = load(path, movingai_cell_m, straighten_px)
    start, goal = default_endpoints(world, radius_m + margin_m)
    return world.with_endpoints(start, goal)
