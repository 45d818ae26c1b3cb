"""What a wheel and a citation need: every package listed, one version, the licence, the thesis."""

from __future__ import annotations

import tomllib
from pathlib import Path

import yaml

import flightsim

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def _package_folders() -> set[str]:
    """Dotted names of every folder with an ``__init__.py`` under the installed top levels."""
    found = set()
    for top in ("flightsim", "controllers", "guidance"):
        for init in (ROOT / top).rglob("__init__.py"):
            found.add(".".join(init.parent.relative_to(ROOT).parts))
    return found


def test_every_package_folder_is_listed_for_the_wheel() -> None:
    # setuptools is given an explicit list: a new folder left out of it imports in an editable
    # install and is missing from a wheel
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    assert _package_folders() - listed == set()
    # the rest are the data folders mapped in from the top level (aircraft/, scenarios/)
    mapped = tuple(PYPROJECT["tool"]["setuptools"]["package-dir"])
    assert all(p.startswith(mapped) for p in listed - _package_folders())


def test_one_version_in_the_package_the_metadata_and_the_citation() -> None:
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert PYPROJECT["project"]["version"] == flightsim.__version__ == citation["version"]
    assert citation["license"] == PYPROJECT["project"]["license"]["text"] == "MIT"
    assert (ROOT / "LICENSE").read_text(encoding="utf-8").startswith("MIT License")


def test_the_thesis_is_cited_by_author_title_institution_and_year() -> None:
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    thesis = next(r for r in citation["references"] if r["type"] == "thesis")
    title = "Model Predictive Control with Fault Detection and Diagnosis for Multivariable Systems"
    assert thesis["title"] == title
    assert thesis["authors"][0]["family-names"] == "Deshpande"
    readme = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())  # unwrapped
    for part in ("Deshpande", title, thesis["institution"]["name"], str(thesis["year"])):
        assert part in readme, part
