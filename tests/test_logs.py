"""Laser logs: CARMEN and ROS bag readers on small files written here, and the real logs."""

import gzip
import math

import numpy as np
import pytest

from rotornav import Pose2
from rotornav.io.carmen import flaser_angles, read_carmen
from rotornav.io.logs import LogFileError, open_log
from rotornav.io.tum import read_tum, write_tum


def flaser(ranges, pose, stamp):
    r = " ".join(f"{v:.2f}" for v in ranges)
    return f"FLASER {len(ranges)} {r} {pose[0]} {pose[1]} {pose[2]} {pose[0]} {pose[1]} {pose[2]} {stamp} host {stamp}\n"


def robotlaser(ranges, pose, stamp):
    r = " ".join(f"{v:.2f}" for v in ranges)
    n = len(ranges)
    head = f"ROBOTLASER1 0 {-math.pi / 2} {math.pi} {math.pi / (n - 1)} 30.0 0.01 0 {n} {r} 0"
    return head + f" {pose[0]} {pose[1]} {pose[2]} {pose[0]} {pose[1]} {pose[2]} 0 0 0.5 0.5 1 {stamp} host {stamp}\n"


def test_carmen_flaser_robotlaser_and_skipped(tmp_path):
    lines = ["# a comment\n", "PARAM x 1 host 0\n", "ODOM 0 0 0 0 0 0 0 host 0\n",
             flaser([1.0] * 180, (1, 2, 0.5), 1.0), flaser([2.0] * 361, (3, 4, -0.5), 2.0),
             robotlaser([3.0] * 181, (5, 6, 0.1), 3.0), "NEFF 12\n"]
    path = tmp_path / "small.log.gz"
    with gzip.open(path, "wt") as f:
        f.writelines(lines)
    log = read_carmen(path, range_max_m=50.0)
    assert len(log) == 3 and log.skipped == {"PARAM": 1, "ODOM": 1, "NEFF": 1}
    a, b, c = log[0], log[1], log[2]
    assert a.reference == Pose2(1, 2, 0.5) and c.reference == Pose2(5, 6, 0.1)
    # 180 beams start at -90 deg in 1 deg steps (CARMEN's layout); 361 beams include both ends.
    assert a.scan.angles[0] == pytest.approx(-math.pi / 2)
    assert a.scan.angles[-1] == pytest.approx(math.pi / 2 - math.pi / 180)
    assert b.scan.angles[0] == pytest.approx(-math.pi / 2) and b.scan.angles[-1] == pytest.approx(math.pi / 2)
    assert c.scan.angles[-1] == pytest.approx(math.pi / 2)
    assert a.scan.stamp == 1.0 and log.stamps_usable


def test_carmen_finds_the_no_return_marker(tmp_path):
    path = tmp_path / "m.log"
    path.write_text("".join(flaser([1.0] * 179 + [81.91], (0, 0, 0), k) for k in range(20)))
    log = read_carmen(path)
    assert log[0].scan.range_max == pytest.approx(81.905)
    assert not log[0].scan.valid[-1] and log[0].scan.valid[0]


@pytest.mark.parametrize(
    "text, message",
    [
        ("FLASER 180 1 2 3\n", "bad.log:1: FLASER with 180 beams needs 191 fields, found 5"),
        ("ODOM 1 2 3\n" + "FLASER x\n", "bad.log:2: FLASER beam count must be a whole number"),
        (flaser([1.0] * 5, (0, 0, 0), 1).replace("1.00", "one", 1), "bad.log:1: FLASER ranges holds a non-number"),
        ("ODOM 1 2 3 0 0 0 0 h 0\nPARAM a b c d\n", "no laser message"),
        # The cases (reliability): each a clear LogFileError, never a traceback or a silent result.
        ("".join(flaser([math.nan] * 5, (0, 0, 0), k) for k in range(3)), "no usable reading"),
        ("".join(flaser([0.0] * 5, (0, 0, 0), k) for k in range(3)), "no usable reading"),
        ("".join(flaser([-1.0] * 5, (0, 0, 0), k) for k in range(3)), "no usable reading"),
        ("".join(flaser([math.inf] * 5, (0, 0, 0), k) for k in range(3)), "no usable reading"),
        ("".join(flaser([1e300] * 5, (0, 0, 0), k) for k in range(3)), "no usable reading"),
        ("".join(flaser([81.91] * 5, (0, 0, 0), k) for k in range(30)), "no usable reading"),  # all at the no-return marker
        (flaser([1.0] * 5, (math.nan, 0, 0), 1), "bad.log:1: FLASER pose must be finite"),
        (flaser([1.0] * 5, (0, math.inf, 0), 1), "bad.log:1: FLASER pose must be finite"),
        (flaser([1.0] * 5, (1e300, 0, 0), 1), "bad.log:1: FLASER pose must be finite and within 1e+06"),
        (flaser([1.0] * 5, (0, 0, 1e308), 1).replace("1e+308", "inf", 1), "bad.log:1: FLASER heading must be finite"),
        (flaser([1.0] * 5, (0, 0, 0), 1).replace("FLASER 5", "FLASER 6", 1), "bad.log:1: FLASER with 6 beams needs 17 fields, found 16"),
        (flaser([1.0] * 5, (0, 0, 0), 1).replace("FLASER 5", "FLASER 4", 1), "bad.log:1: FLASER with 4 beams needs 15 fields, found 16"),
        (flaser([1.0] * 5, (0, 0, 0), 1).replace("FLASER 5", "FLASER 99999999999", 1), "FLASER beam count must lie in 0 to 100000"),
        (robotlaser([1.0] * 5, (0, 0, 0), 1).replace(f" {math.pi / 4} ", " 0 ", 1), "angular resolution must be non-zero"),
        (robotlaser([1.0] * 5, (0, 0, 0), 1).replace(" 5 1.00", " 5.5 1.00", 1), "ROBOTLASER1 beam count must be a whole number"),
    ],
)
def test_carmen_errors_name_file_and_line(tmp_path, text, message):
    path = tmp_path / "bad.log"
    path.write_text(text)
    with pytest.raises(LogFileError) as info:
        read_carmen(path)
    assert message in str(info.value)


def test_carmen_readings_that_are_no_return(tmp_path):
    """NaN, inf, zero, negative and absurd readings are no return, and the range limit comes
    from the finite readings: a beam of 1e300 m in every scan does not set it."""
    path = tmp_path / "mixed.log"
    path.write_text("".join(flaser([2.0, math.nan, 0.0, -1.0, 1e300, 3.0 + 0.1 * k, math.inf, 2.5], (0, 0, 0), k) for k in range(30)))
    scan = read_carmen(path)[0].scan
    assert scan.range_max == pytest.approx(5.9)  # the largest finite reading: no maximum repeats in 5 % of the scans
    assert scan.valid.tolist() == [True, False, False, False, False, True, False, True]


def test_broken_gzip_is_a_log_file_error(tmp_path):
    """A cut gzip (EOFError inside gzip) and a corrupt one (zlib.error, BadGzipFile) name the file."""
    whole = gzip.compress("".join(flaser([1.0] * 180, (0, 0, 0), k) for k in range(50)).encode())
    cut, corrupt, not_gzip = tmp_path / "cut.log.gz", tmp_path / "corrupt.log.gz", tmp_path / "plain.log.gz"
    cut.write_bytes(whole[: len(whole) // 2])
    corrupt.write_bytes(whole[:20] + bytes(b ^ 0x5A for b in whole[20:60]) + whole[60:])
    not_gzip.write_bytes(b"FLASER 2 1 1 0 0 0 0 0 0 0 h 0\n")
    for path in (cut, corrupt, not_gzip):
        with pytest.raises(LogFileError, match=f"{path.name}: cannot read log"):
            read_carmen(path)


def test_a_bad_range_limit_is_refused(tmp_path):
    path = tmp_path / "ok.log"
    path.write_text(flaser([1.0] * 5, (0, 0, 0), 1))
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="range limit must be a positive number"):
            read_carmen(path, bad)


def test_open_log_refuses_unknown_and_missing(tmp_path):
    with pytest.raises(LogFileError, match="no such file"):
        open_log(tmp_path / "none.log")
    (tmp_path / "x.csv").write_text("1,2\n")
    with pytest.raises(LogFileError, match="unknown log format"):
        open_log(tmp_path / "x.csv")


def test_tum_round_trip(tmp_path):
    poses = [Pose2(1.0, 2.0, 0.3), Pose2(-1.5, 0.25, -2.9)]
    write_tum(tmp_path / "t.tum", [0.5, 1.5], poses)
    stamps, back = read_tum(tmp_path / "t.tum")
    assert list(stamps) == [0.5, 1.5]
    for p, q in zip(poses, back):
        assert (q.x, q.y, q.psi) == pytest.approx((p.x, p.y, p.psi), abs=1e-6)


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_ros2_bag_written_with_rosbags_reads_back(tmp_path, storage):
    rosbags = pytest.importorskip("rosbags", reason="the 'bags' extra (rosbags) is not installed")
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    del rosbags
    store = get_typestore(Stores.ROS2_HUMBLE)
    LaserScan = store.types["sensor_msgs/msg/LaserScan"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    rng = np.random.default_rng(0)
    sent = [rng.uniform(0.2, 10, 91).astype(np.float32) for _ in range(3)]
    bag = tmp_path / "bag"
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(bag, version=8, storage_plugin=plugin) as writer:
        conn = writer.add_connection("/scan", LaserScan.__msgtype__, typestore=store)
        other = writer.add_connection("/scan_rear", LaserScan.__msgtype__, typestore=store)
        for k, ranges in enumerate(sent):
            msg = LaserScan(Header(Time(10 + k, 5000), "laser"), -math.pi / 4, math.pi / 4, math.pi / 180,
                            0.0, 0.025, 0.05, 30.0, ranges, np.zeros(0, dtype=np.float32))
            data = store.serialize_cdr(msg, LaserScan.__msgtype__)
            writer.write(conn, (10 + k) * 10**9, data)
            writer.write(other, (10 + k) * 10**9, data)
    with pytest.raises(LogFileError, match="several LaserScan topics"):
        open_log(bag)
    with pytest.raises(LogFileError, match="topic /nope holds no LaserScan"):
        open_log(bag, topic="/nope")
    log = open_log(bag, topic="/scan")
    assert len(log) == 3 and log.skipped == {"sensor_msgs/msg/LaserScan": 3}
    for record, ranges in zip(log, sent):
        np.testing.assert_allclose(record.scan.ranges, ranges.astype(float))
        assert record.scan.angle_increment == pytest.approx(math.pi / 180)
        assert record.reference is None
    assert log[1].scan.stamp == pytest.approx(11.000005)


def test_flaser_angle_spacing():
    assert flaser_angles(181) == (-math.pi / 2, math.pi / 180)
    amin, inc = flaser_angles(180)
    assert amin == -math.pi / 2 and amin + 179 * inc == pytest.approx(math.pi / 2 - math.pi / 180)


def test_write_carmen_round_trip(tmp_path):
    """write_carmen then read_carmen gives the scans back: 270 deg of 1081 beams (no FLASER
    layout holds it), ranges to the 0.1 mm printed, no-return beams as no returns again, the
    reference poses and the stamps."""
    from rotornav.geometry import Pose2
    from rotornav.io.carmen import read_carmen, write_carmen
    from rotornav.io.laser_log import LogRecord
    from rotornav.sensors.laser import LaserRangeFinder
    from rotornav.world import generate

    world = generate("office", 0)
    laser = LaserRangeFinder()
    rng = np.random.default_rng(0)
    poses = [Pose2(world.start.x + 0.1 * k, world.start.y, world.start.psi + 0.01 * k) for k in range(5)]
    records = [LogRecord(laser.scan(world, p, rng, stamp=0.025 * k), p) for k, p in enumerate(poses)]
    blank = records[2].scan.ranges.copy()
    blank[100:110] = np.nan  # no return
    s = records[2].scan
    records[2] = LogRecord(type(s)(blank, s.angle_min, s.angle_increment, s.range_min, s.range_max, s.stamp), poses[2])
    path = write_carmen(tmp_path / "sim.log", records)
    log = read_carmen(path, range_max_m=30.0)  # five scans are too few to find the no-return marker
    assert len(log) == 5 and log.has_reference and log.stamps_usable
    for a, b in zip(records, log):
        assert b.scan.angle_min == pytest.approx(a.scan.angle_min, abs=1e-9)
        assert b.scan.angle_increment == pytest.approx(a.scan.angle_increment, abs=1e-9)
        assert np.array_equal(a.scan.valid, b.scan.valid)
        assert np.allclose(a.scan.ranges[a.scan.valid], b.scan.ranges[b.scan.valid], atol=5.1e-5)
        assert abs(b.reference.x - a.reference.x) < 1e-6 and abs(b.reference.psi - a.reference.psi) < 1e-7
        assert b.scan.stamp == pytest.approx(a.scan.stamp, abs=1e-6)
