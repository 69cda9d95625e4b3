"""CARMEN laser logs (.log, .clf, gzipped or not): FLASER and ROBOTLASER1 messages, read;
ROBOTLASER1, written.

FLASER beams span 180 deg from -90 deg (right) to +90 deg (left). For 181 or 361 beams
the first and last beam lie on those limits (spacing pi / (n - 1)). The classic 180-beam
SICK logs are read as CARMEN lays them out: the first beam at -90 deg, steps of
180 deg / n, the last at +89 deg. Against the reference poses of the shared Intel and
ACES logs, that layout leaves no sideways bias in the motion between consecutive scans
(median -0.07 cm on both), where beam centres (half a step further on) leave +0.78 and
+0.93 cm, and half a step back -0.74 and -0.87 cm: a layout turned by 0.5 deg turns every
relative motion by as much. The pose fields of each line are kept as its reference pose.
"""

from __future__ import annotations

import gzip
import math
from collections import Counter
from pathlib import Path

import numpy as np

from rotornav.files import write_text_atomic
from rotornav.geometry import Pose2
from rotornav.io.laser_log import LaserLog, LogFileError, LogRecord, stamps_usable
from rotornav.sensors.laser import LaserScan


def flaser_angles(n: int) -> tuple[float, float]:
    """(angle_min, increment) of an n-beam FLASER message."""
    if n == 180:
        return -math.pi / 2, math.pi / n
    return -math.pi / 2, math.pi / (n - 1)


def _floats(tokens: list[str], where: str, what: str) -> list[float]:
    try:
        return [float(t) for t in tokens]
    except ValueError:
        raise LogFileError(f"{where}: {what} holds a non-number: {' '.join(tokens)[:80]}") from None


def read_carmen(path: str | Path, range_max_m: float | None = None) -> LaserLog:
    """Reads the laser messages of a CARMEN log.

    ``range_max_m`` None finds the no-return marker: a largest reading repeated in at
    least 5 % of the scans (50 m or 81.91 m on SICK logs) marks no return, and the limit is
    set just below it.
    """
    path = Path(path)
    opener = gzip.open if path.suffix == ".gz" else open
    raw: list[tuple[np.ndarray, float, float, float, Pose2, int]] = []  # ranges, amin, inc, stamp, ref, line
    skipped: Counter = Counter()
    try:
        with opener(path, "rt", errors="replace") as f:
            for number, line in enumerate(f, 1):
                tokens = line.split()
                if not tokens or tokens[0].startswith("#"):
                    continue
                kind, where = tokens[0], f"{path}:{number}"
                if kind == "FLASER":
                    raw.append(_flaser(tokens, where, number))
                elif kind == "ROBOTLASER1":
                    raw.append(_robotlaser(tokens, where, number))
                else:
                    skipped[kind] += 1
    except OSError as error:
        raise LogFileError(f"{path}: cannot read log ({error})") from None
    if not raw:
        raise LogFileError(f"{path}: no laser message (FLASER or ROBOTLASER1) in this log")
    if range_max_m is None:
        maxima = Counter(round(float(r.max()), 3) for r, *_ in raw)
        value, count = maxima.most_common(1)[0]
        range_max_m = value - 0.005 if count >= 0.05 * len(raw) else max(maxima)
    stamps = np.array([s for _, _, _, s, _, _ in raw])
    usable = stamps_usable(stamps)
    records = []
    for k, (ranges, amin, inc, stamp, ref, _) in enumerate(raw):
        records.append(LogRecord(LaserScan(ranges, amin, inc, 0.0, range_max_m, stamp if usable else float(k)), ref))
    return LaserLog(path, records, skipped, usable)


def _flaser(tokens: list[str], where: str, number: int):
    try:
        n = int(tokens[1])
    except (IndexError, ValueError):
        raise LogFileError(f"{where}: FLASER needs a beam count after the name") from None
    if n < 2 or len(tokens) < 2 + n + 9:
        raise LogFileError(f"{where}: FLASER with {n} beams needs {2 + n + 9} fields, found {len(tokens)}")
    ranges = np.array(_floats(tokens[2 : 2 + n], where, "FLASER ranges"))
    x, y, theta = _floats(tokens[2 + n : 5 + n], where, "FLASER pose")
    stamp = _floats([tokens[-1]], where, "FLASER logger timestamp")[0]
    amin, inc = flaser_angles(n)
    return ranges, amin, inc, stamp, Pose2(x, y, theta), number


def _robotlaser(tokens: list[str], where: str, number: int):
    # ROBOTLASER1 type start fov res max_range accuracy remission_mode n r1..rn m rem1..remm
    #   laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fwd side turn ts host logger_ts
    try:
        start = float(tokens[2])
        n = int(tokens[8])
        m = int(tokens[9 + n])
    except (IndexError, ValueError):
        raise LogFileError(f"{where}: ROBOTLASER1 header fields are malformed") from None
    base = 10 + n + m
    if n < 2 or len(tokens) < base + 14:
        raise LogFileError(f"{where}: ROBOTLASER1 with {n} beams and {m} remissions needs {base + 14} fields, found {len(tokens)}")
    ranges = np.array(_floats(tokens[9 : 9 + n], where, "ROBOTLASER1 ranges"))
    lx, ly, lt = _floats(tokens[base : base + 3], where, "ROBOTLASER1 laser pose")
    stamp = _floats([tokens[-1]], where, "ROBOTLASER1 logger timestamp")[0]
    resolution = _floats([tokens[4]], where, "ROBOTLASER1 angular resolution")[0]
    return ranges, start, resolution, stamp, Pose2(lx, ly, lt), number


def write_carmen(path: str | Path, records: list[LogRecord], no_return_m: float | None = None) -> Path:
    """Writes scans as a CARMEN log of ROBOTLASER1 lines (any field of view), each with its
    reference pose as the laser's and the robot's pose (the origin where it has none) and its
    stamp. A beam with no return is written as ``no_return_m`` (default: just past the
    scan's range_max), which read_carmen finds again as the no-return marker."""
    lines = ["# written by rotornav: ROBOTLASER1 type start fov res max_range accuracy remission_mode n ranges "
             "0 laser_pose robot_pose tv rv fwd side turn ts host logger_ts"]
    for record in records:
        scan, ref = record.scan, record.reference or Pose2()
        marker = no_return_m if no_return_m is not None else scan.range_max + 0.01
        ranges = np.where(scan.valid, scan.ranges, marker)
        n = len(ranges)
        pose = f"{ref.x:.6f} {ref.y:.6f} {ref.psi:.7f}"
        lines.append(f"ROBOTLASER1 0 {scan.angle_min:.9f} {(n - 1) * scan.angle_increment:.9f} {scan.angle_increment:.9f} "
                     f"{scan.range_max:g} 0.01 0 {n} " + " ".join(f"{r:.4f}" for r in ranges)
                     + f" 0 {pose} {pose} 0 0 0 0 0 {scan.stamp:.6f} rotornav {scan.stamp:.6f}")
    return write_text_atomic(Path(path), "\n".join(lines) + "\n")
