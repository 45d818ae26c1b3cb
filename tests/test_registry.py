"""Registries: every shipped kind is registered, a module in a kind package registers itself, and
a new controller type flies through the scenario, the build step and the loop untouched."""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import flightsim
from flightsim.resources import scenarios_dir
from flightsim.scenario import CONTROLLERS, ESTIMATORS, FAULTS, GUIDANCE, SENSORS, Kind
from flightsim.scenario.controllers._common import LoopSpec, parse_cvs
from flightsim.scenario.fields import mapping
from flightsim.scenario.registry import Registry


@pytest.mark.parametrize(("registry", "names"), [
    (CONTROLLERS, ("empc", "impc", "lqr")),
    (ESTIMATORS, ("observer_bank", "tskf")),
    (FAULTS, ("floating", "hard_over", "loe", "ramp", "stuck")),
    (GUIDANCE, ("algorithm2", "path_following")),
    (SENSORS, ("suite", "white")),
], ids=lambda x: getattr(x, "what", None) or "-")
def test_the_shipped_kinds_are_registered(registry: Registry, names: tuple[str, ...]) -> None:
    assert registry.names() == names
    for name in names:
        kind = registry[name]
        assert kind.name == name and dataclasses.is_dataclass(kind.spec)
    with pytest.raises(KeyError, match="no .* 'nope'; registered: "):
        registry["nope"]


def test_a_module_in_the_package_registers_itself(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    pkg = tmp_path / "kinds_pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "_helpers.py").write_text("raise RuntimeError('private modules are not imported')\n")
    (pkg / "mine.py").write_text(
        "from flightsim.scenario.registry import Kind\n"
        "from kinds_pkg_registry import REG\n"
        "REG.register(Kind(name='mine', spec=dict, parse=dict, dump=dict, build=dict))\n")
    registry = Registry("test kind", "kinds_pkg")
    module = type(sys)("kinds_pkg_registry")
    module.REG = registry  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "kinds_pkg_registry", module)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert registry.names() == ("mine",)  # discovered by being a file of the package
    with pytest.raises(ValueError, match="registered twice"):
        registry.register(Kind(name="mine", spec=list, parse=list, dump=list, build=list))


@dataclass(frozen=True, kw_only=True)
class HoldLoopSpec(LoopSpec):
    """A law that holds trim: zero deviation, whatever the state."""


class HoldLaw:
    def step(self, x_dev: np.ndarray, z_ref_dev: np.ndarray, u_prev_dev: np.ndarray
             ) -> tuple[np.ndarray, None]:
        return np.zeros_like(u_prev_dev), None

    def reset(self) -> None:
        pass


def test_a_new_controller_type_is_one_registration(monkeypatch: pytest.MonkeyPatch) -> None:
    # What a new controller module does (docs/extending.md): a spec, parse, dump, build and a
    # Kind. Nothing else in flightsim changes: the loader, resolver, build step and loop take it.
    def parse(value: Any, at: Any, loop: Any, info: Any) -> HoldLoopSpec:
        m = mapping(value, at, (), ("cvs",))
        return HoldLoopSpec(loop=loop, cvs=parse_cvs(m, at, loop, info))

    hold = Kind(name="hold", spec=HoldLoopSpec, parse=parse,
                dump=lambda spec: {"cvs": list(spec.cvs)},
                build=lambda model, spec, dt_s, limits=None: HoldLaw(),
                traits={"reports_qp": False})
    CONTROLLERS.names()  # load the shipped kinds first
    monkeypatch.setitem(CONTROLLERS._kinds, "hold", hold)
    doc = flightsim.load_scenario(scenarios_dir() / "lqr_linear_thesis.yaml").to_dict()
    doc.update(duration_s=2.0, controllers=[{"name": "hold", "type": "hold", "dt_s": 0.05,
                                             "loop": {}}], setpoints={})
    scenario = flightsim.Scenario.build(**doc)
    assert flightsim.Scenario.build(**scenario.to_dict()) == scenario  # dumps and reads back
    flight = flightsim.simulate(scenario)
    assert flight.success
    inputs = [c for c in flight.signals if c.startswith("u_")]
    trim = flight.history.data[0, [flight.signals.index(c) for c in inputs]]
    np.testing.assert_array_equal(flight.history.data[:, [flight.signals.index(c)
                                                          for c in inputs]],
                                  np.broadcast_to(trim, (flight.t_s.size, len(inputs))))
