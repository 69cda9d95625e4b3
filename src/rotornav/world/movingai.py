"""Moving AI benchmark files: maps (.map), and scenarios (.scen: start, goal and optimal
length per problem)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotornav.io.map_server import MapFileError

MOVINGAI_PASSABLE = frozenset(".GS")  # open ground, open ground, swamp (passable, slower)


def _ascii_lines(path: Path, what: str) -> list[str]:
    """The lines of a Moving AI text file; errors name the file."""
    try:
        return path.read_bytes().decode("ascii").replace("\r", "").split("\n")
    except OSError as error:
        raise MapFileError(f"{path}: cannot read {what} ({error.strerror})") from None
    except UnicodeDecodeError as error:
        raise MapFileError(f"{path}: not a text file (byte {error.start} is not ASCII): not a Moving AI {what}") from None


@dataclass(frozen=True)
class Scenario:
    """One problem: cells as (x = column, y = row from the top of the file) and the optimal
    8-connected length without corner cutting, in cells."""

    bucket: int
    map_name: str
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def read_scenarios(path: str | Path) -> list[Scenario]:
    """The problems of a .scen file (version 1, tab separated)."""
    path = Path(path)
    out = []
    lines = _ascii_lines(path, "scenario file")
    for number, line in enumerate(lines, 1):
        if not line.strip() or line.startswith("version"):
            continue
        parts = line.split("\t")
        if len(parts) != 9:
            raise MapFileError(f"{path}:{number}: a scenario has 9 tab-separated fields, found {len(parts)}")
        try:
            out.append(Scenario(int(parts[0]), Path(parts[1]).name, (int(parts[4]), int(parts[5])),
                                (int(parts[6]), int(parts[7])), float(parts[8])))
        except ValueError:
            raise MapFileError(f"{path}:{number}: scenario fields are not numbers: {line[:80]!r}") from None
    return out


def read_movingai(path: str | Path) -> np.ndarray:
    """Blocked cells of a Moving AI .map file, row 0 as in the file (the top)."""
    path = Path(path)
    lines = _ascii_lines(path, "map")
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0]] = parts[1]
        elif parts:
            raise MapFileError(f"{path}:{i + 1}: expected 'key value' in the header, got {lines[i]!r}")
        i += 1
    if i == len(lines):
        raise MapFileError(f"{path}: no 'map' line: not a Moving AI map")
    try:
        height, width = int(header["height"]), int(header["width"])
    except KeyError as key:
        raise MapFileError(f"{path}: header lacks {key.args[0]}") from None
    except ValueError:
        raise MapFileError(f"{path}: height and width must be integers, got {header}") from None
    if height < 1 or width < 1:
        raise MapFileError(f"{path}: height and width must be at least 1, got {height} x {width}")
    rows = lines[i + 1 : i + 1 + height]
    if len(rows) < height or any(len(r) != width for r in rows):
        bad = next((j for j, r in enumerate(rows) if len(r) != width), len(rows))
        raise MapFileError(
            f"{path}:{i + 2 + bad}: map row {bad} has {len(rows[bad]) if bad < len(rows) else 0} cells, header says width {width}"
        )
    grid = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(height, width)
    passable = np.isin(grid, np.frombuffer("".join(sorted(MOVINGAI_PASSABLE)).encode(), dtype=np.uint8))
    if not passable.any():
        raise MapFileError(f"{path}: no passable cell ({', '.join(sorted(MOVINGAI_PASSABLE))}) in the {height} x {width} map")
    return ~passable
