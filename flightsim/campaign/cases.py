"""A campaign's cases: each a complete scenario, validated, identified by a content hash.

Each case starts from the base document, takes the ``set:`` overrides, then its value of every
axis (in file order), and is validated by the normal scenario loader, so an error names the key
path; :func:`resolve_cases` adds the case's number and parameters to the message. The case's
identity is the hash of its *resolved* scenario (every default filled in), so two cases that
fly the same scenario share it, and a campaign re-run finds the rows it already has.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import warnings
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from flightsim.campaign.keys import set_key, unshared
from flightsim.campaign.spec import Campaign, Mode
from flightsim.errors import ScenarioError
from flightsim.scenario import Scenario
from flightsim.scenario.document import parse_scenario
from flightsim.scenario.fields import KeyPath

#: Hex digits of the SHA-256 kept as the case id (64 bits: no collision in 10⁵ cases).
HASH_DIGITS = 16


@dataclass(frozen=True)
class Case:
    """One case of a campaign: its parameters and its validated scenario.

    Attributes
    ----------
    index
        Its position in the campaign (0-based, the axes' order).
    params
        Axis key → the table's entry (the value, or its label).
    scenario
        The validated scenario it flies.
    case_id
        Content hash of the resolved scenario.
    """

    index: int
    params: dict[str, Any]
    scenario: Scenario
    case_id: str

    def describe(self) -> str:
        """Return ``"case 3 (faults[0].loe=-0.5, faults[0].t_s=20)"``."""
        return describe(self.index, self.params)


def describe(index: int, params: dict[str, Any]) -> str:
    """Return a case's number and parameters as one line."""
    inner = ", ".join(f"{k}={v!r}" if isinstance(v, str) else f"{k}={v:g}"
                      if isinstance(v, float) else f"{k}={v}" for k, v in params.items())
    return f"case {index}" + (f" ({inner})" if inner else "")


def case_points(campaign: Campaign) -> Iterator[tuple[list[Any], list[Any]]]:
    """Yield each case's axis values and labels, in campaign order."""
    axes = campaign.axes
    if not axes:
        yield [], []
        return
    if campaign.mode is Mode.ZIP:
        picks: Any = zip(*(range(len(a.values)) for a in axes), strict=True)
    else:
        picks = itertools.product(*(range(len(a.values)) for a in axes))
    for pick in picks:
        yield ([a.values[i] for a, i in zip(axes, pick, strict=True)],
               [a.labels[i] for a, i in zip(axes, pick, strict=True)])


def case_document(campaign: Campaign, values: list[Any]) -> dict[str, Any]:
    """Return the scenario document of one case: base, overrides, then its axis values."""
    doc: dict[str, Any] = unshared(dict(campaign.base))
    for key, value in campaign.overrides:
        set_key(doc, key, value)
    for axis, value in zip(campaign.axes, values, strict=True):
        set_key(doc, axis.key, value)
    return doc


def drop_late_faults(doc: dict[str, Any]) -> list[tuple[int, float]]:
    """Remove the faults that strike at or after the case's end; return (index, t_s) of each.

    A scenario file with such a fault is refused (a fault that never strikes is a mistake
    there); in a campaign it is what a shortened flight or a swept fault time means: this case
    flies without it. The caller reports them.
    """
    faults, duration = doc.get("faults"), doc.get("duration_s")
    if not isinstance(faults, list) or isinstance(duration, bool) or not isinstance(
            duration, int | float):
        return []
    late = [(i, float(f["t_s"])) for i, f in enumerate(faults)
            if isinstance(f, dict) and isinstance(f.get("t_s"), int | float)
            and not isinstance(f.get("t_s"), bool) and f["t_s"] >= duration]
    doc["faults"] = [f for i, f in enumerate(faults) if i not in {j for j, _ in late}]
    return late


def case_id(scenario: Scenario) -> str:
    """Return the content hash of a scenario's resolved form (its YAML keys, defaults filled)."""
    text = json.dumps(scenario.to_dict(), sort_keys=True, separators=(",", ":"),
                      default=_plain)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:HASH_DIGITS]


def _plain(value: Any) -> Any:
    item = getattr(value, "item", None)  # a numpy scalar
    if callable(item):
        return item()
    if isinstance(value, tuple | set | frozenset):
        return list(value)
    return str(value)


def resolve_cases(campaign: Campaign) -> list[Case]:
    """Build and validate every case before anything flies.

    Raises
    ------
    ScenarioError
        For the first case that is not a valid scenario: the loader's message (file, key path,
        what was expected) prefixed with the case's number and parameters.
    """
    cases = []
    at = KeyPath(campaign.base_label)
    late: Counter[tuple[int, float, float]] = Counter()
    for index, (values, labels) in enumerate(case_points(campaign)):
        params = {a.key: label for a, label in zip(campaign.axes, labels, strict=True)}
        try:
            doc = case_document(campaign, values)
            for i, t_s in drop_late_faults(doc):
                late[(i, t_s, float(doc["duration_s"]))] += 1
            scenario = parse_scenario(doc, at, source=campaign.base_source)
        except ScenarioError as exc:
            where = campaign.source or "campaign"
            raise ScenarioError(f"{where}: {describe(index, params)}: {exc}") from None
        cases.append(Case(index=index, params=params, scenario=scenario,
                          case_id=case_id(scenario)))
    for (i, t_s, duration), n in sorted(late.items()):
        warnings.warn(f"faults[{i}] (t_s {t_s:g} s) strikes at or after the {duration:g} s flight "
                      f"in {n} of {len(cases)} cases: they fly without it", stacklevel=2)
    return cases
