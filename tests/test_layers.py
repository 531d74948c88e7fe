"""The floors of the library: low-level modules never import the models, the calibrations or
the analysis above them, the models import no calibration (they take numbers), and no modules
import each other in a circle (imports inside functions included)."""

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
    f"flockpipe.{m}" for m in ("models", "calibration", "analysis", "design", "cli", "gain_sweep")
)


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path) -> set[str]:
    """flockpipe modules imported anywhere in ``path`` (inside functions too)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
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
    upward = {m for m in imports(path) if m.startswith(ABOVE)}
    assert not upward, f"flockpipe.{name} imports {sorted(upward)}"


@pytest.mark.parametrize("path", sorted((PACKAGE / "models").glob("*.py")), ids=lambda p: p.stem)
def test_models_read_no_calibration_and_no_analysis(path):
    above = tuple(a for a in ABOVE if a != "flockpipe.models")
    upward = {m for m in imports(path) if m.startswith(above)}
    assert not upward, f"{module_name(path)} imports {sorted(upward)}"


def test_no_import_circle():
    graph = {module_name(p): imports(p) for p in PACKAGE.rglob("*.py")}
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


def test_the_walker_sees_imports_inside_functions(tmp_path):
    """The floor and model tests rely on imports inside functions being found."""
    src = tmp_path / "probe.py"
    src.write_text("import flockpipe.io\ndef f():\n    from flockpipe.models.base import Result\n")
    assert imports(src) == {"flockpipe.io", "flockpipe.models.base"}
