"""The floors of the library: low-level modules never import the models, the calibrations or
the analysis above them, and no two modules import each other at import time."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "flockpipe"

# Modules every other builds on: numbers, tables, files, the scenario, the model records.
FLOOR = [
    "rng", "trig", "indexing", "geometry", "kinematics", "control", "sensing", "neighbours",
    "metrics", "io", "provenance", "scenario", "registry", "jobs",
]  # fmt: skip
ABOVE = tuple(
    f"flockpipe.{m}"
    for m in ("models", "calibration", "stats", "summary", "plots", "cli", "speedups", "gain_sweep")
)


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path, top_level_only: bool) -> set[str]:
    """flockpipe modules imported by ``path``: everywhere, or at import time only (module body,
    not inside functions nor under ``if TYPE_CHECKING``)."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else ast.walk(tree)
    found = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            found |= {f"{node.module}.{a.name}" for a in node.names}
    known = {module_name(p) for p in PACKAGE.rglob("*.py")}
    return {n for n in found if n in known and n != "flockpipe"}


@pytest.mark.parametrize("name", FLOOR)
def test_floor_modules_import_nothing_above_them(name):
    path = PACKAGE / f"{name}.py"
    upward = {m for m in imports(path, top_level_only=False) if m.startswith(ABOVE)}
    assert not upward, f"flockpipe.{name} imports {sorted(upward)}"


def test_no_import_circle_at_import_time():
    graph = {module_name(p): imports(p, True) for p in PACKAGE.rglob("*.py")}
    state: dict[str, int] = {}  # 1 on the current path, 2 done

    def visit(node, path):
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                pytest.fail("import circle: " + " -> ".join([*path, node, nxt]))
            if nxt not in state:
                visit(nxt, [*path, node])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])


def test_the_walker_sees_imports_inside_functions_only_when_asked(tmp_path):
    """The floor test relies on imports inside functions being found; the circle test on
    their being left out."""
    src = tmp_path / "probe.py"
    src.write_text(
        "import flockpipe.io\n\ndef f():\n    from flockpipe.models.base import Result\n"
    )
    assert imports(src, top_level_only=False) == {"flockpipe.io", "flockpipe.models.base"}
    assert imports(src, top_level_only=True) == {"flockpipe.io"}
