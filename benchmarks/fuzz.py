"""Fuzzing the readers: mutated copies of small valid files, each read as a user's file is.

A reader passes when every input is either read or refused with the project's own error
(LogFileError, MapFileError, ConfigError: one line naming the file); any other exception,
an input that takes longer than --timeout-s, or one that needs more than --memory-gb is a
finding. Readers: carmen (a CARMEN log, plain and gzipped), bag (a ROS 2 bag folder),
map_server (YAML and its PGM or PNG image), movingai (.map), settings (a settings YAML).

    python benchmarks/fuzz.py [--inputs 100000] [--only carmen,bag,...] [--seed 0]
                              [--timeout-s 10] [--memory-gb 1] [--json FILE]

Prints one line per reader (inputs, read, refused, other exceptions by type, hangs, over
memory, peak resident memory) and the first few findings with how to rebuild them
(reader, seed, index). tests/test_fuzz.py drives the same readers and mutations with
hypothesis, a short run in CI.
"""

from __future__ import annotations

import argparse
import gzip
import io
import json
import resource
import signal
import tempfile
import time
import traceback
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# Values that break readers: non-numbers, extremes, signs, sizes.
NASTY = [b"nan", b"-nan", b"inf", b"-inf", b"0", b"-0", b"-1", b"1e300", b"-1e300", b"1e-320", b"99999999999",
         b"4294967297", b"0x10", b"1_000", b"true", b"null", b"", b" ", b"\x00", b"\xff\xfe", b"\n", b"#", b"[", b"{", b"-",
         b"65535", b"65536", b"256", b"255", b"P5", b"P2", b"map", b"height", b"width", b"FLASER", b"ROBOTLASER1"]


@dataclass
class Reader:
    """One reader under fuzzing: its seed files (name -> bytes, the one it opens first), the
    call, and the errors it may raise."""

    name: str
    seeds: Callable[[], list[dict[str, bytes]]]
    read: Callable[[Path], object]
    allowed: tuple[type[BaseException], ...]


def _carmen_seeds() -> list[dict[str, bytes]]:
    rng = np.random.default_rng(0)
    lines = ["# a comment", "PARAM robot_use_laser on nohost 0", "ODOM 0 0 0 0 0 0 0 host 0"]
    for k in range(4):
        r = " ".join(f"{v:.2f}" for v in np.append(rng.uniform(0.5, 8.0, 180), 81.91))
        lines.append(f"FLASER 181 {r} {k * 0.3} 0.1 0.02 {k * 0.3} 0.1 0.02 {k}.5 host {k}.5")
    r = " ".join(f"{v:.2f}" for v in rng.uniform(0.5, 8.0, 61))
    lines.append(f"ROBOTLASER1 0 -1.5708 3.1416 0.05236 30.0 0.01 0 61 {r} 0 1 2 0.1 1 2 0.1 0 0 0.5 0.5 1 5.5 host 5.5")
    text = ("\n".join(lines) + "\n").encode()
    return [{"log.log": text}, {"log.log.gz": gzip.compress(text, mtime=0)}]


def _read_carmen(path: Path):
    from rotornav.io.carmen import read_carmen

    return read_carmen(path)


def _bag_seeds() -> list[dict[str, bytes]]:
    import os

    from rotornav.io.bags import RunBag, write_run_bag
    from rotornav.sensors.laser import LaserScan

    rng = np.random.default_rng(0)
    scans = [LaserScan(rng.uniform(0.2, 10.0, 91), -0.8, 0.0175, 0.05, 30.0, 10.0 + 0.1 * k) for k in range(3)]
    seeds = []
    for storage in ("sqlite3", "mcap"):
        with tempfile.TemporaryDirectory() as folder:
            bag = write_run_bag(Path(folder) / "bag", RunBag(scans), storage=storage)
            files = sorted(bag.iterdir(), key=lambda p: p.name != "metadata.yaml")  # metadata.yaml first: it is opened
            seeds.append({os.path.relpath(p, bag): p.read_bytes() for p in files})
    return seeds


def _read_bag(path: Path):
    from rotornav.io.bags import read_bag

    return read_bag(path.parent)


def _map_server_seeds() -> list[dict[str, bytes]]:
    from PIL import Image

    pixels = np.full((12, 16), 254, dtype=np.uint8)
    pixels[[0, -1], :], pixels[:, [0, -1]], pixels[6, 3:9] = 0, 0, 0
    pixels[3, 10] = 205
    yaml_text = b"image: m.pgm\nresolution: 0.05\norigin: [-0.4, -0.3, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    p5 = b"P5\n# rotornav\n16 12\n255\n" + pixels.tobytes()
    p2 = b"P2\n16 12\n255\n" + b"\n".join(b" ".join(str(v).encode() for v in row) for row in pixels) + b"\n"
    png8, png16 = io.BytesIO(), io.BytesIO()
    Image.fromarray(pixels).save(png8, format="PNG")
    Image.fromarray(pixels.astype(np.uint16) * 257).save(png16, format="PNG")
    return [{"map.yaml": yaml_text, "m.pgm": p5}, {"map.yaml": yaml_text, "m.pgm": p2},
            {"map.yaml": yaml_text.replace(b"m.pgm", b"m.png"), "m.png": png8.getvalue()},
            {"map.yaml": yaml_text.replace(b"m.pgm", b"m.png") + b"mode: scale\n", "m.png": png16.getvalue()}]


def _read_map_server(path: Path):
    from rotornav.world import load

    return load(path)


def _movingai_seeds() -> list[dict[str, bytes]]:
    rows = ["@@@@@@@@@@", "@....T...@", "@.@@..G..@", "@..S.@@..@", "@@@@@@@@@@"]
    return [{"m.map": ("type octile\nheight 5\nwidth 10\nmap\n" + "\n".join(rows) + "\n").encode()}]


def _read_movingai(path: Path):
    from rotornav.world import load

    return load(path, cell_m=0.5)


def _settings_seeds() -> list[dict[str, bytes]]:
    from rotornav.config import Settings

    return [{"s.yaml": Settings().to_yaml(comments=True).encode()},
            {"s.yaml": b"slam:\n  matcher:\n    coarse_xy_m: 0.3\nlaser:\n  dropout: 0.01\nmission:\n  blackout_start_s: 4.5\n  max_time_s: 120\n"}]


def _read_settings(path: Path):
    from rotornav.config import load_settings

    return load_settings(path)


def readers() -> dict[str, Reader]:
    from rotornav.config import ConfigError
    from rotornav.io.laser_log import LogFileError
    from rotornav.io.map_server import MapFileError

    return {r.name: r for r in (
        Reader("carmen", _carmen_seeds, _read_carmen, (LogFileError,)),
        Reader("bag", _bag_seeds, _read_bag, (LogFileError,)),
        Reader("map_server", _map_server_seeds, _read_map_server, (MapFileError,)),
        Reader("movingai", _movingai_seeds, _read_movingai, (MapFileError,)),
        Reader("settings", _settings_seeds, _read_settings, (ConfigError,)),
    )}


def mutate(data: bytes, ops: list[tuple[int, float, float, int]]) -> bytes:
    """``data`` changed by each op (kind, where, how long, which), ``where`` and ``how long``
    as fractions of the data: flip a byte, insert or overwrite with a nasty value, delete or
    repeat a span, cut the end, swap two spans, or replace a number with a nasty value."""
    out = bytearray(data)
    for kind, where, span, which in ops:
        n = len(out)
        at, length = int(where * n), max(1, int(span * span * n))  # short spans mostly
        nasty = NASTY[which % len(NASTY)]
        if kind == 0 and n:
            out[min(at, n - 1)] ^= 1 << (which % 8)
        elif kind == 1:
            out[at:at] = nasty
        elif kind == 2:
            out[at : at + len(nasty)] = nasty
        elif kind == 3:
            del out[at : at + length]
        elif kind == 4:
            out[at:at] = out[at : at + length] * (1 + which % 3)
        elif kind == 5:
            del out[at:]
        elif kind == 6 and n > 2:
            a, b = out[:at], out[at:]
            out = bytearray(b + a)
        elif kind == 7:
            digits = [i for i in range(max(0, at - 64), min(n, at + 64)) if 48 <= out[i] <= 57]
            if digits:
                i = j = digits[0]
                while i > 0 and out[i - 1] in b"0123456789.-+e":
                    i -= 1
                while j < n and out[j] in b"0123456789.-+e":
                    j += 1
                out[i:j] = nasty
    return bytes(out)


def apply(files: dict[str, bytes], ops: list[tuple[int, float, float, int]], pick: int, gzip_text: bool) -> dict[str, bytes]:
    """One input: file ``pick`` (of ``files``) mutated by ``ops``; a gzipped file is mutated as
    bytes, or (``gzip_text``) as its text, compressed again."""
    files = dict(files)
    name = sorted(files)[pick % len(files)]
    if name.endswith(".gz") and gzip_text:
        files[name] = gzip.compress(mutate(gzip.decompress(files[name]), ops), mtime=0)
    else:
        files[name] = mutate(files[name], ops)
    return files


def run_one(reader: Reader, files: dict[str, bytes], folder: Path) -> None:
    """Writes ``files`` into ``folder`` and reads them; raises what the reader raises."""
    for old in folder.iterdir():
        old.unlink()
    for name, data in files.items():
        (folder / name).write_bytes(data)
    reader.read(folder / next(iter(files)))  # the first file is the one a user names


def random_ops(rng: np.random.Generator) -> list[tuple[int, float, float, int]]:
    return [(int(rng.integers(8)), float(rng.random()), float(rng.random()), int(rng.integers(1 << 16)))
            for _ in range(int(rng.integers(1, 5)))]


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang()


def fuzz(reader: Reader, inputs: int, seed: int, timeout_s: float, progress: bool = True) -> dict:
    """``inputs`` mutated inputs through ``reader``; counts and the first findings."""
    rng = np.random.default_rng(seed)
    seeds = reader.seeds()
    counts, other, findings = Counter(), Counter(), []
    signal.signal(signal.SIGALRM, _alarm)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for k in range(inputs):
            files = apply(seeds[int(rng.integers(len(seeds)))], random_ops(rng), int(rng.integers(8)), bool(rng.integers(2)))
            signal.setitimer(signal.ITIMER_REAL, timeout_s)
            try:
                run_one(reader, files, folder)
                counts["read"] += 1
            except reader.allowed:
                counts["refused"] += 1
            except _Hang:
                counts["hang"] += 1
                findings.append({"index": k, "kind": "hang"})
            except MemoryError:
                counts["memory"] += 1
                findings.append({"index": k, "kind": "memory"})
            except Exception as error:  # a finding: anything but the reader's own error
                counts["other"] += 1
                other[type(error).__name__] += 1
                if len(findings) < 20:
                    findings.append({"index": k, "kind": type(error).__name__, "message": str(error)[:200],
                                     "where": traceback.format_exc().strip().splitlines()[-3][:200]})
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
            if progress and (k + 1) % max(1, inputs // 20) == 0:
                print(f"  {reader.name}: {k + 1}/{inputs} ({time.perf_counter() - t0:.0f} s)", flush=True)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {"reader": reader.name, "inputs": inputs, "read": counts["read"], "refused": counts["refused"],
            "other": counts["other"], "other_by_type": dict(other), "hangs": counts["hang"], "over_memory": counts["memory"],
            "peak_rss_mb": peak_mb, "seconds": time.perf_counter() - t0, "seed": seed, "findings": findings}


def _limit_memory(gb: float) -> None:
    """Address space capped at what the process holds now plus ``gb``: an input that needs
    more raises MemoryError (counted), instead of taking the machine."""
    size_kb = next(int(line.split()[1]) for line in Path("/proc/self/status").read_text().splitlines() if line.startswith("VmSize"))
    limit = int(size_kb * 1024 + gb * 2**30)
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--inputs", type=int, default=100_000, help="mutated inputs per reader")
    parser.add_argument("--only", default="", help="comma-separated readers (default: all)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timeout-s", type=float, default=10.0, help="an input taking longer is a hang")
    parser.add_argument("--memory-gb", type=float, default=1.0, help="memory an input may take beyond the start")
    parser.add_argument("--json", type=Path, help="write the results here (atomically)")
    args = parser.parse_args()
    chosen = readers()
    names = [n for n in args.only.split(",") if n] or list(chosen)
    unknown = [n for n in names if n not in chosen]
    if unknown:
        parser.error(f"unknown reader(s) {', '.join(unknown)}: choose from {', '.join(chosen)}")
    for r in chosen.values():
        r.seeds()  # imports and seed files made before the memory cap
    _limit_memory(args.memory_gb)
    results = []
    for name in names:
        res = fuzz(chosen[name], args.inputs, args.seed, args.timeout_s)
        results.append(res)
        print(f"{name:11s} inputs {res['inputs']}: read {res['read']}, refused {res['refused']}, other {res['other']} "
              f"{res['other_by_type'] or ''}, hangs {res['hangs']}, over {args.memory_gb:g} GB {res['over_memory']}; "
              f"peak RSS {res['peak_rss_mb']:.0f} MB, {res['seconds']:.0f} s", flush=True)
        for f in res["findings"][:5]:
            print(f"    #{f['index']} {f['kind']}: {f.get('message', '')} at {f.get('where', '')}")
    if args.json:
        from rotornav.files import write_text_atomic

        write_text_atomic(args.json, json.dumps({"machine": "see docs", "results": results}, indent=2, default=float) + "\n")
    if any(r["other"] or r["hangs"] or r["over_memory"] for r in results):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
