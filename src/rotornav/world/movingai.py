"""Moving AI benchmark scenarios (.scen): start, goal and optimal length per problem."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rotornav.io.map_server import MapFileError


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
    lines = path.read_text().replace("\r", "").split("\n")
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
