"""The floors of the library, read from the table of docs/design.md ("The floors of the
library"): every module of src/flockpipe is placed on one floor, none imports a module on a
higher floor (imports inside functions included), and no modules import each other in a circle.

A module is placed by naming it in backticks in the table's modules column (``models/base`` for
src/flockpipe/models/base.py); a package's ``__init__`` is placed by its modules, and may import
nothing of flockpipe."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "flockpipe"
DESIGN = ROOT / "docs" / "design.md"
SECTION = "## The floors of the library"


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


def floors(text: str) -> dict[str, int]:
    """Module -> floor from the floors table of the design notes: rows ``| N. title | `a`, `b`
    | ... |``, each backticked name of the second column a module of floor N."""
    section = text.split(SECTION, 1)[1].split("\n## ", 1)[0]
    placed: dict[str, int] = {}
    for line in section.splitlines():
        row = re.match(r"\|\s*(\d+)\.[^|]*\|([^|]*)\|", line)
        if row is None:
            continue
        for name in re.findall(r"`([^`]+)`", row.group(2)):
            module = "flockpipe." + name.replace("/", ".")
            if module in placed:
                raise ValueError(f"{name} is placed twice (floors {placed[module]}, {row[1]})")
            placed[module] = int(row.group(1))
    return placed


FLOORS = floors(DESIGN.read_text())
MODULES = sorted(p for p in PACKAGE.rglob("*.py") if p.name != "__init__.py")


def upward(name: str, imported: set[str], placed: dict[str, int]) -> dict[str, int]:
    """The modules of ``imported`` on a higher floor than module ``name``'s, with their floors."""
    own = placed[name]
    return {m: placed[m] for m in imported if placed.get(m, own) > own}


def test_the_table_is_read():
    assert FLOORS["flockpipe.rng"] == 1 and FLOORS["flockpipe.models.base"] == 4
    assert len(set(FLOORS.values())) >= 5


@pytest.mark.parametrize("path", MODULES, ids=lambda p: module_name(p))
def test_every_module_is_placed_and_imports_nothing_above_it(path):
    name = module_name(path)
    assert name in FLOORS, f"{name} is on no floor of the table in {DESIGN.name} ({SECTION})"
    up = upward(name, imports(path), FLOORS)
    assert not up, f"{name} (floor {FLOORS[name]}) imports from higher floors: {up}"


def test_the_table_names_no_module_that_is_gone():
    assert set(FLOORS) <= {module_name(p) for p in MODULES}


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("__init__.py")), ids=str)
def test_package_inits_import_nothing_of_the_library(path):
    assert not imports(path), f"{module_name(path)} imports {sorted(imports(path))}"


def test_an_upward_import_inside_a_function_is_caught(tmp_path):
    """The walker sees an import inside a function, and a module of floor 3 that imports one
    of floor 4 there is refused."""
    src = tmp_path / "probe.py"
    src.write_text("import flockpipe.io\ndef f():\n    from flockpipe.models.base import Result\n")
    found = imports(src)
    assert found == {"flockpipe.io", "flockpipe.models.base"}
    placed = {**FLOORS, "flockpipe.probe": FLOORS["flockpipe.io"]}
    assert upward("flockpipe.probe", found, placed) == {"flockpipe.models.base": 4}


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
