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
import zlib
from collections import Counter
from pathlib import Path

import numpy as np

from rotornav.files import write_text_atomic
from rotornav.geometry import Pose2
from rotornav.io.laser_log import MAX_RANGE_M, LaserLog, LogFileError, LogRecord, refuse_unusable, stamps_usable
from rotornav.sensors.laser import LaserScan


MAX_BEAMS = 100_000  # no planar laser has more; a larger count is a corrupt line
MAX_COORDINATE_M = 1e6  # a reference pose farther out than this is garbage, not a building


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


def _finite(tokens: list[str], where: str, what: str, limit: float = math.inf) -> list[float]:
    """Numbers that must be finite (a pose, a stamp, an angle) and within +-``limit``."""
    values = _floats(tokens, where, what)
    if not all(math.isfinite(v) and abs(v) <= limit for v in values):
        bound = "finite" if limit == math.inf else f"finite and within {limit:g}"
        raise LogFileError(f"{where}: {what} must be {bound}, got {' '.join(tokens)[:80]}")
    return values


def _ranges(tokens: list[str], where: str, what: str) -> np.ndarray:
    """A scan's readings; NaN, inf, zero, negative and beyond MAX_RANGE_M are no return (inf)."""
    r = np.array(_floats(tokens, where, what))
    with np.errstate(invalid="ignore"):
        return np.where((r > 0) & (r <= MAX_RANGE_M), r, np.inf)


def _count(token: str, where: str, what: str) -> int:
    try:
        n = int(token)
    except ValueError:
        raise LogFileError(f"{where}: {what} must be a whole number, got {token[:20]!r}") from None
    if not 0 <= n <= MAX_BEAMS:
        raise LogFileError(f"{where}: {what} must lie in 0 to {MAX_BEAMS}, got {n}")
    return n


def read_carmen(path: str | Path, range_max_m: float | None = None) -> LaserLog:
    """Reads the laser messages of a CARMEN log.

    ``range_max_m`` None finds the no-return marker: a largest reading repeated in at
    least 5 % of the scans (50 m or 81.91 m on SICK logs) marks no return, and the limit is
    set just below it. Readings that are not a positive number up to MAX_RANGE_M are no
    return. Raises LogFileError naming the file (and line) for anything it cannot take: a
    corrupt gzip, a field count that disagrees with the beam count, a pose that is not a
    finite number, or a log with no usable reading.
    """
    path = Path(path)
    if range_max_m is not None and not (0 < range_max_m <= MAX_RANGE_M):
        raise ValueError(f"the range limit must be a positive number of metres up to {MAX_RANGE_M:g}, got {range_max_m}")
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
    except (OSError, EOFError, zlib.error) as error:  # a corrupt or cut gzip too
        raise LogFileError(f"{path}: cannot read log ({type(error).__name__}: {error})") from None
    if not raw:
        raise LogFileError(f"{path}: no laser message (FLASER or ROBOTLASER1) in this log")
    if range_max_m is None:
        maxima = Counter(round(float(r[np.isfinite(r)].max()), 3) for r, *_ in raw if np.isfinite(r).any())
        if not maxima:
            raise LogFileError(f"{path}: no usable reading: every range is NaN, inf, zero, negative or beyond {MAX_RANGE_M:g} m")
        value, count = maxima.most_common(1)[0]
        range_max_m = value - 0.005 if count >= 0.05 * len(raw) else max(maxima)
        if range_max_m <= 0:
            raise LogFileError(f"{path}: no usable reading: every return reads {value} m, the no-return marker")
    stamps = np.array([s for _, _, _, s, _, _ in raw])
    usable = stamps_usable(stamps)
    records = []
    for k, (ranges, amin, inc, stamp, ref, _) in enumerate(raw):
        records.append(LogRecord(LaserScan(ranges, amin, inc, 0.0, range_max_m, stamp if usable else float(k)), ref))
    refuse_unusable(path, records)  # all at the no-return marker, say
    return LaserLog(path, records, skipped, usable)


def _flaser(tokens: list[str], where: str, number: int):
    # FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_timestamp ipc_hostname logger_timestamp
    if len(tokens) < 2:
        raise LogFileError(f"{where}: FLASER needs a beam count after the name")
    n = _count(tokens[1], where, "FLASER beam count")
    if n < 2 or len(tokens) != 2 + n + 9:
        raise LogFileError(f"{where}: FLASER with {n} beams needs {2 + n + 9} fields, found {len(tokens)} "
                           "(at least 2 beams; a beam count that disagrees with the readings is refused)")
    ranges = _ranges(tokens[2 : 2 + n], where, "FLASER ranges")
    x, y = _finite(tokens[2 + n : 4 + n], where, "FLASER pose", MAX_COORDINATE_M)
    theta = _finite([tokens[4 + n]], where, "FLASER heading")[0]
    stamp = _finite([tokens[-1]], where, "FLASER logger timestamp")[0]
    amin, inc = flaser_angles(n)
    return ranges, amin, inc, stamp, Pose2(x, y, theta), number


def _robotlaser(tokens: list[str], where: str, number: int):
    # ROBOTLASER1 type start fov res max_range accuracy remission_mode n r1..rn m rem1..remm
    #   laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fwd side turn ts host logger_ts
    if len(tokens) < 10:
        raise LogFileError(f"{where}: ROBOTLASER1 header fields are missing ({len(tokens)} fields)")
    n = _count(tokens[8], where, "ROBOTLASER1 beam count")
    if len(tokens) < 10 + n:
        raise LogFileError(f"{where}: ROBOTLASER1 with {n} beams needs at least {10 + n} fields, found {len(tokens)}")
    m = _count(tokens[9 + n], where, "ROBOTLASER1 remission count")
    base = 10 + n + m
    if n < 2 or len(tokens) != base + 14:
        raise LogFileError(f"{where}: ROBOTLASER1 with {n} beams and {m} remissions needs {base + 14} fields, found {len(tokens)} "
                           "(at least 2 beams)")
    start, resolution = _finite([tokens[2], tokens[4]], where, "ROBOTLASER1 start angle and angular resolution", 2 * math.pi)
    if resolution == 0 or abs(resolution) * (n - 1) > 2 * math.pi + 1e-6:
        raise LogFileError(f"{where}: ROBOTLASER1 angular resolution must be non-zero and span at most 360 deg "
                           f"over {n} beams, got {resolution}")
    ranges = _ranges(tokens[9 : 9 + n], where, "ROBOTLASER1 ranges")
    lx, ly = _finite(tokens[base : base + 2], where, "ROBOTLASER1 laser pose", MAX_COORDINATE_M)
    lt = _finite([tokens[base + 2]], where, "ROBOTLASER1 laser heading")[0]
    stamp = _finite([tokens[-1]], where, "ROBOTLASER1 logger timestamp")[0]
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
