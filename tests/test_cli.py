"""The rotornav command, run as a user runs it (typer's runner, in-process)."""

import json
import math

import numpy as np
import pytest
import yaml
from PIL import Image
from typer.testing import CliRunner

import rotornav
from rotornav.cli import app
from rotornav.config import load_settings
from rotornav.io.tum import read_tum
from rotornav.io.map_server import read_map
from rotornav.world import load

runner = CliRunner()


def test_version_and_help():
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and r.output.strip() == f"rotornav {rotornav.__version__}"
    r = runner.invoke(app, ["--help"])
    assert r.exit_code == 0
    for command in ("config", "world", "bench"):
        assert command in r.output


def test_help_prints_bracketed_notes_and_globbed_settings():
    # Rich markup would read "[default: ...]" as a style tag and drop it, and Markdown would
    # read "slalom.*, pirouette.*" as emphasis: both once left holes in the help.
    wide = {"COLUMNS": "200"}
    r = runner.invoke(app, ["fly", "--help"], env=wide)
    assert r.exit_code == 0
    assert "Output folder [default: a dated folder under runs/]" in r.output
    assert "Start x,y or x,y,psi_deg (m, deg) [the world's default" in r.output
    assert "`mission.*`" in r.output or "mission.* for rates" in r.output
    r = runner.invoke(app, ["maneuver", "--help"], env=wide)
    assert "maneuver.slalom.*" in r.output and "maneuver.pirouette.*" in r.output
    # A default that comes from the settings is printed as the value, with the setting that holds it.
    from rotornav.config import Settings

    assert f"[default: {Settings().maneuver.wind_sigma_mps}, setting maneuver.wind_sigma_mps]" in " ".join(r.output.split())


def test_config_prints_loadable_defaults(tmp_path):
    r = runner.invoke(app, ["config"])
    assert r.exit_code == 0
    (tmp_path / "c.yaml").write_text(r.output)
    assert load_settings(tmp_path / "c.yaml") == load_settings()
    assert "# range noise" in r.output


def test_world_writes_map_picture_and_config(tmp_path):
    out = tmp_path / "office"
    r = runner.invoke(app, ["world", "office", "--world-seed", "3", "--out", str(out), "--resolution", "0.1"])
    assert r.exit_code == 0, r.output
    m = read_map(out / "world.yaml")
    assert m.resolution_m == 0.1 and m.occupied.any()
    with Image.open(out / "world.png") as im:
        assert im.size[0] > 500
    assert yaml.safe_load((out / "config.yaml").read_text())["world"]["map_resolution_m"] == 0.1
    # The written map loads back as a world of the same size.
    back = load(out / "world.yaml")
    assert np.ptp(back.segments[:, [0, 2]]) > 10


def test_world_from_a_map_file_gets_endpoints(tmp_path):
    runner.invoke(app, ["world", "maze", "--out", str(tmp_path / "a")])
    r = runner.invoke(app, ["world", str(tmp_path / "a" / "world.yaml"), "--out", str(tmp_path / "b")])
    assert r.exit_code == 0, r.output
    assert "start" in r.output and (tmp_path / "b" / "world.png").exists()


def test_world_bad_input_is_a_clear_error(tmp_path):
    r = runner.invoke(app, ["world", "castle", "--out", str(tmp_path / "x")])
    assert r.exit_code == 2 and "neither a world kind" in r.output
    r = runner.invoke(app, ["world", "office", "--resolution", "-1", "--out", str(tmp_path / "y")])
    assert r.exit_code == 2 and "world.map_resolution_m = -1.0" in r.output
    assert not (tmp_path / "y").exists()  # nothing written for refused input
    bad = tmp_path / "bad.yaml"
    bad.write_text("resolution: 0.1\n")
    r = runner.invoke(app, ["world", str(bad), "--out", str(tmp_path / "z")])
    assert r.exit_code == 2 and "missing key(s) image" in r.output


def test_world_default_out_is_a_dated_run_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["world", "dead-end"])
    assert r.exit_code == 0, r.output
    latest = tmp_path / "runs" / "latest"
    assert latest.is_symlink() and (latest / "world.yaml").exists()


def test_outputs_go_into_place_whole(tmp_path, monkeypatch):
    """A rerun into the same folder replaces the earlier run's files (none stays); a folder
    holding a user's own files is refused before any work; the files get the umask's mode."""
    import os

    out = tmp_path / "w"
    assert runner.invoke(app, ["world", "office", "--out", str(out)]).exit_code == 0
    (out / "from_before.txt").write_text("an earlier run's file")
    old_umask = os.umask(0o027)
    try:
        r = runner.invoke(app, ["world", "maze", "--out", str(out)])
    finally:
        os.umask(old_umask)
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == [".rotornav-run", "config.yaml", "world.pgm", "world.png", "world.yaml"]
    assert (out / "world.yaml").stat().st_mode & 0o777 == 0o640  # 0666 less the umask 027, as a plain open gives
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no half-written folder left beside it
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    r = runner.invoke(app, ["world", "office", "--out", str(mine)])
    assert r.exit_code == 2 and "holds files rotornav did not write" in r.output
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]
    monkeypatch.chdir(mine)
    r = runner.invoke(app, ["world", "office", "--out", "."])
    assert r.exit_code == 2 and "--out" in r.output


def test_bad_endpoints_and_a_vehicle_that_cannot_hover_are_one_line_before_flying(tmp_path):
    """The issue's cases: a NaN heading, a goal at infinity, a 100 kg vehicle (its trim does
    not converge): each one line, exit 2, before anything is flown or written."""
    heavy = tmp_path / "heavy.yaml"
    heavy.write_text("vehicle:\n  mass_kg: 100\n")
    for args, message in ((["--start", "2,2,nan"], "--start heading must be a finite number of degrees"),
                          (["--goal", "inf,2"], "--goal must be finite x,y in metres"),
                          (["--config", str(heavy)], "did not converge")):
        r = runner.invoke(app, ["fly", *args, "--out", str(tmp_path / "o")])
        assert r.exit_code == 2 and message in r.output and "Traceback" not in r.output, (args, r.output)
        assert not (tmp_path / "o").exists()
    r = runner.invoke(app, ["fly", "--out", str(heavy)])
    assert r.exit_code == 2 and "exists and is not a folder" in r.output


def test_a_heading_of_1e308_deg_is_a_heading(tmp_path):
    """Wrapped (1e308 mod 360 = 88 deg, as math.remainder gives it), not a failure after the flight."""
    r = runner.invoke(app, ["plan", "--world", "dead-end", "--start", "1.5,6.0", "--out", str(tmp_path / "p")])
    assert r.exit_code == 0, r.output
    from rotornav.cli import _endpoints
    from rotornav.world import generate

    w = generate("dead-end", 0)
    start, _ = _endpoints(w, "1.5,6.0,1e308", None, 0.276, with_heading=True)
    assert start.psi == pytest.approx(math.radians(math.remainder(1e308, 360.0)))


def test_a_full_disk_is_one_line_and_keeps_what_was_written(tmp_path, monkeypatch):
    """No space left after the first file: the error names the file and the disk's word for
    it, exit 2; the files written before are kept in NAME.incomplete, the folder is not left
    looking finished."""
    import errno

    import rotornav.files

    real, calls = rotornav.files.write_bytes_atomic, []

    def filling(path, data):
        calls.append(path)
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(path, data)

    monkeypatch.setattr(rotornav.files, "write_bytes_atomic", filling)
    out = tmp_path / "w"
    r = runner.invoke(app, ["world", "office", "--out", str(out)])
    assert r.exit_code == 2 and "No space left on device" in r.output and "Traceback" not in r.output, r.output
    assert not out.exists() and (tmp_path / "w.incomplete" / "world.pgm").exists()


def test_a_killed_runs_half_written_folder_is_kept_marked(tmp_path):
    """What a run killed with SIGKILL was writing (a hidden folder whose process is gone) is
    found by the next run into the same place and kept as NAME.incomplete."""
    orphan = tmp_path / ".w.writing-999999999"  # no such process
    orphan.mkdir()
    (orphan / ".rotornav-run").write_text("written by rotornav\n")
    (orphan / "world.yaml").write_text("half a run")
    assert runner.invoke(app, ["world", "office", "--out", str(tmp_path / "w")]).exit_code == 0
    assert (tmp_path / "w.incomplete" / "world.yaml").read_text() == "half a run"
    assert (tmp_path / "w" / "world.yaml").exists() and not orphan.exists()


@pytest.mark.skipif(__import__("os").geteuid() == 0, reason="root writes anywhere: a read-only folder stops only other users")
def test_a_read_only_out_is_refused_before_any_work(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    r = runner.invoke(app, ["world", "office", "--out", str(ro / "w")])
    assert r.exit_code == 2 and "permission denied" in r.output


def test_a_failure_is_one_line_and_debug_shows_the_traceback(tmp_path, monkeypatch):
    """An unforeseen exception inside a command is one line (exit 2) naming it, with what was
    written before it kept as NAME.incomplete; --debug lets the traceback through."""
    import rotornav.viz

    def broken(*args, **kwargs):
        raise KeyError("planted")

    monkeypatch.setattr(rotornav.viz, "plot_world", broken)
    out = tmp_path / "w"
    r = runner.invoke(app, ["world", "office", "--out", str(out)])
    assert r.exit_code == 2 and "internal error (KeyError: 'planted'); rerun with rotornav --debug" in r.output
    assert "Traceback" not in r.output and not out.exists()
    assert (tmp_path / "w.incomplete" / "world.yaml").exists()  # written before the failure, kept and marked
    r = runner.invoke(app, ["--debug", "world", "office", "--out", str(out)])
    assert isinstance(r.exception, KeyError)


def test_bench_writes_json(tmp_path):
    path = tmp_path / "bench.json"
    r = runner.invoke(app, ["bench", "--runs", "3", "--json", str(path)])
    assert r.exit_code == 0, r.output
    result = json.loads(path.read_text())
    assert set(result["figures"]) == {"laser_scan_ms", "virtual_scan_ms", "grid_integrate_ms", "slam_update_ms",
                                      "astar_replan_ms", "field_step_ms", "is_step_ms", "is_step_linear_ms",
                                      "is_step_nonlinear_ms", "heli_10s_ms", "heli_rtf"}
    # The real-time factor is the 10 s simulated over the measured milliseconds.
    assert result["figures"]["heli_rtf"] == pytest.approx(1e4 / result["details"]["heli_10s_ms"]["median"], rel=1e-3)
    assert all(v > 0 for v in result["figures"].values())
    assert result["details"]["laser_scan_ms"]["runs"] == 3 and result["machine"]["cores"] >= 1
    r = runner.invoke(app, ["bench", "--only", "nope"])
    assert r.exit_code == 2 and "'nope' is not one of 'laser_scan_ms'" in " ".join(r.output.replace("│", " ").split())


def test_bench_against_times_both_settings_in_turn(tmp_path):
    # Each side runs on a grid built with its own settings: the file's coarser cells and no
    # surface evidence (the defaults keep it) are read back from the grid that was timed.
    other = tmp_path / "plain.yaml"
    other.write_text("grid:\n  cell_m: 0.02\n  surface_block_m: 0.0\nslam:\n  matcher:\n    surface_heading_steps: 0\n")
    path = tmp_path / "ab.json"
    r = runner.invoke(app, ["bench", "--against", str(other), "--runs", "4", "--json", str(path)])
    assert r.exit_code == 0, r.output
    result = json.loads(path.read_text())
    assert result["runs"] == 4 and result["base_ms"] > 0 and result["other_ms"] > 0
    assert result["ratio"] == pytest.approx(result["other_ms"] / result["base_ms"], rel=1e-3)
    assert (result["other_grid"]["cell_m"], result["other_grid"]["surface_block_m"]) == (0.02, 0.0)
    assert (result["base_grid"]["cell_m"], result["base_grid"]["surface_block_m"]) == (0.01, 0.04)
    assert "plain.yaml" in r.output
    # Settings that cannot run are refused before any timing, with the reason.
    other.write_text("grid:\n  surface_block_m: 0.0\n")
    r = runner.invoke(app, ["bench", "--against", str(other)])
    assert r.exit_code == 2 and "surface_block_m" in r.output
    r = runner.invoke(app, ["bench", "--against", str(other), "--only", "slam_update_ms"])
    assert r.exit_code == 2 and "--only" in r.output


def simulated_carmen_log(path, n=120, step=0.2):
    """A CARMEN log of a simulated 181-beam, 180 deg laser flown through an office, with the
    true poses as the reference."""
    from rotornav import LaserRangeFinder
    from rotornav.bench import lap_poses
    from rotornav.world import generate

    world = generate("office", 0)
    laser = LaserRangeFinder(fov_deg=180, increment_deg=1.0, range_noise=0.003)
    rng = np.random.default_rng(0)
    with open(path, "w") as f:
        f.write("PARAM robot_use_laser on nohost 0\n")
        for k, p in enumerate(lap_poses(world, step)[:n]):
            s = laser.scan(world, p, rng)
            r = " ".join(f"{v:.3f}" for v in np.where(np.isfinite(s.ranges), s.ranges, 81.91))
            pose = f"{p.x:.5f} {p.y:.5f} {p.psi:.6f}"
            f.write(f"FLASER 181 {r} {pose} {pose} {k * 0.5:.2f} sim {k * 0.5:.2f}\nODOM {pose} 0 0 0 {k * 0.5:.2f} sim {k * 0.5:.2f}\n")


def test_slam_on_a_simulated_carmen_log(tmp_path):
    log = tmp_path / "office.log"
    simulated_carmen_log(log)
    out = tmp_path / "run"
    r = runner.invoke(app, ["slam", str(log), "--out", str(out)])
    assert r.exit_code == 0, r.output
    for name in ("trajectory.tum", "map.yaml", "map.pgm", "map.png", "summary.json", "reference.tum", "evaluation.json", "config.yaml"):
        assert (out / name).exists(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scans"] == 120 and summary["skipped_messages"] == {"PARAM": 1, "ODOM": 120}
    # Against the simulator's truth: every scan matched, consecutive poses right to 1 cm and
    # 0.2 deg (measured 0.5 cm and 0.08 deg over this stretch).
    assert summary["matched"] == 120
    ev = json.loads((out / "evaluation.json").read_text())
    assert ev["rpe"]["translation_m"]["median"] < 0.01 and ev["rpe"]["rotation_deg"]["median"] < 0.2


def test_slam_bad_input(tmp_path):
    r = runner.invoke(app, ["slam", str(tmp_path / "none.log")])
    assert r.exit_code == 2 and "no such file" in r.output
    (tmp_path / "odom.log").write_text("ODOM 0 0 0 0 0 0 0 h 0\n")
    r = runner.invoke(app, ["slam", str(tmp_path / "odom.log"), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "no laser message" in r.output
    r = runner.invoke(app, ["slam", str(tmp_path / "odom.log"), "--motion", "jump"])
    assert r.exit_code == 2 and "--motion" in r.output
    # Bad values are refused before the log is read, naming the option.
    for option, value, message in (("--range-max", "0", "--range-max must be a positive number"),
                                   ("--range-max", "inf", "--range-max must be a positive number"),
                                   ("--map-resolution", "-1", "--map-resolution must be a positive number")):
        r = runner.invoke(app, ["slam", str(tmp_path / "odom.log"), option, value, "--out", str(tmp_path / "o")])
        assert r.exit_code == 2 and message in r.output and "Traceback" not in r.output, (option, value, r.output)
    # Every reading 1.0 m (was "100 % matched"): the largest reading of every scan is the log's
    # no-return marker, so nothing is left to match, and the log is refused; with the limit
    # given, the repeats are a stuck laser's, and only the first scan counts.
    ring = " ".join(["1.0"] * 181)
    (tmp_path / "ring.log").write_text("".join(f"FLASER 181 {ring} {k} 0 0 {k} 0 0 {k} h {k}\n" for k in range(10)))
    r = runner.invoke(app, ["slam", str(tmp_path / "ring.log"), "--out", str(tmp_path / "ring")])
    assert r.exit_code == 2 and "no usable reading" in r.output, r.output
    r = runner.invoke(app, ["slam", str(tmp_path / "ring.log"), "--range-max", "30", "--out", str(tmp_path / "ring")])
    assert r.exit_code == 0 and "matched 1 (10.0 %)" in r.output, r.output
    simulated_carmen_log(tmp_path / "one.log", n=1)  # no pair of scans: the RPE is no number, and JSON says null
    r = runner.invoke(app, ["slam", str(tmp_path / "one.log"), "--out", str(tmp_path / "one")])
    assert r.exit_code == 0, r.output

    def refuse(constant):
        raise AssertionError(f"{constant} is not JSON")

    ev = json.loads((tmp_path / "one" / "evaluation.json").read_text(), parse_constant=refuse)
    assert ev["rpe"]["translation_m"]["median"] is None
    simulated_carmen_log(tmp_path / "short.log", n=3)  # the grid's cell is known once the preset is: before the run
    r = runner.invoke(app, ["slam", str(tmp_path / "short.log"), "--map-resolution", "0.03", "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "must be a whole multiple of the grid's 0.02 m cells" in r.output and "scans" not in r.output


def test_slam_on_the_real_logs(shared_data, tmp_path):
    """The shared Radish logs run end to end, laser only, against GMapping's poses: at least
    98 % matched on each (measured 98.7, 98.2 and 100 %). mit-csail and intel meet the RPE
    targets too (measured 2.5 cm and 0.32 and 0.39 deg); aces does not yet (3.3 cm)."""
    floors = {"intel": 0.98, "aces": 0.98, "mit-csail": 0.98}
    for name, floor in floors.items():
        out = tmp_path / name
        r = runner.invoke(app, ["slam", str(shared_data / "slam" / f"{name}-corrected.log.gz"), "--out", str(out)])
        assert r.exit_code == 0, r.output
        summary = json.loads((out / "summary.json").read_text())
        assert summary["matched_fraction"] >= floor, (name, summary["matched_fraction"])
        ev = json.loads((out / "evaluation.json").read_text())
        if name != "aces":  # the targets: 3 cm and 0.5 deg (median, consecutive scans)
            assert ev["rpe"]["translation_m"]["median"] <= 0.03 and ev["rpe"]["rotation_deg"]["median"] <= 0.5
        if name in ("intel", "aces"):  # 180-beam logs: the beam layout against the reference
            assert abs(_median_sideways_m(out / "trajectory.tum", out / "reference.tum")) < 0.003, name


def _median_sideways_m(estimated_tum, reference_tum) -> float:
    """The median sideways part (m) of the difference between the estimated and the
    reference motion from each scan to the next, in the reference's direction of motion. A
    beam layout turned by 0.5 deg turns each motion by as much: about 0.8 cm per 1 m step
    on these logs (measured: beam centres +0.78 and +0.93 cm, CARMEN's layout -0.07 cm)."""
    _, est = read_tum(estimated_tum)
    _, ref = read_tum(reference_tum)
    sideways = []
    for i in range(len(ref) - 1):
        a, b = est[i].between(est[i + 1]), ref[i].between(ref[i + 1])
        step = math.hypot(b.x, b.y)
        if step > 0.3:  # a direction of motion to measure against
            sideways.append(((a.y - b.y) * b.x - (a.x - b.x) * b.y) / step)
    return float(np.median(sideways))


def test_plan_known_map_and_explore(tmp_path):
    r = runner.invoke(app, ["plan", "--world", "dead-end", "--world-seed", "1", "--out", str(tmp_path / "known")])
    assert r.exit_code == 0, r.output
    path = json.loads((tmp_path / "known" / "path.json").read_text())
    assert path["outcome"] == "reached" and len(path["astar_cells_m"]) > 10 and len(path["trajectory"]) > 10
    assert (tmp_path / "known" / "plan.png").exists()
    r = runner.invoke(app, ["plan", "--world", "pillars", "--explore", "--out", str(tmp_path / "explore")])
    assert r.exit_code == 0, r.output
    summary = json.loads((tmp_path / "explore" / "summary.json").read_text())
    for key in ("outcome", "flown_length_m", "optimal_length_m", "replans"):
        assert key in summary
    assert summary["outcome"] == "reached"
    # The flown path stays within the planner's bounds relative to the disc's optimum.
    assert summary["flown_length_m"] < 1.3 * summary["optimal_length_m"]
    assert (tmp_path / "explore" / "flown.tum").exists() and (tmp_path / "explore" / "explore.png").exists()


def test_plan_bad_start_and_goal(tmp_path):
    r = runner.invoke(app, ["plan", "--world", "office", "--start", "0,0", "--out", str(tmp_path / "a")])
    assert r.exit_code == 2 and "--start (0.0, 0.0) is inside an obstacle" in r.output
    r = runner.invoke(app, ["plan", "--world", "office", "--goal", "500,1", "--out", str(tmp_path / "b")])
    assert r.exit_code == 2 and "--goal (500.0, 1.0) lies outside the map" in r.output
    r = runner.invoke(app, ["plan", "--world", "office", "--goal", "five", "--out", str(tmp_path / "c")])
    assert r.exit_code == 2 and "--goal must be x,y" in r.output


def test_trim_and_linearize_print_json():
    r = runner.invoke(app, ["trim", "--speed", "2", "--json"])
    assert r.exit_code == 0, r.output
    t = json.loads(r.output)
    for key in ("thrust_N", "induced_velocity_mps", "rotor_power_W", "tail_thrust_N", "mass_kg", "rotor_radius_m",
                "air_density"):
        assert isinstance(t[key], float)
    assert set(t["controls_deg"]) == {"theta0", "theta1c", "theta1s", "theta_tr"}
    assert t["mass_kg"] == 0.34 and t["rotor_radius_m"] == 0.276 and t["speed_mps"] == 2.0
    r = runner.invoke(app, ["linearize", "--json"])
    assert r.exit_code == 0, r.output
    m = json.loads(r.output)
    assert np.array(m["A"]).shape == (9, 9) and np.array(m["B"]).shape == (9, 4) and np.array(m["C"]).shape == (4, 9)
    assert len(m["eigenvalues"]) == 9
    assert "eigenvalues" in runner.invoke(app, ["linearize", "--speed", "3"]).output
    assert "thrust" in runner.invoke(app, ["trim"]).output


def test_trim_bad_input_is_named():
    r = runner.invoke(app, ["trim", "--speed", "-2"])
    assert r.exit_code == 2 and "trim speed must be" in r.output
    r = runner.invoke(app, ["trim", "--stabilizer", "gyro"])
    assert r.exit_code == 2 and "'gyro' is not one of 'off', 'damping', 'hold'" in " ".join(r.output.replace("│", " ").split())


def test_maneuver_writes_csv_metrics_and_figure(tmp_path):
    from rotornav.io.tables import read_csv

    out = tmp_path / "pirouette"
    r = runner.invoke(app, ["maneuver", "pirouette", "--wind", "0.2", "--command-noise", "0.02", "--out", str(out)])
    assert r.exit_code == 0, r.output
    table = read_csv(out / "maneuver.csv")
    from rotornav.maneuvers import MANEUVER_UNITS

    # Every column's header carries its unit.
    assert sorted(table) == sorted(f"{name}_{unit}" for name, unit in MANEUVER_UNITS.items())
    table = {name.rsplit("_", 1)[0]: column for name, column in table.items()}
    assert np.allclose(np.diff(table["t"]), 0.1)
    m = json.loads((out / "metrics.json").read_text())
    for key in ("position_rms_m", "position_max_m", "heading_rms_deg", "heading_max_deg"):
        assert m[key] >= 0
    # The metrics are those of the CSV's own columns.
    err = np.sqrt((table["x"] - table["x_des"]) ** 2 + (table["y"] - table["y_des"]) ** 2 + (table["z"] - table["z_des"]) ** 2)
    assert m["position_max_m"] == pytest.approx(err.max(), rel=1e-6)
    assert m["wind_sigma_mps"] == 0.2 and m["command_noise"] == 0.02
    assert Image.open(out / "maneuver.png").size[0] > 800
    assert load_settings(out / "config.yaml").maneuver.wind_sigma_mps == 0.2


def test_maneuver_beyond_the_vehicle_says_which_control(tmp_path):
    (tmp_path / "tight.yaml").write_text("maneuver:\n  slalom:\n    offset_m: 1.5\n")
    out = tmp_path / "tight"
    r = runner.invoke(app, ["maneuver", "slalom", "--config", str(tmp_path / "tight.yaml"), "--out", str(out)])
    assert r.exit_code == 1
    assert "cannot fly this slalom" in r.output and "theta1c at its limit first at t = " in r.output
    assert (out / "maneuver.csv").exists() and (out / "metrics.json").exists()  # what was computed is kept
    r = runner.invoke(app, ["maneuver", "loop"])
    assert r.exit_code == 2 and "'loop' is not one of 'slalom', 'pirouette'" in " ".join(r.output.replace("│", " ").split())


def test_fly_writes_every_output_and_repeats_itself(tmp_path):
    from rotornav.io.tum import read_tum
    from rotornav.mission import TIMING_FIELDS

    runs = []
    for name in ("a", "b"):
        out = tmp_path / name
        r = runner.invoke(app, ["fly", "--world", "dead-end", "--world-seed", "1", "--seed", "3", "--out", str(out)])
        assert r.exit_code == 0, r.output
        assert "outcome   reached" in r.output and "x real time" in r.output
        # Not a terminal: a progress line per 10 s of flight, no carriage-return redraws in the log.
        assert "flying dead-end-1: t =   10.0 s, flight\n" in r.output and "\r" not in r.output
        runs.append(out)
    a, b = runs
    s = json.loads((a / "summary.json").read_text())
    for key in ("outcome", "reason", "flight_time_s", "flown_length_m", "optimal_length_m", "slam_position_rms_m",
                "slam_position_max_m", "slam_heading_rms_deg", "replans", "hovers", "time_share", "wall_time_s",
                "real_time_factor"):
        assert key in s, key
    # The same seed: the same telemetry byte for byte, the same summary but for its timing.
    assert (a / "telemetry.csv").read_bytes() == (b / "telemetry.csv").read_bytes()
    t = json.loads((b / "summary.json").read_text())
    for key in TIMING_FIELDS:
        s.pop(key), t.pop(key)
    assert s == t
    # The files parse: TUM trajectories, map_server maps, the telemetry's header.
    stamps, poses = read_tum(a / "true.tum")
    assert len(poses) > 100 and np.allclose(np.diff(stamps), 0.1)
    stamps_e, _ = read_tum(a / "estimated.tum")
    assert len(stamps_e) == s["slam_updates"] + 1
    # The flight is at the mission's altitude, and the TUM files say so (the true height, and the onboard estimate's).
    heights = [float(line.split()[3]) for f in ("true.tum", "estimated.tum") for line in (a / f).read_text().splitlines()
               if not line.startswith("#")]
    assert abs(np.median(heights) - load_settings().mission.altitude_m) < 0.05
    assert read_map(a / "map.yaml").occupied.any() and read_map(a / "world.yaml").occupied.any()
    header = (a / "telemetry.csv").read_text().splitlines()[0].split(",")
    assert {"t_s", "x_m", "y_m", "psi_rad", "x_est_m", "theta_tr_rad", "theta_tr_applied_rad", "regime", "wind_x_mps",
            "clearance_m", "vx_ref_mps"} <= set(header)
    from rotornav.recorder import TELEMETRY_COLUMNS, TELEMETRY_UNITS

    # Every number has its unit but the flags (the regime's name, the SLAM flag).
    assert set(TELEMETRY_COLUMNS) - set(TELEMETRY_UNITS) == {"regime", "slam_matched"} and len(header) == len(TELEMETRY_COLUMNS)
    for figure in ("flight.png", "commands.png", "errors.png"):
        assert Image.open(a / figure).size[0] > 500
    assert load_settings(a / "config.yaml") == load_settings()


def test_fly_refuses_endpoints_in_walls_before_flying(tmp_path):
    r = runner.invoke(app, ["fly", "--world", "office", "--start", "0,0,0", "--out", str(tmp_path / "x")])
    assert r.exit_code == 2 and "--start (0.0, 0.0) is inside an obstacle" in r.output
    r = runner.invoke(app, ["fly", "--goal", "500,3", "--out", str(tmp_path / "y")])
    assert r.exit_code == 2 and "--goal (500.0, 3.0) lies outside the map" in r.output
    r = runner.invoke(app, ["fly", "--start", "2,2,north"])
    assert r.exit_code == 2 and "x,y,psi_deg" in r.output
    assert not (tmp_path / "x").exists()


def test_fly_animates(tmp_path):
    import shutil

    out = tmp_path / "anim"
    r = runner.invoke(app, ["fly", "--world", "dead-end", "--world-seed", "2", "--animate", "--out", str(out)])
    assert r.exit_code == 0, r.output
    if shutil.which("ffmpeg"):
        assert (out / "flight.mp4").stat().st_size > 10000
    else:
        gif = Image.open(out / "flight.gif")
        assert gif.n_frames > 10  # one frame a second of a flight of about 20 s


def test_animation_writes_mp4_with_ffmpeg(tmp_path):
    import shutil

    if not shutil.which("ffmpeg"):
        pytest.skip("ffmpeg is not on the PATH: rotornav fly --animate writes a GIF instead")
    from rotornav.mission import fly_mission
    from rotornav.viz import animate_flight
    from rotornav.world import generate

    world = generate("dead-end", 2)
    result = fly_mission(world, world.start, world.goal, seed=0)
    path = animate_flight(world, result, tmp_path / "f.mp4", 0.276)
    assert path.read_bytes()[4:8] == b"ftyp"  # an MP4 container


def test_help_lists_fly_first_gives_each_command_an_example_that_parses_and_shows_no_bool_type():
    import re

    import typer.main

    from rotornav.cli import COMMAND_ORDER

    group = typer.main.get_command(app)
    top = runner.invoke(app, ["--help"], env={"COLUMNS": "120"}).output
    listed = [line.split()[1] for line in top.splitlines() if re.match(r"^│ [a-z]+ ", line) and line.split()[1] in group.commands]
    assert listed == list(COMMAND_ORDER) and set(listed) == set(group.commands)
    assert "<bool>" not in top
    for name, command in group.commands.items():
        text = runner.invoke(app, [name, "--help"], env={"COLUMNS": "250"}).output
        assert "<bool>" not in text, name  # a flag takes no value
        example = re.search(r"Example: (rotornav [^\n]+)", text)
        assert example, f"rotornav {name} --help has no example"
        words = example.group(1).split(">")[0].split()
        assert words[1] == name
        # The example's options exist and its values pass their checks (parsed, not run).
        command.make_context(name, words[2:])


def test_a_reader_that_stops_reading_loses_no_output_file(tmp_path):
    # `rotornav world office | head -1`: the pipe closes before the command has printed all;
    # what it writes to files is still whole, in place, and the exit status is success.
    import subprocess
    import sys

    out = tmp_path / "w"
    proc = subprocess.Popen([sys.executable, "-m", "rotornav.cli", "world", "office", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before the first line
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err.decode()
    assert b"Error" not in err and b"error" not in err, err.decode()
    assert {p.name for p in out.iterdir()} >= {"world.yaml", "world.pgm", "world.png", "config.yaml"}
