"""ROS map_server map files: a YAML description beside a PGM (or PNG) image.

Images are handled as arrays with row 0 at the top of the picture (the highest y), as
in the file; :func:`read_map` and :func:`write_map` also give and take the occupancy with
row 0 at the lowest y, the convention of every other raster in rotornav.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from rotornav.files import write_bytes_atomic, write_text_atomic

# Pixel values written for each state (map_server's trinary convention, negate = 0).
OCCUPIED_PIXEL = 0
FREE_PIXEL = 254
UNKNOWN_PIXEL = 205


class MapFileError(ValueError):
    """A map file could not be read; the message names the file and the problem."""


@dataclass(frozen=True)
class MapImage:
    """A map read from map_server files. ``occupied`` has row 0 at the lowest y; pixel
    (row, col) covers x from origin_x + col * resolution_m, y likewise."""

    occupied: np.ndarray
    resolution_m: float
    origin_x: float
    origin_y: float
    origin_yaw: float
    source: Path


def read_pgm(path: str | Path) -> np.ndarray:
    """Reads a binary (P5) or plain (P2) PGM into a 2D array, row 0 at the top."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise MapFileError(f"{path}: cannot read image ({error.strerror})") from None
    tokens: list[bytes] = []
    pos = 0
    # Header: magic, width, height, maxval, separated by whitespace, '#' comments allowed.
    while len(tokens) < 4:
        while pos < len(data) and data[pos : pos + 1].isspace():
            pos += 1
        if pos < len(data) and data[pos : pos + 1] == b"#":
            while pos < len(data) and data[pos : pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos : pos + 1].isspace() and data[pos : pos + 1] != b"#":
            pos += 1
        if start == pos:
            raise MapFileError(f"{path}: PGM header ends early (expected magic, width, height, maxval)")
        tokens.append(data[start:pos])
    magic = tokens[0]
    if magic not in (b"P5", b"P2"):
        raise MapFileError(f"{path}: not a PGM image (magic {magic[:8]!r}, expected P5 or P2)")
    try:
        width, height, maxval = (int(t) for t in tokens[1:4])
    except ValueError:
        raise MapFileError(f"{path}: PGM header has a non-integer size or maxval: {b' '.join(tokens[1:4])!r}") from None
    if width <= 0 or height <= 0 or not 0 < maxval < 65536:
        raise MapFileError(f"{path}: PGM header gives width {width}, height {height}, maxval {maxval}")
    if magic == b"P2":
        values = np.array(data[pos:].split(), dtype=np.int64)
        if values.size != width * height:
            raise MapFileError(f"{path}: PGM says {width} x {height} = {width * height} pixels, file holds {values.size}")
        return values.reshape(height, width)
    pos += 1  # the single whitespace byte after maxval
    dtype = np.dtype(">u2") if maxval > 255 else np.dtype(np.uint8)
    expected = width * height * dtype.itemsize
    body = data[pos:]
    if len(body) != expected:
        raise MapFileError(
            f"{path}: PGM says {width} x {height} pixels ({expected} bytes), file holds {len(body)} bytes of pixels"
        )
    return np.frombuffer(body, dtype=dtype).reshape(height, width).astype(np.int64)


def read_image(path: Path) -> tuple[np.ndarray, int]:
    """A grey image (row 0 at the top) and its maximum value; colour channels are averaged."""
    if path.suffix.lower() in (".pgm", ".pnm"):
        pixels = read_pgm(path)
        return pixels, 65535 if pixels.max(initial=0) > 255 else 255
    try:
        from PIL import Image

        with Image.open(path) as im:
            pixels = np.asarray(im)
    except FileNotFoundError:
        raise MapFileError(f"{path}: image file not found") from None
    except OSError as error:
        raise MapFileError(f"{path}: cannot read image ({error})") from None
    if pixels.ndim == 3:
        pixels = pixels[..., :3].mean(axis=2)  # map_server averages the colour channels
    return pixels.astype(np.float64), 255


def read_map(yaml_path: str | Path) -> MapImage:
    """Reads map_server files, honouring resolution, origin, negate and occupied_thresh."""
    yaml_path = Path(yaml_path)
    try:
        meta = yaml.safe_load(yaml_path.read_text())
    except OSError as error:
        raise MapFileError(f"{yaml_path}: cannot read map description ({error.strerror})") from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"{yaml_path}:{mark.line + 1}" if mark is not None else str(yaml_path)
        raise MapFileError(f"{where}: not valid YAML ({getattr(error, 'problem', error)})") from None
    if not isinstance(meta, dict):
        raise MapFileError(f"{yaml_path}: expected a mapping with image, resolution and origin")
    missing = [k for k in ("image", "resolution", "origin") if k not in meta]
    if missing:
        raise MapFileError(f"{yaml_path}: missing key(s) {', '.join(missing)} (map_server needs image, resolution, origin)")
    try:
        resolution = float(meta["resolution"])
    except (TypeError, ValueError):
        raise MapFileError(f"{yaml_path}: resolution must be a number, got {meta['resolution']!r}") from None
    if not (resolution > 0 and math.isfinite(resolution)):
        raise MapFileError(f"{yaml_path}: resolution must be a positive number of metres per pixel, got {resolution}")
    origin = meta["origin"]
    if not (isinstance(origin, (list, tuple)) and len(origin) in (2, 3)):
        raise MapFileError(f"{yaml_path}: origin must be [x, y, yaw], got {origin!r}")
    try:
        ox, oy = float(origin[0]), float(origin[1])
        oyaw = float(origin[2]) if len(origin) == 3 else 0.0
    except (TypeError, ValueError):
        raise MapFileError(f"{yaml_path}: origin must hold numbers, got {origin!r}") from None
    negate = meta.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise MapFileError(f"{yaml_path}: negate must be 0 or 1, got {negate!r}")
    try:
        occupied_thresh = float(meta.get("occupied_thresh", 0.65))
    except (TypeError, ValueError):
        raise MapFileError(f"{yaml_path}: occupied_thresh must be a number, got {meta.get('occupied_thresh')!r}") from None
    if not 0.0 <= occupied_thresh <= 1.0:
        raise MapFileError(f"{yaml_path}: occupied_thresh must lie in [0, 1], got {occupied_thresh}")
    image_path = Path(str(meta["image"]))
    if not image_path.is_absolute():
        image_path = yaml_path.parent / image_path
    if not image_path.exists():
        raise MapFileError(f"{yaml_path}: image {image_path} does not exist")
    pixels, maxval = read_image(image_path)
    mode = meta.get("mode", "trinary")
    if mode == "raw":
        occupied_top = pixels >= occupied_thresh * 100.0  # raw values are occupancy percentages
    else:
        value = pixels / maxval
        p = value if negate else 1.0 - value  # probability of occupancy, as map_server reads it
        occupied_top = p > occupied_thresh
    return MapImage(np.ascontiguousarray(occupied_top[::-1]), resolution, ox, oy, oyaw, yaml_path)


def write_map(
    yaml_path: str | Path,
    occupied: np.ndarray,
    resolution_m: float,
    origin_xy: tuple[float, float],
    known: np.ndarray | None = None,
) -> Path:
    """Writes ``occupied`` (row 0 at the lowest y) as map_server YAML + PGM beside it.

    Pixels not occupied are free, or unknown where ``known`` is given and False.
    """
    yaml_path = Path(yaml_path)
    if not (resolution_m > 0):
        raise ValueError(f"map resolution must be positive, got {resolution_m}")
    occ = np.asarray(occupied, dtype=bool)
    pixels = np.full(occ.shape, FREE_PIXEL, dtype=np.uint8)
    if known is not None:
        pixels[~np.asarray(known, dtype=bool)] = UNKNOWN_PIXEL
    pixels[occ] = OCCUPIED_PIXEL
    pixels = pixels[::-1]  # files have row 0 at the top
    rows, cols = pixels.shape
    pgm_path = yaml_path.with_suffix(".pgm")
    header = f"P5\n# rotornav map, {resolution_m} m/pixel\n{cols} {rows}\n255\n".encode()
    write_bytes_atomic(pgm_path, header + np.ascontiguousarray(pixels).tobytes())
    meta = {
        "image": pgm_path.name,
        "resolution": float(resolution_m),
        "origin": [float(origin_xy[0]), float(origin_xy[1]), 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        "mode": "trinary",
    }
    write_text_atomic(yaml_path, yaml.safe_dump(meta, sort_keys=False))
    return yaml_path


def write_grid_map(yaml_path: str | Path, grid, resolution_m: float | None = None, threshold: int | None = None,
                   free_of=None) -> Path:
    """Writes a SLAM grid's obstacles (OccupancyGrid.coarsen at ``resolution_m``, a whole
    multiple of its cell; default the cell) as map_server YAML + PGM. The grid holds hits
    only: with ``free_of(frame, shape)``, a bool raster of the cells known free (the beams'
    crossings), those are written free (the trinary map AMCL needs), the rest unknown."""
    coarse = grid.coarsen(resolution_m or grid.cell_m, None, threshold)
    known = coarse.blocked
    if free_of is not None:
        known = known | free_of(coarse, coarse.blocked.shape)
    return write_map(yaml_path, coarse.blocked, coarse.cell_m, (coarse.x0, coarse.y0), known=known)
