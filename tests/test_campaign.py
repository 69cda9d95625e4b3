"""Campaigns: many small missions locally and on a local Ray, resumed after a stop, with
failures recorded and the rest run."""

import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rotornav.campaign import (Campaign, CampaignError, comparable, paired, read_results, run_campaign, summarize,
                               varied, wilson, write_summary)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from kill_resume import alive, children  # noqa: E402  (the long run's process tools: one copy)

# Tiny missions: the dead-end worlds flown for 3 s (a timeout each), about 0.2 s of wall time.
TINY = {"mission.max_time_s": [3.0]}


def tiny(**extra) -> Campaign:
    sets = dict(TINY)
    sets.update(extra.pop("sets", {}))
    return Campaign(["dead-end"], [0, 1], [0, 1], sets, **extra)


def test_wilson_interval_against_the_formula():
    # 7 of 10 at 95 %: the textbook Wilson interval is 0.3968 to 0.8922.
    lo, hi = wilson(7, 10)
    assert lo == pytest.approx(0.3968, abs=1e-4) and hi == pytest.approx(0.8922, abs=1e-4)
    assert wilson(0, 5)[0] == 0.0 and wilson(5, 5)[1] == 1.0
    # The interval holds the rate for every count up to 100 runs: at 6 of 6 rounding once put
    # the upper bound just below 1, and the success figure's error bar went negative.
    for n in range(1, 101):
        for k in range(n + 1):
            lo, hi = wilson(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0, (k, n)


def test_local_campaign_writes_results_and_summary(tmp_path):
    c = tiny(sets={"mission.wind_sigma_mps": [0.0, 0.2]})
    records = run_campaign(c, tmp_path, "local", workers=2)
    assert len(records) == 8 and all(r["status"] == "done" for r in records)
    assert len(read_results(tmp_path / "results.jsonl")) == 8
    # The product of what varies, each run once, seeds and settings as asked.
    keys = {(r["world_seed"], r["seed"], r["set"]["mission.wind_sigma_mps"]) for r in records}
    assert keys == {(w, s, v) for w in (0, 1) for s in (0, 1) for v in (0.0, 0.2)}
    paths = write_summary(records, c, tmp_path)
    assert {p.name for p in paths.values()} == {"summary.csv", "summary.md", "success.png", "errors.png", "paired.csv"}
    rows = summarize(records, varied(c))
    assert {r["parameter"] for r in rows} == {"world_seed", "seed", "mission.wind_sigma_mps"}
    assert all(r["runs"] == 4 for r in rows)
    assert all(r["outcomes"] == "timeout 4" for r in rows)  # each value's outcomes counted (3 s flights: all time out)
    assert "mission.wind_sigma_mps" in (tmp_path / "summary.md").read_text()
    assert "Paired against the first value" in (tmp_path / "summary.md").read_text()
    # One worker gives the same missions as two.
    one = run_campaign(c, tmp_path / "one", "local", workers=1)
    assert sorted(map(json.dumps, map(comparable, one))) == sorted(map(json.dumps, map(comparable, records)))


def test_paired_ratios_against_a_hand_computation():
    """paired() on made-up records, two settings varied over two worlds and two seeds. Setting
    a's second value halves the SLAM error of half the missions and doubles the other half's:
    over 8 pairs the log ratios are +-ln 2, so the geometric mean is 1 and its standard error
    ln 2 / sqrt(7) (sample deviation ln 2 sqrt(8 / 7), over sqrt(8)). Setting b's second value
    triples every error: 3, standard error 0. Each mission's base error depends on b, so
    pairing across b's values would show. One failed mission leaves its pair unmeasured: a's
    ratio is then over 4 halvings and 3 doublings, 2^(-1/7)."""
    import itertools

    def record(world, seed, a, b, failed=False):
        factor = (0.5 if seed == 0 else 2.0) if a == 2 else 1.0
        rms = 0.01 * (1 + seed + (world == "maze")) * (3.0 if b == 20 else 1.0) * factor
        metrics = None if failed else {"slam_position_rms_m": rms, "slam_position_max_m": 2 * rms}
        return {"world": world, "world_seed": 0, "seed": seed, "set": {"a": a, "b": b},
                "status": "failed" if failed else "done", "outcome": "failed" if failed else "reached", "metrics": metrics}

    c = Campaign(["office", "maze"], [0], [0, 1], {"a": [1, 2], "b": [10, 20]})
    combos = list(itertools.product(("office", "maze"), (0, 1), (1, 2), (10, 20)))
    rows = {r["setting"]: r for r in paired([record(*k) for k in combos], c)}
    a, b = rows["a"], rows["b"]
    assert (a["value"], a["against"], a["pairs"], a["measured"]) == (2, 1, 8, 8)
    assert a["slam_rms_ratio"] == pytest.approx(1.0, abs=1e-12)
    assert a["slam_rms_ratio_se"] == pytest.approx(math.log(2) / math.sqrt(7), rel=1e-12)
    assert a["slam_largest_ratio"] == pytest.approx(1.0, abs=1e-12) and a["rms_better"] == 4
    assert b["slam_rms_ratio"] == pytest.approx(3.0, rel=1e-12) and b["slam_rms_ratio_se"] == pytest.approx(0.0, abs=1e-12)

    records = [record(*k, failed=(k == ("maze", 1, 2, 20))) for k in combos]
    rows = {r["setting"]: r for r in paired(records, c)}
    a, b = rows["a"], rows["b"]
    assert (a["pairs"], a["measured"], a["reached"], a["reached_against"]) == (8, 7, 7, 8)
    assert a["slam_rms_ratio"] == pytest.approx(2 ** (-1 / 7), rel=1e-12)
    assert (b["measured"], b["slam_rms_ratio"]) == (7, pytest.approx(3.0, rel=1e-12))
    # A setting with one value, or none varied, gives no rows.
    assert paired(records, Campaign(["office"], [0], [0, 1], {"a": [1]})) == []


def test_a_failing_mission_is_recorded_and_the_rest_run(tmp_path):
    # 3 Hz does not divide the 10 Hz command rate: the mission raises; 5 Hz flies.
    c = tiny(sets={"mission.slam_rate_hz": [3.0, 5.0]})
    records = run_campaign(c, tmp_path, "local", workers=2)
    failed = [r for r in records if r["status"] == "failed"]
    assert len(failed) == 4 and all(r["set"]["mission.slam_rate_hz"] == 3.0 for r in failed)
    assert all("slam_rate_hz" in r["error"] for r in failed)
    assert sum(r["status"] == "done" for r in records) == 4


def test_a_mission_past_its_time_limit_is_failed(tmp_path):
    records = run_campaign(tiny(time_limit_s=0.05), tmp_path, "local", workers=1)
    assert all(r["status"] == "failed" and "time limit of 0.05 s" in r["error"] for r in records)


def test_resume_after_a_stop_ends_as_an_uninterrupted_campaign(tmp_path):
    whole = run_campaign(tiny(), tmp_path / "whole", "local", workers=2)

    def stop_after_two(done, total, counts):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_campaign(tiny(), tmp_path / "cut", "local", workers=2, progress=stop_after_two)
    kept = read_results(tmp_path / "cut" / "results.jsonl")
    assert len(kept) == 2  # what finished is on disk
    with open(tmp_path / "cut" / "results.jsonl", "a") as f:
        f.write('{"id": "half a line')  # a write cut short by the stop
    told = []
    resumed = run_campaign(tiny(), tmp_path / "cut", "local", workers=2, resumed=lambda done, todo: told.append((done, todo)))
    assert told == [(2, 2)]  # the resume says what was done and what is left
    assert len(resumed) == 4
    assert sorted(map(json.dumps, map(comparable, resumed))) == sorted(map(json.dumps, map(comparable, whole)))
    assert len(read_results(tmp_path / "cut" / "results.jsonl")) == 4  # nothing ran twice


def test_sigint_keeps_finished_results(tmp_path):
    # Forty missions of 10 s of flight (about 0.4 s each): SIGINT after the second.
    out = tmp_path / "c"
    cmd = [sys.executable, "-m", "rotornav.cli", "campaign", "--out", str(out), "--worlds", "dead-end",
           "--world-seeds", "0..9", "--seeds", "0..3", "--set", "mission.max_time_s=10", "--workers", "2"]
    # The child raises KeyboardInterrupt on SIGINT even where it inherits SIGINT ignored, as a
    # shell's background job (and so a CI runner that starts one) does.
    interruptible = [sys.executable, "-c", "import runpy, signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
                     "sys.argv[0] = 'rotornav'; runpy.run_module('rotornav.cli', run_name='__main__')", *cmd[3:]]
    proc = subprocess.Popen(interruptible, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    results = out / "results.jsonl"
    deadline = time.time() + 60
    while time.time() < deadline and (not results.exists() or len(read_results(results)) < 2):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    kept = read_results(results)
    assert proc.returncode == 130 and "run the same command to resume" in err
    assert 2 <= len(kept) < 40
    assert len({r["id"] for r in kept}) == len(kept)
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert f"resume    {len(kept)} done, {40 - len(kept)} to run" in done.stdout
    again = read_results(results)
    assert len(again) == 40 and {r["id"] for r in kept} <= {r["id"] for r in again}


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="workers die with their parent through Linux's prctl")
def test_kill_9_leaves_no_worker_and_the_resume_runs_each_mission_once(tmp_path):
    """The campaign killed with SIGKILL mid-run (twice, at different moments): within 5 s no
    worker of it is left flying, and the resumed campaign holds every mission exactly once,
    with the results of an uninterrupted run."""
    out = tmp_path / "c"
    cmd = [sys.executable, "-m", "rotornav.cli", "campaign", "--out", str(out), "--worlds", "dead-end",
           "--world-seeds", "0..4", "--seeds", "0..1", "--set", "mission.max_time_s=6", "--workers", "2"]
    results = out / "results.jsonl"
    for at_least in (1, 4):
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.time() + 90
        while time.time() < deadline and (not results.exists() or len(read_results(results)) < at_least):
            time.sleep(0.05)
        workers = children(proc.pid)
        assert workers, "the campaign had no workers to kill"
        proc.kill()
        proc.wait(timeout=10)
        time.sleep(5)
        assert not [w for w in workers if alive(w)], "workers flew on after their campaign was killed"
    assert len(read_results(results)) < 10
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    again = read_results(results)
    assert len(again) == 10 and len({r["id"] for r in again}) == 10  # every mission, once
    whole = run_campaign(Campaign(["dead-end"], list(range(5)), [0, 1], {"mission.max_time_s": [6]}), tmp_path / "whole", "local", workers=2)
    assert sorted(map(json.dumps, map(comparable, again))) == sorted(map(json.dumps, map(comparable, whole)))


def test_a_second_campaign_into_the_same_folder_is_refused(tmp_path):
    from rotornav.campaign import _FolderLock

    held = _FolderLock(tmp_path)
    try:
        with pytest.raises(CampaignError, match=f"another campaign is running into this folder \\(pid {__import__('os').getpid()}\\)"):
            run_campaign(tiny(), tmp_path, "local", workers=1)
    finally:
        held.release()
    assert len(run_campaign(tiny(), tmp_path, "local", workers=1)) == 4  # free again once released


def test_wrong_shaped_result_lines_are_skipped_with_their_line_number(tmp_path):
    run_campaign(tiny(), tmp_path, "local", workers=1)
    lines = (tmp_path / "results.jsonl").read_text().splitlines()
    # Valid JSON of the wrong shape (was a KeyError that stopped the resume), then a cut last line.
    (tmp_path / "results.jsonl").write_text("\n".join([lines[0], '{"id": 3}', "[1, 2]", *lines[2:]]) + '\n{"id": "cut sh')
    warned = []
    records = run_campaign(tiny(), tmp_path, "local", workers=1, warn=warned.append)
    assert len(records) == 4 and len({r["id"] for r in records}) == 4
    assert [w.split(": ")[0].rsplit(":", 1)[1] for w in warned] == ["2", "3", "6"]  # line numbers, the cut one too
    text = (tmp_path / "results.jsonl").read_text()
    assert text.endswith("\n") and '"cut sh' not in text  # the cut line is gone, not left behind


def test_bad_settings_are_refused_before_anything_runs(tmp_path):
    with pytest.raises(CampaignError, match="unknown setting 'mission.nope'"):
        run_campaign(tiny(sets={"mission.nope": [1]}), tmp_path / "a")
    with pytest.raises(CampaignError, match="mission.wind_sigma_mps = -1"):
        run_campaign(tiny(sets={"mission.wind_sigma_mps": [0.1, -1]}), tmp_path / "b")
    with pytest.raises(CampaignError, match="must be a whole multiple of grid.cell_m"):  # settings that clash
        run_campaign(tiny(sets={"grid.cell_m": [0.03]}), tmp_path / "d")
    with pytest.raises(CampaignError, match="is neither a kind"):
        run_campaign(Campaign(["castle"], [0], [0]), tmp_path / "c")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_campaign_file(tmp_path):
    (tmp_path / "c.yaml").write_text("worlds: [dead-end]\nworld_seeds: 0..1\nseeds: [0]\nset:\n  mission.max_time_s: [3.0]\n")
    c = Campaign.from_file(tmp_path / "c.yaml")
    assert c.world_seeds == [0, 1] and c.seeds == [0] and c.sets == {"mission.max_time_s": [3.0]}
    (tmp_path / "bad.yaml").write_text("worlds: [dead-end]\nrepeats: 3\n")
    with pytest.raises(CampaignError, match="unknown campaign field"):
        Campaign.from_file(tmp_path / "bad.yaml")


def test_ray_gives_the_same_missions_as_local(tmp_path):
    pytest.importorskip("ray", reason="Ray is the cluster extra: pip install 'rotornav[cluster]'")
    local = run_campaign(tiny(), tmp_path / "local", "local", workers=2)
    on_ray = run_campaign(tiny(), tmp_path / "ray", "ray")
    assert sorted(map(json.dumps, map(comparable, on_ray))) == sorted(map(json.dumps, map(comparable, local)))
    assert not math.isnan(summarize(on_ray, ["world_seed"])[0]["success_rate"])

