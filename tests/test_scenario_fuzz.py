"""Fuzz: malformed mutations of the shipped scenarios end in exit status 2 and nothing else.

Each example takes one shipped scenario, applies one mutation at one key or list item, writes
the document back to YAML and runs it through ``cli.main(["run", ...])`` in-process: the code of
``python -m flightsim run``. A refused document must exit 2 with one line naming the file on
stderr and nothing written; a document that still loads is not flown and not counted.

Which mutations can still give a valid document is known by construction, and checked:

* ``rename`` (a key misspelt) and ``retype`` (a value of another YAML type) must always be
  refused: every mapping in the schema rejects unknown keys, and no value accepts two types
  except ``model`` (a name or a pair mapping, which the retype values never form).
* ``non_finite`` (NaN, ±inf, an integer beyond the float range) must always be refused.
* ``delete`` (an optional key or one of several list items) and ``out_of_range`` (a finite
  value that may fall inside its range, e.g. a weight of 1e9) may give a valid document.

The test asserts that at least 500 distinct refused documents were exercised.
"""

from __future__ import annotations

import copy
import io
import json
import math
import shutil
from collections import Counter
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flightsim import cli
from flightsim.resources import scenarios_dir
from flightsim.scenario.fields import read_yaml

SHIPPED = {p.stem: read_yaml(p) for p in sorted(scenarios_dir().glob("*.yaml"))}
MIN_REFUSED = 500
EXAMPLES = 660

#: Mutations that must always be refused (see the module docstring).
ALWAYS_INVALID = {"rename", "retype", "non_finite"}

Path_ = tuple[str | int, ...]


def _sites(node: Any, prefix: Path_ = ()) -> list[Path_]:
    """Every key and list item under ``node``, as paths of keys and indices."""
    if isinstance(node, dict):
        items: list[tuple[str | int, Any]] = list(node.items())
    elif isinstance(node, list):
        items = list(enumerate(node))
    else:
        return []
    out: list[Path_] = []
    for key, child in items:
        out.append((*prefix, key))
        out.extend(_sites(child, (*prefix, key)))
    return out


SITES = [(name, site) for name, doc in SHIPPED.items() for site in _sites(doc)]


def _get(doc: Any, path: Path_) -> Any:
    for key in path:
        doc = doc[key]
    return doc


@dataclass(frozen=True)
class Mutation:
    """One change to one shipped scenario."""

    scenario: str
    path: Path_
    kind: str
    value: Any = None

    def apply(self) -> Any:
        doc = copy.deepcopy(SHIPPED[self.scenario])
        parent, key = _get(doc, self.path[:-1]), self.path[-1]
        if self.kind == "delete":
            del parent[key]
        elif self.kind == "rename":
            parent[self.value] = parent.pop(key)
        else:
            parent[key] = self.value
        return doc


def _yaml_type(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int | float):
        return "number"
    return {str: "str", list: "list", dict: "dict"}.get(type(value), "null")


#: Values of each YAML type; a retype picks one whose type differs from the original's.
RETYPE_VALUES: dict[str, list[Any]] = {
    "bool": [True, False],
    "number": [0, 2.5, -3],
    "str": ["", "x", "1.0", "true"],
    "list": [[], [1.0], ["a", "b"]],
    "dict": [{}, {"a": 1}],
    "null": [None],
}
NON_FINITE = [math.nan, math.inf, -math.inf, 10**400]
OUT_OF_RANGE = [0, -1, -0.5, 1e-12, -1e9, 1e9, 1.5, 10**7]


def _renames(key: str) -> list[str]:
    """Misspellings of ``key`` that no schema mapping accepts."""
    names = [key + "x", "_" + key, key.upper() + "_", key[:-1] if len(key) > 1 else key + key]
    if "_" in key:
        names.append(key.replace("_", "-"))
    return names


@st.composite
def mutations(draw: st.DrawFn) -> Mutation:
    scenario, path = draw(st.sampled_from(SITES))
    original = _get(SHIPPED[scenario], path)
    kinds = ["delete", "retype"]
    if isinstance(path[-1], str):
        kinds.append("rename")
    if _yaml_type(original) == "number":
        kinds += ["non_finite", "out_of_range"]
    elif isinstance(original, str):
        kinds.append("out_of_range")  # a name that does not exist
    kind = draw(st.sampled_from(kinds))
    value: Any = None
    if kind == "rename":
        value = draw(st.sampled_from(_renames(str(path[-1]))))
    elif kind == "retype":
        others = [v for t, vs in RETYPE_VALUES.items() if t != _yaml_type(original) for v in vs]
        value = draw(st.sampled_from(others))
    elif kind == "non_finite":
        value = draw(st.sampled_from(NON_FINITE))
    elif kind == "out_of_range":
        value = draw(st.sampled_from(OUT_OF_RANGE if _yaml_type(original) == "number"
                                     else [original + "_unknown", original.upper() + "?"]))
    return Mutation(scenario, path, kind, value)


def test_mutated_scenarios_exit_2_and_nothing_else(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    from flightsim import api

    accepted: list[str] = []  # a valid document reaches run_scenario, which here flies nothing
    monkeypatch.setattr(api, "run_scenario", lambda scenario, folder, plots, jobs=1, **_:
                        accepted.append(scenario.name) or [])
    refused: set[str] = set()
    still_valid: Counter[str] = Counter()
    path = tmp_path / "fuzz.yaml"
    out_dir = tmp_path / "runs"

    @settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(mutations())
    def check(m: Mutation) -> None:
        doc = m.apply()
        path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
        err, out = io.StringIO(), io.StringIO()
        n_accepted = len(accepted)
        with redirect_stderr(err), redirect_stdout(out):
            status = cli.main(["run", str(path), "--out", str(out_dir), "--no-plots"])
        if len(accepted) > n_accepted:
            assert m.kind not in ALWAYS_INVALID, f"{m} was accepted"
            assert status == 0
            still_valid[m.kind] += 1
            shutil.rmtree(out_dir)
            return
        lines = err.getvalue().splitlines()
        assert status == 2, (m, err.getvalue())
        assert len(lines) == 1 and lines[0].startswith(f"error: {path}: "), (m, lines)
        assert out.getvalue() == "" and not out_dir.exists(), m
        refused.add(json.dumps(doc, sort_keys=True, default=repr))

    check()
    assert len(refused) >= MIN_REFUSED, (len(refused), dict(still_valid))
    print(f"{len(refused)} distinct refused documents; still valid by kind: {dict(still_valid)}")
