"""One registry per kind of scenario component, filled by the modules of its package.

A kind (a controller type, an estimator, a fault type, a guidance law, a sensor model) is one
module in its package — ``flightsim/scenario/controllers/``, ``estimators/``, ``faults/``,
``guidance/``, ``sensors/`` — that defines its spec (a frozen dataclass), how to parse it from
YAML and dump it back, how to build its object, and registers itself::

    CONTROLLERS.register(Kind(name="empc", spec=EMPCLoopSpec, parse=parse, dump=dump,
                              build=build))

Every module of those packages is imported the first time a registry is used, so a new kind is
one new file (``docs/extending.md``).
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Kind:
    """One registered kind of a component.

    Attributes
    ----------
    name
        The name the YAML uses (``type: empc``, ``type: observer_bank``, …).
    spec
        Its spec dataclass (what the loader returns for it).
    parse
        Reads the YAML block into the spec; its arguments depend on the component (see the
        package's ``__init__``).
    dump
        Returns the spec as the YAML block (every default filled in).
    build
        Makes the component's object from the spec (arguments per component).
    traits
        Component-specific facts (e.g. a controller type's ``reports_qp``).
    """

    name: str
    spec: type
    parse: Callable[..., Any]
    dump: Callable[[Any], dict[str, Any]]
    build: Callable[..., Any]
    traits: dict[str, Any] = field(default_factory=dict)


class Registry:
    """The kinds of one component, by name.

    Parameters
    ----------
    what
        What a kind is called in messages (``"controller type"``).
    package
        The package whose modules register the kinds.
    """

    def __init__(self, what: str, package: str) -> None:
        self.what = what
        self.package = package
        self._kinds: dict[str, Kind] = {}
        self._loaded = False

    def register(self, kind: Kind) -> Kind:
        """Add ``kind``; a second kind of the same name is refused (ValueError)."""
        if kind.name in self._kinds and self._kinds[kind.name] is not kind:
            raise ValueError(f"{self.what} {kind.name!r} is registered twice")
        self._kinds[kind.name] = kind
        return kind

    def _load(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        pkg = importlib.import_module(self.package)
        for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
            if not info.name.startswith("_"):
                importlib.import_module(f"{self.package}.{info.name}")

    def names(self) -> tuple[str, ...]:
        """Return the registered names, sorted."""
        self._load()
        return tuple(sorted(self._kinds))

    def __contains__(self, name: object) -> bool:
        self._load()
        return name in self._kinds

    def __getitem__(self, name: str) -> Kind:
        """Return the kind called ``name`` (KeyError listing the kinds)."""
        self._load()
        try:
            return self._kinds[name]
        except KeyError:
            raise KeyError(f"no {self.what} {name!r}; registered: "
                           f"{', '.join(self.names())}") from None

    def of(self, spec: object) -> Kind:
        """Return the kind whose spec class ``spec`` is an instance of."""
        self._load()
        for kind in self._kinds.values():
            if type(spec) is kind.spec:
                return kind
        raise KeyError(f"no {self.what} has the spec type {type(spec).__name__}")


CONTROLLERS = Registry("controller type", "flightsim.scenario.controllers")
ESTIMATORS = Registry("estimator type", "flightsim.scenario.estimators")
FAULTS = Registry("fault type", "flightsim.scenario.faults")
GUIDANCE = Registry("guidance law", "flightsim.scenario.guidance")
SENSORS = Registry("sensor model", "flightsim.scenario.sensors")
