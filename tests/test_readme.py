"""The README is a manual that works: every command in its fenced bash blocks runs as written
(in order, in one scratch folder, the shared data at its real place), but the ones the README
itself says take minutes; and the main job prints what the README shows, to the digit."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DATA = ROOT.parent / "shared" / "data"


def fenced(kind: str) -> list[str]:
    """The lines of the README's fenced blocks of ``kind`` (bash, text)."""
    return [line for block in re.findall(rf"^```{kind}\n(.*?)^```", README.read_text(), re.S | re.M)
            for line in block.splitlines()]


def readme_commands() -> list[tuple[str, str]]:
    """(command, why not run or '') for each rotornav or python command of the bash blocks;
    `pip install` steps and the test command itself are the set-up, not commands to run here."""
    out = []
    for line in fenced("bash"):
        code = line.split(" #", 1)[0].strip()
        comment = line.split(" #", 1)[1] if " #" in line else ""
        for part in (p.strip() for p in code.split("&&")):
            if part.startswith("pip install") or part.startswith("python -m pytest") or not part:
                continue
            long = re.search(r"\b\d+ min", comment)
            out.append((part, f"the README says it takes {long.group(0)}" if long else ""))
    return out


def test_the_readme_is_a_manual_of_at_most_350_lines():
    assert len(README.read_text().splitlines()) <= 350
    commands = [c for c, _ in readme_commands()]
    # One example each of the commands a user meets first.
    for name in ("fly", "world", "plan", "slam", "campaign", "maneuver", "trim", "linearize", "config", "bench"):
        assert any(c.startswith(f"rotornav {name}") for c in commands), name


@pytest.fixture(scope="module")
def ran(tmp_path_factory) -> tuple[Path, dict[str, subprocess.CompletedProcess]]:
    """Every command of the README run once, in order, in one scratch folder: (the folder,
    each command's completed process)."""
    if not DATA.exists():
        pytest.skip(f"{DATA} is absent: the README's commands read the shared logs")
    folder, done = tmp_path_factory.mktemp("readme"), {}
    for command, skip in readme_commands():
        if skip:
            continue
        words = shlex.split(command.replace("../shared/data", str(DATA)))
        redirect = words.index(">") if ">" in words else None
        if redirect is not None:
            words, target = words[:redirect], folder / words[redirect + 1]
        assert words[0] in ("rotornav", "python"), command
        argv = [sys.executable, "-m", "rotornav.cli", *words[1:]] if words[0] == "rotornav" else [sys.executable, *words[1:]]
        done[command] = subprocess.run(argv, cwd=folder, capture_output=True, text=True, timeout=300)
        if redirect is not None and done[command].returncode == 0:
            target.write_text(done[command].stdout)
    return folder, done


def test_every_command_in_the_readme_runs(ran):
    folder, done = ran
    failures = [f"{c}: exit {p.returncode}\n{p.stderr[-2000:]}" for c, p in done.items() if p.returncode != 0]
    assert not failures, "\n\n".join(failures)
    assert len(done) >= 10
    # What the README's commands wrote is there: the bag of the flight, the settings file.
    assert (folder / "runs" / "maze2" / "flight_bag" / "metadata.yaml").exists()
    assert "laser:" in (folder / "my.yaml").read_text()


def test_the_main_job_prints_what_the_readme_shows(ran):
    shown = [line for line in fenced("text") if line.split(" ", 1)[0] in ("outcome", "flight", "SLAM", "time")]
    assert [line.split()[0] for line in shown] == ["outcome", "flight", "SLAM", "time"]
    done = ran[1]["rotornav fly"]  # the set-up command's main job
    assert done.returncode == 0, done.stderr
    printed = {line.split()[0]: line for line in done.stdout.splitlines() if line.strip()}
    # The flight and its SLAM are the same to the digit (one seed, one flight); the wall time is the machine's.
    for line in shown[:3]:
        assert printed[line.split()[0]] == line


def _anchors(text: str) -> set[str]:
    """The anchors GitHub gives a page's headings."""
    return {re.sub(r"[^\w\- ]", "", m.strip().lower()).replace(" ", "-") for m in re.findall(r"^#+ (.*)$", text, re.M)}


def test_every_link_of_the_readme_and_the_docs_leads_somewhere():
    pages = [README, *sorted((ROOT / "docs").glob("*.md"))]
    broken = []
    for page in pages:
        for link in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            if link.startswith(("http://", "https://")):
                continue
            path, _, anchor = link.partition("#")
            target = (page.parent / path) if path else page
            if not target.exists():
                broken.append(f"{page.name}: {link} (no such file)")
            elif anchor and target.suffix == ".md" and anchor not in _anchors(target.read_text()):
                broken.append(f"{page.name}: {link} (no such heading)")
    assert not broken, "\n".join(broken)
