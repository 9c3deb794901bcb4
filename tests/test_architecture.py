"""The floor plan: every module imports only its own layer and the layers below it, with no cycle.

Imports are read from the source (module level and inside functions alike: a lazy import that hides a
cycle is still a cycle), so the test needs nothing installed beyond the package itself.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "eostool"

#: Layers, lowest first. A module belongs to the first prefix that matches its name.
LAYERS: list[tuple[str, ...]] = [
    ("eostool._version", "eostool.errors", "eostool.model", "eostool.materials", "eostool.userdirs"),
    ("eostool.eos", "eostool.files", "eostool.input_log"),
    ("eostool.formats",),
    ("eostool.fetch",),
    ("eostool.convert.lanl", "eostool.convert.tabulate"),
    ("eostool.resolve",),
    ("eostool.api", "eostool.query", "eostool.convert"),
    ("eostool.validate", "eostool.plot", "eostool.shock", "eostool.snapshot", "eostool.bulk"),
    ("eostool",),  # the package itself: the public API
    ("eostool.cli", "eostool.__main__"),
]


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(name: str) -> int:
    best, rank = -1, None
    for i, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (name == prefix or name.startswith(prefix + ".")) and len(prefix) > best:
                best, rank = len(prefix), i
    assert rank is not None, f"{name} is in no layer: add it to LAYERS"
    return rank


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports_of(path: Path, known: set[str]) -> set[str]:
    """The eostool modules a file imports; ``from eostool import x`` names the submodule x when
    there is one, else the package."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "eostool")
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] != "eostool":
                continue
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in known else node.module)
    return found


GRAPH = {name: imports_of(path, set(modules())) - {name} for name, path in modules().items()}


@pytest.mark.parametrize("name", sorted(GRAPH))
def test_a_module_imports_no_layer_above_its_own(name):
    upward = sorted(dep for dep in GRAPH[name] if layer_of(dep) > layer_of(name))
    assert not upward, f"{name} (layer {layer_of(name)}) imports {upward} from a layer above"


def test_the_core_imports_numpy_only():
    for name, path in modules().items():
        if not name.startswith("eostool.eos"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import | ast.ImportFrom):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                for imported in names:
                    top = imported.split(".")[0]
                    assert top not in {"click", "h5py", "matplotlib", "pooch"}, f"{name} imports {imported}"


def test_the_library_never_imports_click_or_pyplot():
    for name, path in modules().items():
        if name.startswith("eostool.cli") or name == "eostool.__main__":
            continue
        text = path.read_text(encoding="utf-8")
        assert "import click" not in text, f"{name} imports click"
        assert "matplotlib.pyplot" not in text, f"{name} uses pyplot's global state"


def test_there_is_no_import_cycle():
    state: dict[str, int] = {}  # 1 visiting, 2 done
    stack: list[str] = []

    def visit(name: str) -> None:
        state[name] = 1
        stack.append(name)
        for dep in sorted(GRAPH.get(name, ())):
            if state.get(dep) == 1:
                cycle = [*stack[stack.index(dep) :], dep]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if dep in GRAPH and state.get(dep) is None:
                visit(dep)
        stack.pop()
        state[name] = 2

    for name in sorted(GRAPH):
        if state.get(name) is None:
            visit(name)


def test_the_cycle_check_finds_a_cycle(monkeypatch):
    monkeypatch.setitem(GRAPH, "eostool.errors", {"eostool.model"})
    monkeypatch.setitem(GRAPH, "eostool.model", {"eostool.errors"})
    with pytest.raises(pytest.fail.Exception, match="import cycle"):
        test_there_is_no_import_cycle()
