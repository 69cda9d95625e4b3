"""Campaigns: many missions over worlds, seeds and setting values, on this machine's cores
(a process pool) or on a Ray cluster, each result appended to ``results.jsonl`` as it
finishes so that a stopped campaign resumes where it was.

The runs are the product of the worlds, the world seeds, the seeds and the values of each
``--set`` setting. Every combination of settings is validated before anything runs.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import signal
import time
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from rotornav.config import (
    WORLD_KINDS,
    ConfigError,
    load_settings,
    merged,
    planner_margin_m,
    settings_from_dict,
)
from rotornav.files import json_text
from rotornav.mission import (
    TIMING_FIELDS,  # summary fields that depend on the machine, not the flight
)


class CampaignError(ValueError):
    """A campaign that cannot run as given; the message says what is wrong."""


def parse_values(text: str, what: str) -> list[int]:
    """Integers from a range ``0..9`` (both ends included) or a list ``1,4,7``."""
    text = str(text).strip()
    try:
        if ".." in text:
            a, b = (int(v) for v in text.split(".."))
            if b < a:
                raise CampaignError(f"{what}: the range {text} runs backwards")
            return list(range(a, b + 1))
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise CampaignError(f"{what} must be a range like 0..9 or a list like 1,4,7 of integers, got {text!r}") from None


def _setting_value(text: str) -> Any:
    """A --set value as YAML reads it (numbers, true/false, strings)."""
    return yaml.safe_load(text) if text.strip() else text


def parse_sets(items: Iterable[str]) -> dict[str, list[Any]]:
    """``KEY=V1,V2,...`` items as {dotted key: [values]}."""
    out: dict[str, list[Any]] = {}
    for item in items:
        if "=" not in item:
            raise CampaignError(f"--set expects KEY=V1,V2,... (a dotted setting name), got {item!r}")
        key, values = item.split("=", 1)
        out[key.strip()] = [_setting_value(v) for v in values.split(",")]
    return out


def nested_setting(key: str, value: Any) -> dict:
    """A dotted setting name and its value as nested mappings: a.b=1 as {"a": {"b": 1}}."""
    d: dict = value
    for part in reversed(key.split(".")):
        d = {part: d}
    return d


@dataclass
class Campaign:
    """What to run: worlds (kinds or map files) x world seeds x seeds x the values of each
    setting, over the base settings (a named preset and a YAML file over the defaults)."""

    worlds: list[str]
    world_seeds: list[int]
    seeds: list[int]
    sets: dict[str, list[Any]] = field(default_factory=dict)
    config: str | None = None
    time_limit_s: float = 600.0
    preset: str | None = None

    @classmethod
    def from_file(cls, path: str | Path) -> Campaign:
        """A campaign from YAML: worlds, world_seeds, seeds (ranges or lists), set (a mapping
        of dotted names to lists of values), config, preset, time_limit_s."""
        path = Path(path)
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except (OSError, yaml.YAMLError) as error:
            raise CampaignError(f"cannot read campaign file {path}: {error}") from None
        if not isinstance(data, dict):
            raise CampaignError(f"{path}: expected a mapping (worlds, world_seeds, seeds, set, ...)")
        unknown = set(data) - {"worlds", "world_seeds", "seeds", "set", "config", "preset", "time_limit_s"}
        if unknown:
            raise CampaignError(f"{path}: unknown campaign field(s) {', '.join(sorted(unknown))}")
        worlds = data.get("worlds", ["office"])
        worlds = worlds.split(",") if isinstance(worlds, str) else [str(w) for w in worlds]
        as_list = lambda v, what: parse_values(v, what) if isinstance(v, (str, int)) else [int(x) for x in v]  # noqa: E731
        sets = {k: (v if isinstance(v, list) else [v]) for k, v in (data.get("set") or {}).items()}
        return cls(worlds, as_list(data.get("world_seeds", "0"), "world_seeds"), as_list(data.get("seeds", "0"), "seeds"),
                   sets, data.get("config"), float(data.get("time_limit_s", 600.0)), data.get("preset"))

    def runs(self) -> list[dict]:
        """Every run as a plain dict (its parameters and id), settings validated first."""
        if not self.worlds or not self.world_seeds or not self.seeds:
            raise CampaignError("a campaign needs at least one world, one world seed and one seed")
        for w in self.worlds:
            if w not in WORLD_KINDS and not Path(w).exists():
                raise CampaignError(f"world {w!r} is neither a kind ({', '.join(WORLD_KINDS)}) nor an existing map file")
        try:
            base = load_settings(self.config, self.preset).model_dump()
        except ConfigError as error:
            raise CampaignError(str(error)) from None
        keys = list(self.sets)
        for k in keys:  # refuse a bad name, then a bad value, before anything runs
            if not _has_key(base, k):
                raise CampaignError(f"unknown setting {k!r} in --set (see rotornav config for the names)")
        combos = list(itertools.product(*(self.sets[k] for k in keys))) or [()]
        for combo in combos:
            data = base
            for k, v in zip(keys, combo):
                data = merged(data, nested_setting(k, v))
            try:
                settings_from_dict(data, "--set")
            except ConfigError as error:
                raise CampaignError(str(error)) from None
        runs = []
        for world, wseed, seed, combo in itertools.product(self.worlds, self.world_seeds, self.seeds, combos):
            params = {"world": world, "world_seed": wseed, "seed": seed, "set": dict(zip(keys, combo))}
            params["id"] = run_id(params)
            params["config"], params["preset"] = self.config, self.preset
            params["time_limit_s"] = self.time_limit_s
            runs.append(params)
        return runs


def _has_key(data: dict, dotted: str) -> bool:
    d: Any = data
    for part in dotted.split("."):
        if not isinstance(d, dict) or part not in d:
            return False
        d = d[part]
    return True


def run_id(params: dict) -> str:
    """A stable id of a run's parameters: the key that resume skips by."""
    text = json.dumps({k: params[k] for k in ("world", "world_seed", "seed", "set")}, sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


class _TimeLimit(Exception):
    pass


def run_one(params: dict) -> dict:
    """One mission of a campaign; never raises: a failure is recorded with its error text."""
    from rotornav.mission import fly_mission
    from rotornav.world import world_from_spec

    t0 = time.perf_counter()
    record = {k: params[k] for k in ("id", "world", "world_seed", "seed", "set")}
    limit = float(params.get("time_limit_s") or 0)
    old = None
    try:
        base = load_settings(params.get("config"), params.get("preset")).model_dump()
        for k, v in params["set"].items():
            base = merged(base, nested_setting(k, v))
        settings = settings_from_dict(base, "--set")
        world = world_from_spec(params["world"], params["world_seed"], settings.vehicle.radius_m,
                                settings.world.movingai_cell_m, settings.world.map_straighten_px,
                                planner_margin_m(settings))
        if limit > 0 and hasattr(signal, "SIGALRM"):
            def _alarm(signum, frame):  # noqa: ARG001
                raise _TimeLimit()
            try:
                old = signal.signal(signal.SIGALRM, _alarm)
                signal.setitimer(signal.ITIMER_REAL, limit)
            except ValueError:  # not the main thread (some Ray workers): no limit there
                old = None
        summary = fly_mission(world, world.start, world.goal, settings, params["seed"]).summary()
        record.update(status="done", outcome=summary["outcome"], metrics=summary, error=None)
    except _TimeLimit:
        record.update(status="failed", outcome="failed", metrics=None, error=f"passed the time limit of {limit:g} s")
    except Exception as error:  # noqa: BLE001 - a failed mission is data, the campaign goes on
        record.update(status="failed", outcome="failed", metrics=None, error=f"{type(error).__name__}: {error}")
    finally:
        if old is not None:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
    record["wall_time_s"] = time.perf_counter() - t0
    return record


RECORD_KEYS = ("id", "world", "world_seed", "seed", "set", "status", "outcome")  # what a result line must hold


def read_results(path: Path, warn: Callable[[str], None] | None = None) -> list[dict]:
    """The records of results.jsonl. A line cut short by a stop, or one that is not a record
    (not JSON, or without RECORD_KEYS), is skipped, with a ``warn`` naming its line number."""
    if not path.exists():
        return []
    out = []
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            record = None
        if not isinstance(record, dict) or any(k not in record for k in RECORD_KEYS):
            if warn and line.strip():
                warn(f"{path}:{number}: not a result record, skipped (its mission runs again)")
            continue
        out.append(record)
    return out


class _Appender:
    """Appends one JSON line per result and syncs it: nothing finished is lost."""

    def __init__(self, path: Path):
        self.path = path
        # A stop can leave a half-written last line: cut it off, so the file holds whole records only.
        if path.exists() and path.stat().st_size > 0:
            data = path.read_bytes()
            if not data.endswith(b"\n"):
                with open(path, "r+b") as f:
                    f.truncate(data.rfind(b"\n") + 1)
        self.file = open(path, "a", encoding="utf-8")

    def __call__(self, record: dict) -> None:
        self.file.write(json_text(record, None) + "\n")
        self.file.flush()
        os.fsync(self.file.fileno())

    def close(self) -> None:
        self.file.close()


class _FolderLock:
    """An exclusive lock on a campaign folder (flock on its .lock file), held for the run: a
    second campaign into the same folder is refused instead of flying every mission twice."""

    def __init__(self, folder: Path):
        import fcntl

        self.file = open(folder / ".lock", "a+")
        try:
            fcntl.flock(self.file.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self.file.seek(0)
            holder = self.file.read().strip() or "another process"
            self.file.close()
            raise CampaignError(f"{folder}: another campaign is running into this folder ({holder}); "
                                "wait for it, or choose another --out") from None
        self.file.seek(0)
        self.file.truncate()
        self.file.write(f"pid {os.getpid()}\n")
        self.file.flush()

    def release(self) -> None:
        self.file.close()  # closing drops the flock


def run_campaign(campaign: Campaign, out: str | Path, engine: str = "local", workers: int | None = None,
                 address: str | None = None, progress: Callable[[int, int, Counter], None] | None = None,
                 warn: Callable[[str], None] | None = None, resumed: Callable[[int, int], None] | None = None) -> list[dict]:
    """Runs what ``out/results.jsonl`` does not hold yet and returns every record. Ray is
    connected (or started) before anything is written; the folder is locked for the run;
    ``warn`` hears of result lines skipped as unreadable; ``resumed(done, to_run)`` of a
    campaign that some missions of had already finished."""
    runs = campaign.runs()
    if engine not in ("local", "ray"):
        raise CampaignError(f"engine must be local or ray, got {engine!r}")
    ray = None
    if engine == "ray":
        ray = _connect_ray(address)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lock = _FolderLock(out)
    try:
        return _run_locked(runs, out, ray, workers, progress, warn, resumed)
    finally:
        lock.release()


def _run_locked(runs: list[dict], out: Path, ray, workers: int | None, progress, warn, resumed) -> list[dict]:
    results_path = out / "results.jsonl"
    done = {r["id"]: r for r in read_results(results_path, warn)}
    todo = [r for r in runs if r["id"] not in done]
    wanted = {r["id"] for r in runs}
    counts = Counter(r["outcome"] for r in done.values() if r["id"] in wanted)
    total, finished = len(runs), len(runs) - len(todo)
    if finished and resumed:
        resumed(finished, len(todo))
    append = _Appender(results_path)
    from concurrent.futures.process import BrokenProcessPool

    try:
        for record in (_ray_map(ray, todo) if ray is not None else _local_map(todo, workers)):
            append(record)
            done[record["id"]] = record
            counts[record["outcome"]] += 1
            finished += 1
            if progress:
                progress(finished, total, counts)
    except BrokenProcessPool:
        raise CampaignError(f"a worker process died; the {finished} finished missions are kept in {results_path}: "
                            "run the same command again to resume") from None
    finally:
        append.close()
    return [done[r["id"]] for r in runs if r["id"] in done]


def _local_map(runs: list[dict], workers: int | None):
    """Results as they finish, from a pool of processes (in order of completion)."""
    if not runs:
        return
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    n = workers or os.cpu_count() or 1
    if n <= 1:
        for r in runs:
            yield run_one(r)
        return
    with ProcessPoolExecutor(max_workers=n, initializer=_die_with_parent, initargs=(os.getpid(),)) as pool:
        pending = {pool.submit(run_one, r) for r in runs}
        try:
            while pending:
                ready, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in ready:
                    yield f.result()
        except BaseException:
            for f in pending:
                f.cancel()
            raise


def _die_with_parent(parent_pid: int) -> None:
    """In a worker: the kernel kills it when the campaign dies (kill -9 included), so that
    no mission flies on unwatched (Linux's PR_SET_PDEATHSIG; elsewhere, a no-op)."""
    import ctypes

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent_pid:  # the parent died before the call: go now
        os.kill(os.getpid(), signal.SIGKILL)


def _connect_ray(address: str | None):
    try:
        import ray
    except ImportError:
        raise CampaignError("--engine ray needs Ray: pip install 'rotornav[cluster]'") from None
    if address and address != "auto":
        _check_reachable(address)
    try:
        if address:
            ray.init(address=address, ignore_reinit_error=True, logging_level="ERROR", log_to_driver=False)
        else:
            ray.init(ignore_reinit_error=True, logging_level="ERROR", log_to_driver=False, include_dashboard=False)
    except Exception as error:  # noqa: BLE001 - any failure to connect is the user's to fix
        raise CampaignError(f"cannot reach the Ray cluster at {address or 'a new local Ray'}: {error}") from None
    return ray


def _check_reachable(address: str, timeout_s: float = 3.0) -> None:
    """Refuses a Ray address whose host and port do not answer (Ray itself would retry for
    a minute and more)."""
    import socket

    hostport = address.split("://", 1)[-1]
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():
        raise CampaignError(f"Ray address {address!r} must be host:port (or ray://host:port, or auto)")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout_s):
            pass
    except OSError as error:
        raise CampaignError(f"cannot reach the Ray cluster at {address}: {error.strerror or error}") from None


def _ray_map(ray, runs: list[dict]):
    if not runs:
        return
    remote = ray.remote(run_one)
    pending = [remote.remote(r) for r in runs]
    try:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                yield ray.get(ref)
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise


# --- the summary -------------------------------------------------------------------------


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a success rate (95 % by default)."""
    if n == 0:
        return (math.nan, math.nan)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # At p = 0 or 1 a bound is p itself, which rounding can put a hair on the wrong side
    # of (6 of 6 gave 0.9999999999999999): the interval always holds the rate.
    return (min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half)))


def varied(campaign: Campaign) -> list[str]:
    """The parameters that take more than one value: world, world_seed, seed, set keys."""
    out = [k for k, v in (("world", campaign.worlds), ("world_seed", campaign.world_seeds), ("seed", campaign.seeds)) if len(v) > 1]
    return out + [k for k, v in campaign.sets.items() if len(v) > 1] or ["world"]


def _value(record: dict, parameter: str):
    return record["set"].get(parameter) if parameter in record["set"] else record[parameter]


def summarize(records: list[dict], parameters: list[str]) -> list[dict]:
    """One row per value of each varied parameter: runs, success rate with its 95 % interval,
    SLAM error and length ratio quantiles, real-time factor, and the count of each outcome
    (so a campaign over faults says what each fault led to)."""
    rows = []
    q = lambda v, p: float(np.percentile(v, p)) if len(v) else math.nan  # noqa: E731
    for parameter in parameters:
        values = sorted({json.dumps(_value(r, parameter), default=str) for r in records})
        for text in values:
            group = [r for r in records if json.dumps(_value(r, parameter), default=str) == text]
            ok = [r for r in group if r["outcome"] == "reached"]
            metrics = [r["metrics"] for r in group if r["metrics"]]
            slam = [m["slam_position_rms_m"] for m in metrics if m["slam_position_rms_m"] == m["slam_position_rms_m"]]
            ratio = [r["metrics"]["length_ratio"] for r in ok]
            rtf = [m["real_time_factor"] for m in metrics]
            lo, hi = wilson(len(ok), len(group))
            rows.append({
                "parameter": parameter, "value": json.loads(text), "runs": len(group),
                "reached": len(ok), "failed": sum(r["status"] == "failed" for r in group),
                "success_rate": len(ok) / len(group), "success_low": lo, "success_high": hi,
                "slam_rms_median_m": q(slam, 50), "slam_rms_p90_m": q(slam, 90),
                "length_ratio_median": q(ratio, 50), "length_ratio_p90": q(ratio, 90),
                "real_time_factor_median": q(rtf, 50),
                "outcomes": ", ".join(f"{k} {n}" for k, n in sorted(Counter(r["outcome"] for r in group).items())),
            })
    return rows


def _ratio(new: list[float], base: list[float]) -> tuple[float, float]:
    """The geometric mean of new / base over pairs and its standard error (delta method:
    the mean log ratio's standard error times the mean); NaN where undefined."""
    logs = np.log(np.asarray(new, dtype=float) / np.asarray(base, dtype=float))
    if len(logs) == 0:
        return (math.nan, math.nan)
    mean = float(np.exp(logs.mean()))
    return (mean, mean * float(logs.std(ddof=1)) / math.sqrt(len(logs)) if len(logs) > 1 else math.nan)


def paired(records: list[dict], campaign: Campaign) -> list[dict]:
    """Each later value of a setting given more than one, against its first value, mission by
    mission: the same world, world seed, seed and values of the other settings. Missions
    differ several times over with their world and noise, and a change that moves them all by
    a few per cent is lost between medians; the ratio within each pair is not. Per value: the
    pairs, the SLAM position RMS and largest error as the geometric mean of their paired
    ratios with its standard error (over the pairs where both flew and measured an error),
    the pairs whose RMS the value made smaller, and the goals reached with each of the two."""
    def key(r: dict, name: str) -> str:
        others = {k: v for k, v in r["set"].items() if k != name}
        return json.dumps([r["world"], r["world_seed"], r["seed"], others], sort_keys=True, default=str)

    def errors(r: dict) -> tuple[float, float] | None:
        m = r.get("metrics") or {}
        rms, largest = m.get("slam_position_rms_m", math.nan), m.get("slam_position_max_m", math.nan)
        return (rms, largest) if r["status"] == "done" and rms > 0 and largest > 0 else None  # NaN fails both

    rows = []
    for name, values in campaign.sets.items():
        by_value: dict[str, dict[str, dict]] = {}
        for r in records:
            by_value.setdefault(json.dumps(r["set"].get(name), default=str), {})[key(r, name)] = r
        base = by_value.get(json.dumps(values[0], default=str), {})
        for value in values[1:]:
            other = by_value.get(json.dumps(value, default=str), {})
            pairs = [(base[k], other[k]) for k in sorted(set(base) & set(other))]
            measured = [(errors(b), errors(o)) for b, o in pairs]
            measured = [(b, o) for b, o in measured if b is not None and o is not None]
            rms = _ratio([o[0] for _, o in measured], [b[0] for b, _ in measured])
            largest = _ratio([o[1] for _, o in measured], [b[1] for b, _ in measured])
            rows.append({
                "setting": name, "value": value, "against": values[0], "pairs": len(pairs), "measured": len(measured),
                "slam_rms_ratio": rms[0], "slam_rms_ratio_se": rms[1],
                "slam_largest_ratio": largest[0], "slam_largest_ratio_se": largest[1],
                "rms_better": sum(o[0] < b[0] for b, o in measured),
                "reached": sum(o["outcome"] == "reached" for _, o in pairs),
                "reached_against": sum(b["outcome"] == "reached" for b, _ in pairs),
            })
    return rows


def write_summary(records: list[dict], campaign: Campaign, out: str | Path) -> dict[str, Path]:
    """summary.csv, summary.md, success.png and errors.png in ``out``; paired.csv too when a
    setting takes more than one value (``paired``)."""
    from rotornav.files import write_text_atomic
    from rotornav.io.tables import write_csv

    out = Path(out)
    rows = summarize(records, varied(campaign))
    cols = {k: np.array([r[k] for r in rows], dtype=object) for k in rows[0]} if rows else {}
    paths = {"csv": write_csv(out / "summary.csv", cols)} if rows else {}
    lines = [f"# Campaign: {len(records)} missions", "",
             "| parameter | value | runs | reached | success (95 % interval) | SLAM RMS median / p90 (cm) | length ratio median / p90 | RTF median | outcomes |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(f"| {r['parameter']} | {r['value']} | {r['runs']} | {r['reached']} | {100 * r['success_rate']:.1f} % "
                     f"({100 * r['success_low']:.1f} to {100 * r['success_high']:.1f}) | {100 * r['slam_rms_median_m']:.2f} / "
                     f"{100 * r['slam_rms_p90_m']:.2f} | {r['length_ratio_median']:.3f} / {r['length_ratio_p90']:.3f} | "
                     f"{r['real_time_factor_median']:.1f} | {r['outcomes']} |")
    pairs = paired(records, campaign)
    if pairs:
        paths["paired"] = write_csv(out / "paired.csv", {k: np.array([r[k] for r in pairs], dtype=object) for k in pairs[0]})
        lines += ["", "Paired against the first value (the same world, world seed, seed and other settings; "
                  "ratios are geometric means of the pairs' ratios, +- one standard error):", "",
                  "| setting | value | against | pairs | SLAM RMS ratio | largest error ratio | RMS smaller in | reached |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for r in pairs:
            lines.append(f"| {r['setting']} | {r['value']} | {r['against']} | {r['pairs']} | {r['slam_rms_ratio']:.3f} +- "
                         f"{r['slam_rms_ratio_se']:.3f} | {r['slam_largest_ratio']:.3f} +- {r['slam_largest_ratio_se']:.3f} | "
                         f"{r['rms_better']} of {r['measured']} | {r['reached']} against {r['reached_against']} |")
    outcomes = Counter(r["outcome"] for r in records)
    lines += ["", "Outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(outcomes.items()))]
    failed = [r for r in records if r["status"] == "failed"]
    if failed:
        lines += ["", "Failed missions, by error:"]
        for error, n in Counter(r["error"] for r in failed).most_common():
            first = next(r for r in failed if r["error"] == error)
            lines.append(f"- {n} x {error} (e.g. {first['world']} world seed {first['world_seed']} seed {first['seed']} {first['set']})")
    paths["md"] = write_text_atomic(out / "summary.md", "\n".join(lines) + "\n")
    from rotornav.viz.campaign_plot import plot_errors_distribution, plot_success

    paths["success"] = plot_success(rows, out / "success.png")
    paths["errors"] = plot_errors_distribution(records, varied(campaign), out / "errors.png")
    return paths


def comparable(record: dict) -> dict:
    """A record without what depends on the machine (wall times, time shares)."""
    r = {k: v for k, v in record.items() if k != "wall_time_s"}
    if r.get("metrics"):
        r["metrics"] = {k: v for k, v in r["metrics"].items() if k not in TIMING_FIELDS}
    return r


__all__ = ["Campaign", "CampaignError", "comparable", "paired", "parse_sets", "parse_values", "read_results",
           "run_campaign", "run_one", "summarize", "wilson", "write_summary"]
