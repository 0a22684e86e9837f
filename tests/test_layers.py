"""The package's layers: data flows one way, with no import cycle between packages.

Read from the source (every ``import`` statement, at any depth), so that it
fails on the line that breaks a rule whichever module a run imports first.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "robtest"


def _module_name(path: Path) -> str:
    return ".".join(path.relative_to(SRC).with_suffix("").parts).removesuffix(".__init__")


def _imports(path: Path, module_level_only: bool) -> set[str]:
    """The robtest modules ``path`` imports (absolute names)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    nodes = tree.body if module_level_only else ast.walk(tree)
    out = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            out.add(target)
        elif isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
    return {t for t in out if t == "robtest" or t.startswith("robtest.")}


def _stage(module: str) -> str:
    """``robtest.geometry.segments`` -> ``geometry``; top-level modules are their own stage."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "robtest"


def _files(package: str) -> list[Path]:
    return sorted((PACKAGE / package).rglob("*.py"))


def test_shapes_import_nothing_of_robtest_but_errors_and_tolerances():
    allowed = {"robtest.errors", "robtest.tolerances"}
    for path in _files("shapes"):
        outside = {t for t in _imports(path, module_level_only=False)
                   if t not in allowed and not t.startswith("robtest.shapes")}
        assert not outside, f"{path.relative_to(SRC)} imports {sorted(outside)}"


def test_collisions_import_no_later_stage_and_not_the_scene():
    later = {"scene", "graph", "solve", "emit", "check", "plan", "cli", "bench", "demo", "io", "report",
             "campaign"}
    for path in _files("collide"):
        stages = {_stage(t) for t in _imports(path, module_level_only=False)} & later
        assert not stages, f"{path.relative_to(SRC)} imports {sorted(stages)}"


def test_geometry_imports_no_later_stage_and_not_the_scene():
    later = {"scene", "graph", "solve", "emit", "check", "plan", "cli", "bench", "demo", "io", "collide"}
    for path in _files("geometry"):
        stages = {_stage(t) for t in _imports(path, module_level_only=False)} & later
        assert not stages, f"{path.relative_to(SRC)} imports {sorted(stages)}"


def test_no_import_cycle_between_packages():
    edges: dict[str, set[str]] = {}
    for path in PACKAGE.rglob("*.py"):
        source = _stage(_module_name(path))
        for target in _imports(path, module_level_only=True):
            if _stage(target) not in (source, "robtest"):
                edges.setdefault(source, set()).add(_stage(target))
    # depth-first search for a back edge
    state: dict[str, int] = {}

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(edges.get(node, ())):
            assert state.get(nxt) != 1, "import cycle: " + " -> ".join(trail + [node, nxt])
            if nxt not in state:
                visit(nxt, trail + [node])
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node, [])
    assert "geometry" in edges.get("scene", set()) and "shapes" in edges["geometry"]


def test_importing_the_shapes_loads_only_the_leaf_modules():
    code = ("import sys, robtest.shapes; "
            "print(' '.join(sorted(m for m in sys.modules if m.startswith('robtest'))))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    loaded = done.stdout.split()
    assert {m for m in loaded if not m.startswith("robtest.shapes")} == {
        "robtest", "robtest.errors", "robtest.tolerances"}
