"""The types of recorded laser data: a log's records (scan and reference pose) behind one
interface (``len``, ``[i]``), and the error its readers raise."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from rotornav.geometry import Pose2
from rotornav.sensors.laser import LaserScan


class LogFileError(ValueError):
    """A log could not be read; the message names the file and, where it applies, the line."""


@dataclass(frozen=True)
class LogRecord:
    """One laser message of a log: the scan and, where the log has one, its reference pose."""

    scan: LaserScan
    reference: Pose2 | None = None


@dataclass
class LaserLog:
    """The laser messages of a log in recorded order. ``skipped`` counts the other messages
    by type; ``stamps_usable`` is False when the log's times are not strictly increasing
    (the scans are then stamped 0, 1, 2, ...)."""

    path: Path
    records: list[LogRecord]
    skipped: Counter = field(default_factory=Counter)
    stamps_usable: bool = True

    def __len__(self) -> int:
        return len(self.records)

    def __getitem__(self, i: int) -> LogRecord:
        return self.records[i]

    @property
    def has_reference(self) -> bool:
        return bool(self.records) and all(r.reference is not None for r in self.records)


MAX_RANGE_M = 1000.0  # no planar laser reads farther: a larger reading (or limit) is garbage, read as no return


def refuse_unusable(path: Path, records: list[LogRecord]) -> None:
    """Raises LogFileError when no scan of ``records`` holds a single usable reading."""
    if not any(r.scan.valid.any() for r in records):
        limit = records[0].scan.range_max if records else math.nan
        raise LogFileError(f"{path}: no usable reading: every range is NaN, inf, zero, negative, "
                           f"or beyond the range limit ({limit:g} m) or {MAX_RANGE_M:g} m")


def stamps_usable(stamps) -> bool:
    """True when at least 95 % of the steps between stamps are positive: logs printed with
    few digits repeat their times, and then the times say nothing about the motion."""
    import numpy as np

    steps = np.diff(np.asarray(stamps, dtype=float))
    return bool(len(steps) == 0 or np.mean(steps > 0) >= 0.95)


__all__ = ["MAX_RANGE_M", "LaserLog", "LogFileError", "LogRecord", "refuse_unusable", "stamps_usable"]
