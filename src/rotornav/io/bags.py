"""ROS 1 bags, ROS 2 bags and MCAP files: sensor_msgs/LaserScan read from them, and a run
(scans, transforms, maps, paths, commands) written as one; through `rosbags` (extra `bags`)."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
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


@dataclass
class TimedPoses:
    """Poses of ``child`` in ``parent`` over time, for /tf: stamps (s), x, y, z (m), psi (rad)."""

    parent: str
    child: str
    t_s: np.ndarray
    xyz_m: np.ndarray   # (n, 3)
    psi_rad: np.ndarray


@dataclass
class TimedGrid:
    """One occupancy map for /map: ``occupancy`` rows along y, columns along x, values 0..100
    or -1 unknown; ``origin_xy_m`` is the lower-left corner of cell (0, 0) in ``frame``."""

    t_s: float
    occupancy: np.ndarray
    origin_xy_m: tuple[float, float]
    cell_m: float
    frame: str = "map"


@dataclass
class TimedPath:
    """One nav_msgs/Path on ``topic``: positions (m) with headings (rad) in ``frame``, stamped at ``t_s``."""

    topic: str
    t_s: float
    xy_m: np.ndarray     # (n, 2)
    psi_rad: np.ndarray  # (n,)
    z_m: float = 0.0
    frame: str = "map"


@dataclass
class RunBag:
    """What a run's ROS 2 bag holds, as plain arrays (the rotornav frame is ROS's REP 103:
    x forward, y left, z up)."""

    scans: list[LaserScan] = field(default_factory=list)        # /scan, frame "laser"
    poses: list[TimedPoses] = field(default_factory=list)       # /tf
    static: list[tuple[str, str]] = field(default_factory=list)  # /tf_static, identity (parent, child)
    grids: list[TimedGrid] = field(default_factory=list)        # /map
    paths: list[TimedPath] = field(default_factory=list)        # nav_msgs/Path, each on its own topic
    twist_t_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    twist: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))  # /cmd_vel: vx, vy, vz (m/s), yaw rate (rad/s), body frame


def _ns(t_s: float) -> int:
    return round(float(t_s) * 1e9)


def write_run_bag(path: str | Path, bag: RunBag, storage: str = "mcap") -> Path:
    """The run as a ROS 2 bag folder (``storage`` mcap or sqlite3), which ``ros2 bag play``,
    RViz (through the play) and Foxglove open: LaserScan on /scan (a beam with no return
    reads 0, as drivers write it), TFMessage on /tf and /tf_static, OccupancyGrid on /map, a
    Path per topic, Twist on /cmd_vel. The folder must not exist."""
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise LogFileError(f"{path}: writing ROS bags needs the 'bags' extra: pip install 'rotornav[bags]'") from None
    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Vector3, Quaternion, Point, Pose = (T[f"geometry_msgs/msg/{n}"] for n in ("Vector3", "Quaternion", "Point", "Pose"))
    Transform, TransformStamped, PoseStamped = (T[f"geometry_msgs/msg/{n}"] for n in ("Transform", "TransformStamped", "PoseStamped"))
    TFMessage, Twist, Path_ = T["tf2_msgs/msg/TFMessage"], T["geometry_msgs/msg/Twist"], T["nav_msgs/msg/Path"]
    Grid, MapMetaData, Scan = T["nav_msgs/msg/OccupancyGrid"], T["nav_msgs/msg/MapMetaData"], T["sensor_msgs/msg/LaserScan"]

    def stamp(t_s: float):
        ns = _ns(t_s)
        return Time(ns // 10**9, ns % 10**9)

    def yaw(psi: float):
        return Quaternion(0.0, 0.0, math.sin(psi / 2), math.cos(psi / 2))

    def tf(t_s, parent, child, x, y, z, psi):
        return TransformStamped(Header(stamp(t_s), parent), child, Transform(Vector3(x, y, z), yaw(psi)))

    messages = []  # (t_ns, topic, message)
    for scan in bag.scans:
        ranges = np.where(scan.valid, scan.ranges, 0.0).astype(np.float32)
        end = scan.angle_min + scan.angle_increment * (len(ranges) - 1)
        messages.append((_ns(scan.stamp), "/scan", Scan(Header(stamp(scan.stamp), "laser"), scan.angle_min, end,
                                                         scan.angle_increment, 0.0, 0.0, scan.range_min, scan.range_max,
                                                         ranges, np.zeros(0, dtype=np.float32))))
    t_first = min([m[0] for m in messages] + [_ns(p.t_s[0]) for p in bag.poses if len(p.t_s)], default=0)
    if bag.static:
        messages.append((t_first, "/tf_static", TFMessage([tf(t_first * 1e-9, a, b, 0.0, 0.0, 0.0, 0.0) for a, b in bag.static])))
    for p in bag.poses:
        for t, (x, y, z), psi in zip(p.t_s, p.xyz_m, p.psi_rad):
            messages.append((_ns(t), "/tf", TFMessage([tf(t, p.parent, p.child, x, y, z, psi)])))
    for g in bag.grids:
        h, w = g.occupancy.shape
        info = MapMetaData(stamp(g.t_s), float(g.cell_m), w, h, Pose(Point(g.origin_xy_m[0], g.origin_xy_m[1], 0.0), yaw(0.0)))
        messages.append((_ns(g.t_s), "/map", Grid(Header(stamp(g.t_s), g.frame), info, np.ascontiguousarray(g.occupancy, dtype=np.int8).ravel())))
    for p in bag.paths:
        head = Header(stamp(p.t_s), p.frame)
        half = 0.5 * np.asarray(p.psi_rad, dtype=float)
        poses = [PoseStamped(head, Pose(Point(x, y, p.z_m), Quaternion(0.0, 0.0, qz, qw)))
                 for (x, y), qz, qw in zip(np.asarray(p.xy_m, dtype=float).tolist(), np.sin(half).tolist(), np.cos(half).tolist())]
        messages.append((_ns(p.t_s), p.topic, Path_(head, poses)))
    for t, (vx, vy, vz, r) in zip(bag.twist_t_s, bag.twist):
        messages.append((_ns(t), "/cmd_vel", Twist(Vector3(vx, vy, vz), Vector3(0.0, 0.0, r))))
    messages.sort(key=lambda m: m[0])  # a bag is read in time order; equal stamps keep their order
    plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[storage]
    with Writer(Path(path), version=8, storage_plugin=plugin) as writer:
        conns = {}
        for t_ns, topic, msg in messages:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msg.__msgtype__, typestore=store)
            writer.write(conns[topic], t_ns, store.serialize_cdr(msg, msg.__msgtype__))
    return Path(path)
