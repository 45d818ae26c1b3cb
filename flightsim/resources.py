"""Where the shipped data are: the aircraft folders, the scenarios, and the user cache.

The top-level ``aircraft/`` and ``scenarios/`` folders are installed as the data packages
``flightsim._aircraft`` and ``flightsim._scenarios`` (pyproject.toml maps them), so
``importlib.resources`` finds them in a wheel and in an editable checkout alike.
``FLIGHTSIM_ROOT`` points both at another folder holding ``aircraft/`` and ``scenarios/``;
``FLIGHTSIM_CACHE`` overrides the cache folder (default ``$XDG_CACHE_HOME/flightsim``, i.e.
``~/.cache/flightsim``).
"""

from __future__ import annotations

import os
from importlib.resources import files
from pathlib import Path

from flightsim.errors import FlightsimError


def _package_dir(package: str) -> Path:
    """Return the folder of an installed data package as a real path."""
    found = files(package)
    if not isinstance(found, Path):  # a zipped install: the data are not files on disk
        raise FlightsimError(f"flightsim's data package {package} is not a folder on disk "
                             f"({found}); install flightsim unzipped")
    return found


def project_root() -> Path:
    """Return the folder holding the ``flightsim`` package (the source tree when editable)."""
    return Path(__file__).resolve().parent.parent


def aircraft_dir() -> Path:
    """Return the folder of aircraft folders (``aircraft/``)."""
    env = os.environ.get("FLIGHTSIM_ROOT")
    return Path(env).resolve() / "aircraft" if env else _package_dir("flightsim._aircraft")


def scenarios_dir() -> Path:
    """Return the folder of the shipped scenarios (``scenarios/``)."""
    env = os.environ.get("FLIGHTSIM_ROOT")
    return Path(env).resolve() / "scenarios" if env else _package_dir("flightsim._scenarios")


def shipped_scenarios() -> list[Path]:
    """Return the shipped scenario files, sorted by name."""
    return sorted(scenarios_dir().glob("*.yaml"))


def scenario_file(text: str | Path) -> Path:
    """Return a scenario file: a path, or the name of a shipped scenario (``helix_faults``).

    An existing file always wins; a bare name (no folder, no suffix) that is not a file names a
    shipped scenario (``flightsim scenarios`` lists them). Anything else is returned as given.
    """
    path = Path(text)
    if path.exists() or path.parent != Path(".") or path.suffix:
        return path
    for shipped in shipped_scenarios():
        if shipped.stem == path.name:
            return shipped
    return path


def cache_dir() -> Path:
    """Return (and create) the cache folder for composed models, outside the source tree."""
    env = os.environ.get("FLIGHTSIM_CACHE")
    base = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    path = base if env else base / "flightsim"
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:  # mkdir's word for "a file is in the way"
        raise FlightsimError(f"{path}: the cache folder (FLIGHTSIM_CACHE or the user cache) "
                             "is a file, not a folder") from None
    except OSError as exc:
        raise FlightsimError(f"{path}: cannot create the cache folder: "
                             f"{exc.strerror or exc}") from None
    return path
