"""Where the project's data folders are, found relative to the installed project.

The packages are installed in editable mode (``pip install -e .``), so the project root is the
folder that holds the ``flightsim`` package. ``FLIGHTSIM_ROOT`` overrides it, and
``FLIGHTSIM_CACHE`` overrides the cache folder (default ``~/.cache/flightsim``).
"""

from __future__ import annotations

import os
from pathlib import Path


def project_root() -> Path:
    """Return the project root (the folder holding ``aircraft/`` and ``scenarios/``)."""
    env = os.environ.get("FLIGHTSIM_ROOT")
    if env:
        return Path(env).resolve()
    return Path(__file__).resolve().parent.parent


def aircraft_dir() -> Path:
    """Return the project's ``aircraft/`` folder."""
    return project_root() / "aircraft"


def scenarios_dir() -> Path:
    """Return the project's ``scenarios/`` folder."""
    return project_root() / "scenarios"


def cache_dir() -> Path:
    """Return (and create) the cache folder for composed models, outside the source tree."""
    env = os.environ.get("FLIGHTSIM_CACHE")
    base = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    path = base if env else base / "flightsim"
    path.mkdir(parents=True, exist_ok=True)
    return path
