"""ROS 1 bags, ROS 2 bags and MCAP files with sensor_msgs/LaserScan, read and written
through `rosbags` (extra `bags`)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from rotornav.io.laser_log import MAX_RANGE_M, LaserLog, LogFileError, LogRecord, refuse_unusable, stamps_usable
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
                # A range limit past any laser's reach is garbage: readings beyond MAX_RANGE_M are no return.
                scan = LaserScan(np.asarray(msg.ranges, dtype=np.float64), float(msg.angle_min), float(msg.angle_increment),
                                 float(msg.range_min), min(float(msg.range_max), MAX_RANGE_M), stamp)
                records.append(LogRecord(scan))
    except LogFileError:
        raise
    except Exception as error:  # rosbags raises its own error types per format
        raise LogFileError(f"{path}: cannot read bag ({type(error).__name__}: {error})") from None
    if not records:
        raise LogFileError(f"{path}: topic {chosen} has no messages")
    refuse_unusable(path, records)
    stamps = np.array([r.scan.stamp for r in records])
    return LaserLog(path, records, skipped, stamps_usable(stamps))


def write_bag(path: str | Path, scans: list[LaserScan], topic: str = "/scan", storage: str = "sqlite3") -> Path:
    """The scans as sensor_msgs/LaserScan on ``topic`` in a ROS 2 bag folder (``storage``
    sqlite3 or mcap), as a driver writes them: a beam with no return reads 0."""
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise LogFileError(f"{path}: writing ROS bags needs the 'bags' extra: pip install 'rotornav[bags]'") from None
    store = get_typestore(Stores.ROS2_HUMBLE)
    msg_type = store.types["sensor_msgs/msg/LaserScan"]
    header, stamp = store.types["std_msgs/msg/Header"], store.types["builtin_interfaces/msg/Time"]
    plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[storage]
    with Writer(Path(path), version=8, storage_plugin=plugin) as writer:
        conn = writer.add_connection(topic, msg_type.__msgtype__, typestore=store)
        for scan in scans:
            sec, nsec = int(scan.stamp), int(round((scan.stamp % 1) * 1e9))
            ranges = np.where(scan.valid, scan.ranges, 0.0).astype(np.float32)
            end = scan.angle_min + scan.angle_increment * (len(ranges) - 1)
            msg = msg_type(header(stamp(sec, nsec), "laser"), scan.angle_min, end, scan.angle_increment, 0.0, 0.025,
                           scan.range_min, scan.range_max, ranges, np.zeros(0, dtype=np.float32))
            writer.write(conn, sec * 10**9 + nsec, store.serialize_cdr(msg, msg_type.__msgtype__))
    return Path(path)
