"""The house's layers: imports point one way, as DESIGN.md draws them.

Every ``import`` and ``from ... import`` of our own modules, at the top of a file or inside a
function, is read from the source (ast) and checked against the rules below; a wrong one
fails with the file, the line and the rule it breaks. No two modules may import each other,
however indirectly.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "rotornav"

BASE = {"geometry", "config", "files", "_core"}  # what every part may use
ONBOARD = ("sensors", "slam", "planning", "vehicle", "control")  # in this order: each may import those before it
ANY_ONBOARD = set(ONBOARD)

# What each top-level part may import of ours, beside BASE and itself.
ALLOWED: dict[str, set[str]] = {
    "geometry": set(), "config": set(), "files": set(),
    **{part: set(ONBOARD[: i + 1]) for i, part in enumerate(ONBOARD)},
    "io": {"sensors"},                                  # file formats: scans in, maps and tables out
    "world": {"sensors", "io"},                         # the truth: built from map files and logs
    "sim": ANY_ONBOARD | {"world"},                     # the outside world, above the onboard parts
    "recorder": ANY_ONBOARD | {"world"},
    "evaluation": ANY_ONBOARD | {"world"},
    "maneuvers": ANY_ONBOARD | {"sim"},
    "mission": ANY_ONBOARD | {"world", "sim", "evaluation", "recorder", "io", "viz"},
    "explore": ANY_ONBOARD | {"world", "evaluation", "io", "viz"},
    "replay": ANY_ONBOARD | {"world", "evaluation", "io"},
    "viz": ANY_ONBOARD | {"world", "io", "recorder", "evaluation"},
    "bench": ANY_ONBOARD | {"world", "sim", "evaluation", "io"},
    "campaign": ANY_ONBOARD | {"world", "sim", "evaluation", "recorder", "mission", "io", "viz", "maneuvers"},
    "cli": None,  # the command sits on top: it may import anything
    "": None,     # the package's own __init__, the public API
}


def _module_of(path: Path) -> str:
    """rotornav.x.y for a file of the package."""
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, module) of every import of ours in a file (relative imports resolved)."""
    here = _module_of(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names if a.name.split(".")[0] == "rotornav"]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[: len(package) - node.level + 1] + ([base] if base else []))
            if base.split(".")[0] != "rotornav":
                continue
            # "from rotornav import _core" or "from rotornav.slam import grid" name modules too.
            found += [(node.lineno, f"{base}.{a.name}" if (PACKAGE.parent / f"{base}.{a.name}".replace(".", "/")).with_suffix(".py").exists()
                       or f"{base}.{a.name}" == "rotornav._core" else base) for a in node.names]
    return found


def _part(module: str) -> str:
    """The top-level part of rotornav a module belongs to ('' for the package itself)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _files() -> list[Path]:
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) > 40, f"only {len(files)} files under {PACKAGE}"  # the walk found the package
    return files


def test_imports_point_one_way():
    wrong = []
    for path in _files():
        part = _part(_module_of(path))
        allowed = ALLOWED.get(part, "unlisted")
        assert allowed != "unlisted", f"{path.relative_to(PACKAGE)}: part {part!r} is not in DESIGN's layers (add it to ALLOWED)"
        if allowed is None:
            continue
        for line, module in _imports(path):
            target = _part(module)
            if target and target != part and target not in BASE and target not in allowed:
                wrong.append(f"{path.relative_to(PACKAGE)}:{line}: {part} imports {module} ({part} may import "
                             f"{', '.join(sorted(allowed | BASE)) or 'nothing of ours'})")
    assert not wrong, "\n".join(wrong)


def test_no_two_modules_import_each_other():
    graph: dict[str, set[str]] = defaultdict(set)
    for path in _files():
        me = _module_of(path)
        graph[me] |= {m for _, m in _imports(path) if m != me and m != "rotornav._core"}
    # A package's __init__ re-exports its modules: importing a module through it is no cycle.
    inits = {_module_of(p) for p in _files() if p.name == "__init__.py"}
    cycles, state = [], {}

    def visit(node: str, trail: list[str]) -> None:
        state[node] = "open"
        for nxt in sorted(graph.get(node, ())):
            if nxt in inits:
                continue
            if state.get(nxt) == "open":
                cycles.append(" -> ".join(trail[trail.index(nxt):] + [nxt]) if nxt in trail else f"{node} -> {nxt}")
            elif nxt not in state:
                visit(nxt, trail + [nxt])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert not cycles, "\n".join(cycles)


def test_the_rules_catch_a_wrong_import(tmp_path):
    """The checker itself: an onboard module that imports the simulator is caught."""
    bad = tmp_path / "rotornav" / "slam" / "bad.py"
    bad.parent.mkdir(parents=True)
    bad.write_text("from rotornav.sim.simulator import Simulator\n")
    global PACKAGE
    saved, PACKAGE = PACKAGE, tmp_path / "rotornav"
    try:
        (line, module), = _imports(bad)
        assert (line, _part(module)) == (1, "sim") and "sim" not in ALLOWED["slam"]
    finally:
        PACKAGE = saved
