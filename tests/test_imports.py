"""Architecture rules, read from the source: the layers' imports, no circles, one jsbsim importer.

Every static import counts (also those inside functions), except the ones under
``if TYPE_CHECKING:``, which never run. Each rule has a negative case on a small synthetic tree,
so a checker that sees nothing fails.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("flightsim", "controllers", "guidance")

#: What the closed loop may not import: the schema, the command line and API layers, result
#: writers, plotting.
SIM_FORBIDDEN = ("flightsim.scenario", "flightsim.cli", "flightsim.api", "flightsim.runner",
                 "flightsim.onerun", "flightsim.output", "flightsim.parallel",
                 "flightsim.results", "flightsim.plots")
#: What the plants may not import: the schema and the loop.
PLANTS_FORBIDDEN = ("flightsim.scenario", "flightsim.sim")


def _module_name(root: Path, path: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def modules(root: Path, packages: Iterable[str] = PACKAGES) -> dict[str, Path]:
    """Return every module of the packages under ``root``: dotted name -> file."""
    out = {}
    for pkg in packages:
        for path in sorted((root / pkg).rglob("*.py")):
            out[_module_name(root, path)] = path
    return out


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """Return the ids of the import nodes inside ``if TYPE_CHECKING:`` blocks."""
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) \
                and node.test.id == "TYPE_CHECKING":
            for inner in node.body:
                skip.update(id(n) for n in ast.walk(inner))
    return skip


def imports(path: Path, name: str, known: set[str]) -> set[str]:
    """Return the modules ``path`` (module ``name``) imports: project modules, or top names."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _type_checking_nodes(tree)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in known else base)
    return found


def graph(root: Path, packages: Iterable[str] = PACKAGES) -> dict[str, set[str]]:
    """Return module -> the project modules it imports."""
    mods = modules(root, packages)
    known = set(mods)
    return {name: {m for m in imports(path, name, known) if m in known and m != name}
            for name, path in mods.items()}


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Return the import circles: strongly connected groups of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's algorithm
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                found.append(sorted(group))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def offenders(edges: dict[str, set[str]], layer: str, forbidden: Iterable[str]
              ) -> dict[str, list[str]]:
    """Return the modules of ``layer`` that import a forbidden module (or its submodules)."""
    bad = tuple(forbidden)

    def banned(target: str) -> bool:
        return any(target == f or target.startswith(f + ".") for f in bad)

    out = {}
    for name, targets in edges.items():
        if name == layer or name.startswith(layer + "."):
            hits = sorted(t for t in targets if banned(t))
            if hits:
                out[name] = hits
    return out


def importers_of(root: Path, top: str) -> list[str]:
    """Return the files that import the top-level package ``top``."""
    mods = modules(root)
    known = set(mods)
    return sorted(path.relative_to(root).as_posix() for name, path in mods.items()
                  if any(m.split(".")[0] == top for m in imports(path, name, known)))


# --- the rules on the project -----------------------------------------------------------------


def test_sim_imports_no_schema_cli_writer_or_plots() -> None:
    assert offenders(graph(ROOT), "flightsim.sim", SIM_FORBIDDEN) == {}


def test_plants_import_neither_the_schema_nor_the_loop() -> None:
    assert offenders(graph(ROOT), "flightsim.plants", PLANTS_FORBIDDEN) == {}


def test_no_import_circles() -> None:
    assert cycles(graph(ROOT)) == []


def test_exactly_one_module_imports_jsbsim() -> None:
    assert importers_of(ROOT, "jsbsim") == ["flightsim/plants/jsbsim.py"]


@pytest.mark.parametrize("package", ["controllers", "guidance"])
def test_lower_packages_import_neither_flightsim_nor_jsbsim(package: str) -> None:
    mods = modules(ROOT, (package,))
    assert mods, f"{package}/ has no modules"
    bad = {name: sorted(m for m in imports(path, name, set(mods))
                        if m.split(".")[0] in ("flightsim", "jsbsim"))
           for name, path in mods.items()}
    assert {k: v for k, v in bad.items() if v} == {}


def test_the_graph_sees_the_project() -> None:
    # The rules above pass vacuously on an empty graph: the graph has the layers and edges.
    edges = graph(ROOT)
    assert {"flightsim.sim.loop", "flightsim.plants.jsbsim", "flightsim.scenario.build"} <= set(
        edges)
    assert "flightsim.sim.loop" in edges["flightsim.scenario.build"] or any(
        t.startswith("flightsim.sim") for t in edges["flightsim.scenario.build"])
    assert "flightsim.plants.base" in edges["flightsim.sim.loop"]


# --- negative cases: each checker fails on a tree that breaks its rule ------------------------


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        path = tmp_path / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path


def test_a_circle_is_found(tmp_path: Path) -> None:
    root = _tree(tmp_path, {
        "flightsim/__init__.py": "",
        "flightsim/a.py": "from flightsim.b import x\n",
        "flightsim/b.py": "def f():\n    from flightsim import a  # inside a function: counts\n",
        "flightsim/c.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                          "    from flightsim import a\n",
    })
    edges = graph(root, ("flightsim",))
    assert cycles(edges) == [["flightsim.a", "flightsim.b"]]
    assert "flightsim.a" not in edges["flightsim.c"]  # TYPE_CHECKING imports never run


def test_a_forbidden_layer_import_is_found(tmp_path: Path) -> None:
    root = _tree(tmp_path, {
        "flightsim/__init__.py": "",
        "flightsim/sim/__init__.py": "",
        "flightsim/sim/bad.py": "from flightsim.scenario.schema import Scenario\n",
        "flightsim/plants/__init__.py": "",
        "flightsim/plants/bad.py": "from ..sim import loop\n",
        "flightsim/sim/loop.py": "",
        "flightsim/scenario/__init__.py": "",
        "flightsim/scenario/schema.py": "",
    })
    edges = graph(root, ("flightsim",))
    assert offenders(edges, "flightsim.sim", SIM_FORBIDDEN) == {
        "flightsim.sim.bad": ["flightsim.scenario.schema"]}
    assert offenders(edges, "flightsim.plants", PLANTS_FORBIDDEN) == {
        "flightsim.plants.bad": ["flightsim.sim.loop"]}


def test_a_second_jsbsim_importer_is_found(tmp_path: Path) -> None:
    root = _tree(tmp_path, {
        "flightsim/__init__.py": "",
        "flightsim/x.py": "import numpy\nfrom jsbsim import FGFDMExec\n",
        "flightsim/y.py": "def f():\n    import jsbsim\n",
        "controllers/__init__.py": "",
        "guidance/__init__.py": "",
    })
    assert importers_of(root, "jsbsim") == ["flightsim/x.py", "flightsim/y.py"]
