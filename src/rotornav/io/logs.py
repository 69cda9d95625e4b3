"""Recorded laser data: one reader (open_log) over CARMEN logs and ROS bags, by the file's name."""

from __future__ import annotations

from pathlib import Path

from rotornav.io.bags import read_bag
from rotornav.io.carmen import read_carmen
from rotornav.io.laser_log import LaserLog, LogFileError, LogRecord, stamps_usable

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
        return read_bag(path, topic)
    if kind == "carmen":
        return read_carmen(path, range_max_m)
    raise LogFileError(f"{path}: unknown log format (use CARMEN .log/.clf[.gz], ROS .bag, a ROS 2 bag folder, .db3 or .mcap)")


__all__ = ["LaserLog", "LogFileError", "LogRecord", "is_log_path", "open_log", "stamps_usable"]
