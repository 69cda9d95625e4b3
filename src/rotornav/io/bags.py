"""ROS 1 bags, ROS 2 bags and MCAP files with sensor_msgs/LaserScan, through `rosbags` (extra `bags`)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from rotornav.io.laser_log import LaserLog, LogFileError, LogRecord, stamps_usable
from rotornav.sensors.laser import LaserScan

LASER_TYPES = ("sensor_msgs/msg/LaserScan", "sensor_msgs/LaserScan")


def read_bag(path: str | Path, topic: str | None = None) -> LaserLog:
    """The LaserScan messages of ``topic`` (or of the only laser topic) in a bag."""
    path = Path(path)
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise LogFileError(f"{path}: reading ROS bags and MCAP needs the 'bags' extra: pip install 'rotornav[bags]'") from None
    # A ROS 2 bag is its folder; a lone .db3 or .mcap file beside its metadata.yaml opens as that folder.
    target = path.parent if path.is_file() and path.suffix in (".db3", ".mcap") and (path.parent / "metadata.yaml").exists() else path
    records, skipped = [], Counter()
    try:
        with AnyReader([target], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            lasers = sorted({c.topic for c in reader.connections if c.msgtype in LASER_TYPES})
            if not lasers:
                raise LogFileError(f"{path}: no sensor_msgs/LaserScan topic in this bag")
            if topic is None and len(lasers) > 1:
                raise LogFileError(f"{path}: several LaserScan topics ({', '.join(lasers)}); choose one with --topic")
            chosen = topic or lasers[0]
            if chosen not in lasers:
                raise LogFileError(f"{path}: topic {chosen} holds no LaserScan; laser topics: {', '.join(lasers)}")
            for c in reader.connections:
                if c.topic != chosen:
                    skipped[c.msgtype] += c.msgcount
            conns = [c for c in reader.connections if c.topic == chosen]
            for conn, _, raw in reader.messages(connections=conns):
                msg = reader.deserialize(raw, conn.msgtype)
                stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                scan = LaserScan(np.asarray(msg.ranges, dtype=np.float64), float(msg.angle_min),
                                 float(msg.angle_increment), float(msg.range_min), float(msg.range_max), stamp)
                records.append(LogRecord(scan))
    except LogFileError:
        raise
    except Exception as error:  # rosbags raises its own error types per format
        raise LogFileError(f"{path}: cannot read bag ({type(error).__name__}: {error})") from None
    if not records:
        raise LogFileError(f"{path}: topic {chosen} has no messages")
    stamps = np.array([r.scan.stamp for r in records])
    return LaserLog(path, records, skipped, stamps_usable(stamps))
