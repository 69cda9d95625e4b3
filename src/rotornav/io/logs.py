"""Recorded laser data: one interface (``len``, ``[i]``) over CARMEN logs and ROS bags."""

from __future__ import annotations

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


def stamps_usable(stamps) -> bool:
    """True when at least 95 % of the steps between stamps are positive: logs printed with
    few digits repeat their times, and then the times say nothing about the motion."""
    import numpy as np

    steps = np.diff(np.asarray(stamps, dtype=float))
    return bool(len(steps) == 0 or np.mean(steps > 0) >= 0.95)


BAG_SUFFIXES = (".bag", ".mcap", ".db3")
CARMEN_SUFFIXES = (".log", ".clf")


def _log_format(path: Path) -> str | None:
    """'bag' (a ROS 2 bag folder, or a bag or MCAP file), 'carmen', or None, by the name."""
    name = path.name.lower().removesuffix(".gz")
    if path.is_dir() or name.endswith(BAG_SUFFIXES):
        return "bag"
    return "carmen" if name.endswith(CARMEN_SUFFIXES) else None


def is_log_path(path: str | Path) -> bool:
    """True when ``path`` names a laser log open_log reads (by its name, or a bag folder:
    one that holds a metadata.yaml)."""
    path = Path(path)
    if path.is_dir():
        return (path / "metadata.yaml").exists()
    return _log_format(path) is not None


def open_log(path: str | Path, topic: str | None = None, range_max_m: float | None = None) -> LaserLog:
    """Reads a laser log: CARMEN (``.log``, ``.clf``, optionally ``.gz``), or a ROS 1 bag,
    ROS 2 bag (its folder or file) or MCAP file with sensor_msgs/LaserScan on ``topic``."""
    path = Path(path)
    if not path.exists():
        raise LogFileError(f"{path}: no such file or folder")
    kind = _log_format(path)
    if kind == "bag":
        from rotornav.io.bags import read_bag

        return read_bag(path, topic)
    if kind == "carmen":
        from rotornav.io.carmen import read_carmen

        return read_carmen(path, range_max_m)
    raise LogFileError(f"{path}: unknown log format (use CARMEN .log/.clf[.gz], ROS .bag, a ROS 2 bag folder, .db3 or .mcap)")
