"""Architecture rules: one jsbsim importer; controllers/ and guidance/ know nothing of flightsim."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("flightsim", "controllers", "guidance")


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def _modules(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


def test_exactly_one_module_imports_jsbsim():
    importers = [p.relative_to(ROOT).as_posix() for pkg in PACKAGES for p in _modules(pkg)
                 if "jsbsim" in _imports(p)]
    assert importers == ["flightsim/plants/jsbsim.py"]


@pytest.mark.parametrize("package", ["controllers", "guidance"])
def test_lower_packages_import_neither_flightsim_nor_jsbsim(package):
    modules = _modules(package)
    assert modules, f"{package}/ has no modules"
    offenders = {p.relative_to(ROOT).as_posix(): sorted(_imports(p) & {"flightsim", "jsbsim"})
                 for p in modules if _imports(p) & {"flightsim", "jsbsim"}}
    assert offenders == {}


def test_the_checker_sees_imports(tmp_path):
    # The rule above must be able to fail: a module importing jsbsim is detected.
    bad = tmp_path / "bad.py"
    bad.write_text("import numpy\nfrom jsbsim import FGFDMExec\nimport flightsim.plants.trim\n")
    assert {"jsbsim", "flightsim", "numpy"} <= _imports(bad)
