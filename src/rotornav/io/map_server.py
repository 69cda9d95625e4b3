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


MAX_PIXELS = 50_000_000  # a 350 m square at 5 cm: larger is not a building's map (and would take GBs)
# Full scale of each Pillow mode read as grey: 8-bit, 16-bit (PNG, and PGM scaled to it by Pillow), colour.
_FULL_SCALE = {"L": 255, "LA": 255, "RGB": 255, "RGBA": 255, "I;16": 65535, "I;16B": 65535, "I;16L": 65535, "I": 65535}


def read_image(path: str | Path) -> np.ndarray:
    """A map image (PGM P2/P5 or PNG, 8 or 16 bits, grey or colour; Pillow decodes it) as
    grey values from 0 (black) to 1 (white), row 0 at the top. Colour channels are averaged,
    as map_server does; alpha is ignored."""
    from PIL import Image

    path = Path(path)
    try:
        with Image.open(path) as im:
            if im.width * im.height > MAX_PIXELS:
                raise MapFileError(f"{path}: image of {im.width} x {im.height} pixels is too large (at most {MAX_PIXELS:,})")
            im.load()
            if im.mode not in _FULL_SCALE:
                im = im.convert("RGB")  # palette, bilevel, CMYK...: as the colours they show
            full, pixels = _FULL_SCALE[im.mode], np.asarray(im)
    except FileNotFoundError:
        raise MapFileError(f"{path}: image file not found") from None
    except MapFileError:
        raise
    except (OSError, ValueError, SyntaxError, EOFError, MemoryError, Image.DecompressionBombError) as error:
        # Pillow's decoders raise these for a corrupt or cut file (SyntaxError for a bad PGM header,
        # MemoryError for a chunk whose length field claims gigabytes).
        raise MapFileError(f"{path}: cannot decode image ({type(error).__name__}: {error})") from None
    if pixels.size == 0:
        raise MapFileError(f"{path}: image has no pixels")
    if pixels.ndim == 3:
        pixels = pixels[..., :3].mean(axis=2) if pixels.shape[2] >= 3 else pixels[..., 0]
    if pixels.max() > full:
        raise MapFileError(f"{path}: pixel values up to {pixels.max()} exceed the {full} of a {im.mode} image")
    return pixels.astype(np.float64) / full


def _number(meta: dict, key: str, where: Path, default=None) -> float:
    """A YAML value that must be a number (a bool is not one: ``resolution: true`` is refused)."""
    value = meta.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MapFileError(f"{where}: {key} must be a number, got {value!r}")
    return float(value)


def read_map(yaml_path: str | Path) -> MapImage:
    """Reads map_server files, honouring resolution, origin, negate and occupied_thresh."""
    yaml_path = Path(yaml_path)
    try:
        meta = yaml.safe_load(yaml_path.read_text())
    except OSError as error:
        raise MapFileError(f"{yaml_path}: cannot read map description ({error.strerror})") from None
    except UnicodeDecodeError:
        raise MapFileError(f"{yaml_path}: not a text file (a map description is YAML)") from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"{yaml_path}:{mark.line + 1}" if mark is not None else str(yaml_path)
        raise MapFileError(f"{where}: not valid YAML ({getattr(error, 'problem', error)})") from None
    if not isinstance(meta, dict):
        raise MapFileError(f"{yaml_path}: expected a mapping with image, resolution and origin")
    missing = [k for k in ("image", "resolution", "origin") if k not in meta]
    if missing:
        raise MapFileError(f"{yaml_path}: missing key(s) {', '.join(missing)} (map_server needs image, resolution, origin)")
    resolution = _number(meta, "resolution", yaml_path)
    if not (resolution > 0 and math.isfinite(resolution)):
        raise MapFileError(f"{yaml_path}: resolution must be a positive number of metres per pixel, got {resolution}")
    origin = meta["origin"]
    if not (isinstance(origin, (list, tuple)) and len(origin) in (2, 3)):
        raise MapFileError(f"{yaml_path}: origin must be [x, y, yaw], got {origin!r}")
    ox, oy, oyaw = (_number(dict(enumerate(origin)), i, yaml_path, 0.0) for i in range(3))
    if not all(math.isfinite(v) for v in (ox, oy, oyaw)):
        raise MapFileError(f"{yaml_path}: origin must hold finite numbers, got {origin!r}")
    negate = meta.get("negate", 0)
    if negate not in (0, 1) or isinstance(negate, float):
        raise MapFileError(f"{yaml_path}: negate must be 0 or 1, got {negate!r}")
    occupied_thresh = _number(meta, "occupied_thresh", yaml_path, 0.65)
    if not 0.0 <= occupied_thresh <= 1.0:
        raise MapFileError(f"{yaml_path}: occupied_thresh must lie in [0, 1], got {occupied_thresh}")
    if not isinstance(meta["image"], str) or not meta["image"]:
        raise MapFileError(f"{yaml_path}: image must be a file name, got {meta['image']!r}")
    image_path = Path(meta["image"])
    if not image_path.is_absolute():
        image_path = yaml_path.parent / image_path
    if not image_path.is_file():
        raise MapFileError(f"{yaml_path}: image {image_path} does not exist")
    value = read_image(image_path)
    mode = meta.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapFileError(f"{yaml_path}: mode must be trinary, scale or raw, got {mode!r}")
    if mode == "raw":
        occupied_top = value * 255.0 >= occupied_thresh * 100.0  # raw values are occupancy percentages
    else:
        p = value if negate else 1.0 - value  # probability of occupancy, as map_server reads it
        occupied_top = p > occupied_thresh
    if not occupied_top.any():
        raise MapFileError(f"{yaml_path}: no pixel of {image_path.name} is occupied (occupied_thresh {occupied_thresh}): a map without walls")
    if occupied_top.all():
        raise MapFileError(f"{yaml_path}: every pixel of {image_path.name} is occupied: a map without free space")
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
    coarse, known = grid_trinary(grid, resolution_m, threshold, free_of)
    return write_map(yaml_path, coarse.blocked, coarse.cell_m, (coarse.x0, coarse.y0), known=known)


def grid_trinary(grid, resolution_m: float | None = None, threshold: int | None = None, free_of=None):
    """A SLAM grid as a trinary map: (the coarse grid, whose ``blocked`` are the obstacles;
    ``known``, the cells that are obstacles or known free). Arguments as :func:`write_grid_map`."""
    coarse = grid.coarsen(resolution_m or grid.cell_m, None, threshold)
    known = coarse.blocked
    if free_of is not None:
        known = known | free_of(coarse, coarse.blocked.shape)
    return coarse, known
