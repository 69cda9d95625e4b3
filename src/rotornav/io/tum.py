"""TUM trajectory files: one pose a line, `t x y z qx qy qz qw` (planar poses: z = 0)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from rotornav.files import write_text_atomic
from rotornav.geometry import Pose2


def write_tum(path: str | Path, stamps, poses: list[Pose2], z_m=None) -> Path:
    """Writes planar poses as a TUM trajectory (rotation about z by psi), each at height
    ``z_m`` (m, up; one value or one per pose; default 0: a robot on the floor)."""
    if len(stamps) != len(poses):
        raise ValueError(f"{len(stamps)} stamps for {len(poses)} poses")
    z = np.broadcast_to(np.asarray(0.0 if z_m is None else z_m, dtype=float), (len(poses),))
    lines = [
        f"{t:.6f} {p.x:.6f} {p.y:.6f} {h:.6f} 0 0 {math.sin(p.psi / 2):.9f} {math.cos(p.psi / 2):.9f}"
        for t, p, h in zip(stamps, poses, z)
    ]
    header = "# timestamp_s x_m y_m z_m qx qy qz qw (rotornav frame: x, y level, z up; the rotation about z by the heading)\n"
    return write_text_atomic(path, header + "\n".join(lines) + ("\n" if lines else ""))


def read_tum(path: str | Path) -> tuple[np.ndarray, list[Pose2]]:
    """Reads a TUM trajectory as stamps and planar poses (the yaw of each rotation)."""
    path = Path(path)
    stamps, poses = [], []
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) != 8:
            raise ValueError(f"{path}:{number}: a TUM line has 8 fields (t x y z qx qy qz qw), found {len(parts)}")
        t, x, y, _, qx, qy, qz, qw = (float(v) for v in parts)
        yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        stamps.append(t)
        poses.append(Pose2(x, y, yaw))
    return np.array(stamps), poses
