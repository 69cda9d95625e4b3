"""The rotornav command, run as a user runs it (typer's runner, in-process)."""

import json

import numpy as np
import yaml
from PIL import Image
from typer.testing import CliRunner

import rotornav
from rotornav.cli import app
from rotornav.config import load_settings
from rotornav.world import load, read_map

runner = CliRunner()


def test_version_and_help():
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and r.output.strip() == f"rotornav {rotornav.__version__}"
    r = runner.invoke(app, ["--help"])
    assert r.exit_code == 0
    for command in ("config", "world", "bench"):
        assert command in r.output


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


def test_bench_writes_json(tmp_path):
    path = tmp_path / "bench.json"
    r = runner.invoke(app, ["bench", "--runs", "3", "--json", str(path)])
    assert r.exit_code == 0, r.output
    result = json.loads(path.read_text())
    assert set(result["figures"]) == {"laser_scan_ms", "virtual_scan_ms", "grid_integrate_ms"}
    assert all(v > 0 for v in result["figures"].values())
    assert result["details"]["laser_scan_ms"]["runs"] == 3 and result["machine"]["cores"] >= 1
    r = runner.invoke(app, ["bench", "--only", "nope"])
    assert r.exit_code == 2 and "unknown benchmark" in r.output
