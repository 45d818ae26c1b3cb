"""Campaign files: a base scenario, overrides, and axes over scenario key paths.

::

    name: small_envelope
    base: ../helix_faults.yaml          # relative to this file; or the scenario inline
    set: {plants: [linear], duration_s: 60.0}
    axes:
      - {key: "faults[0].loe", values: [-0.2, -0.5, -0.8]}
      - {key: "faults[0].t_s", linspace: [20.0, 40.0, 3]}
    mode: cross                         # or zip
    keep: summary                       # or timeseries

An axis gives its values as ``values:`` (with optional ``labels:``, the table's entries when
the values are not scalars), ``linspace: [start, stop, count]``, ``range: [start, stop]``
(integers), or random draws ``uniform: [low, high]``, ``normal: [mean, std]`` or
``choice: [a, b, ...]`` with ``count:``, drawn from the campaign's ``seed``. docs/scenarios.md
("Campaigns") lists every key.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

from flightsim.campaign.keys import parse_key, unshared
from flightsim.scenario.fields import (
    KeyPath,
    choice,
    integer,
    mapping,
    number,
    read_yaml,
    safe_name,
    sequence,
    string,
)

_REQUIRED = ("name", "base")
_OPTIONAL = ("description", "set", "axes", "mode", "keep", "seed", "success", "plots",
             "retries", "flush_s")
_AXIS_KINDS = ("values", "linspace", "range", "uniform", "normal", "choice")
#: Most cases one campaign may hold (each is validated, and listed in memory, before flying).
MAX_CASES = 100_000


class Mode(Enum):
    """How axes combine: every combination (``cross``) or item by item (``zip``)."""

    CROSS = "cross"
    ZIP = "zip"


class Keep(Enum):
    """What a campaign keeps per run: the summary row, or the time history too."""

    SUMMARY = "summary"
    TIMESERIES = "timeseries"


@dataclass(frozen=True)
class Axis:
    """One axis: the scenario key it sets and its values.

    Attributes
    ----------
    key
        The scenario key path (``faults[0].loe``); also the table's column name.
    values
        The values set, in order.
    labels
        What the table's column holds for each value (the values themselves when scalar).
    """

    key: str
    values: tuple[Any, ...]
    labels: tuple[Any, ...]


@dataclass(frozen=True)
class Success:
    """When a run counts as a success in the envelope: completed and within these bounds.

    Attributes
    ----------
    path_rms_m
        Largest path error RMS after the capture, m (None: not checked).
    altitude_max_m
        Largest altitude error after the capture, m (None: not checked).
    """

    path_rms_m: float | None = 150.0
    altitude_max_m: float | None = 100.0


@dataclass(frozen=True)
class Campaign:
    """A validated campaign file (its cases are made by :mod:`flightsim.campaign.cases`).

    Attributes
    ----------
    name
        Campaign name: the output folder is ``<out>/<name>/``.
    base
        The base scenario document (a mapping of YAML keys), before overrides.
    base_label
        What error messages call the base (its file, or ``<campaign>: base``).
    base_source
        The base scenario file (None when inline).
    overrides
        ``set:`` key path → value, applied to every case before the axes.
    axes
        The axes, in file order (applied in that order).
    mode
        How the axes combine.
    keep
        Summary rows only, or also each run's time history.
    seed
        Seed of the random draws.
    success
        What counts as a success in the envelope plots and the ``success`` column.
    plots
        Pairs of axis keys (x, y) to draw envelopes over.
    retries
        How many times a case whose worker died is flown again before it is marked failed.
    flush_s
        Rows are written to disk at least this often, s (and every 50 cases): what a crash
        that no signal announces (SIGKILL, power) can lose. SIGINT and SIGTERM lose nothing.
    description
        Free text.
    source
        The campaign file (None for a mapping).
    """

    name: str
    base: Mapping[str, Any]
    base_label: str
    base_source: Path | None
    overrides: tuple[tuple[str, Any], ...]
    axes: tuple[Axis, ...]
    mode: Mode = Mode.CROSS
    keep: Keep = Keep.SUMMARY
    seed: int = 0
    success: Success = Success()
    plots: tuple[tuple[str, str], ...] = ()
    retries: int = 2
    flush_s: float = 30.0
    description: str = ""
    source: Path | None = None

    @property
    def case_count(self) -> int:
        """Number of cases the axes give."""
        if not self.axes:
            return 1
        sizes = [len(a.values) for a in self.axes]
        return math.prod(sizes) if self.mode is Mode.CROSS else sizes[0]


def load_campaign(source: str | Path | Mapping[str, Any], *, label: str = "<campaign>"
                  ) -> Campaign:
    """Read and validate a campaign file (or mapping); the cases are not validated here.

    A bare name (no folder, no suffix) that is not a file names a shipped campaign
    (``fault_envelope``: ``scenarios/campaigns/fault_envelope.yaml``).

    Raises
    ------
    ScenarioError
        One line naming the file, the key path and what was expected.
    """
    if isinstance(source, Mapping):
        return parse_campaign(dict(source), KeyPath(label), None)
    path = campaign_file(source)
    return parse_campaign(read_yaml(path), KeyPath(str(path)), path)


def campaign_file(text: str | Path) -> Path:
    """Return a campaign file: a path, or a shipped campaign's name."""
    from flightsim.resources import scenarios_dir

    path = Path(text)
    if path.exists() or path.parent != Path(".") or path.suffix:
        return path
    shipped = scenarios_dir() / "campaigns" / f"{path.name}.yaml"
    return shipped if shipped.exists() else path


def parse_campaign(doc: Any, at: KeyPath, source: Path | None) -> Campaign:
    """Validate a campaign document (see :func:`load_campaign`)."""
    m = mapping(doc, at, _REQUIRED, _OPTIONAL)
    name = safe_name(m["name"], at.key("name"))
    base, label, base_source = _base(m["base"], at.key("base"), source)
    overrides = _overrides(m.get("set", {}), at.key("set"))
    seed = integer(m.get("seed", 0), at.key("seed"), ge=0, lt=2**63)
    items = sequence(m.get("axes", []), at.key("axes"))
    axes = tuple(_axis(a, at.key("axes").index(i), seed, i) for i, a in enumerate(items))
    keys = [a.key for a in axes]
    for i, k in enumerate(keys):
        if k in keys[:i]:
            raise at.key("axes").index(i).key("key").error(f"{k!r} is already an axis")
    mode = choice(m.get("mode", "cross"), at.key("mode"), Mode)
    if mode is Mode.ZIP and len({len(a.values) for a in axes}) > 1:
        sizes = ", ".join(f"{a.key}: {len(a.values)}" for a in axes)
        raise at.key("mode").error(f"zip needs axes of one length, got {sizes}")
    campaign = Campaign(
        name=name, base=base, base_label=label, base_source=base_source, overrides=overrides,
        axes=axes, mode=mode, keep=choice(m.get("keep", "summary"), at.key("keep"), Keep),
        seed=seed, success=_success(m.get("success", {}), at.key("success")),
        plots=_plots(m.get("plots"), at.key("plots"), keys),
        retries=integer(m.get("retries", 2), at.key("retries"), ge=0, lt=100),
        flush_s=number(m.get("flush_s", 30.0), at.key("flush_s"), ge=0.0, le=86400.0,
                       unit="s"),
        description=string(m.get("description", ""), at.key("description")), source=source)
    if campaign.case_count > MAX_CASES:
        raise at.key("axes").error(f"{campaign.case_count} cases; at most {MAX_CASES}")
    return campaign


def _base(value: Any, at: KeyPath, source: Path | None
          ) -> tuple[dict[str, Any], str, Path | None]:
    """Return the base document, its label for messages, and its file."""
    if isinstance(value, dict):
        return unshared(value), f"{at.file}: base", None
    text = string(value, at)
    path = Path(text)
    if not path.is_absolute() and source is not None:
        path = source.parent / path
    if not path.exists():
        from flightsim.resources import scenario_file

        shipped = scenario_file(text)  # a shipped scenario's name, as on the command line
        if shipped.exists():
            path = shipped
        else:
            raise at.error(f"no scenario file {path}")
    doc = read_yaml(path)
    if not isinstance(doc, dict):
        raise at.error(f"{path} does not hold a scenario mapping")
    return unshared(doc), str(path), path


def _overrides(value: Any, at: KeyPath) -> tuple[tuple[str, Any], ...]:
    m = mapping(value, at, optional=list(value) if isinstance(value, dict) else ())
    for key in m:
        _key(key, at.key(key))
    return tuple((k, unshared(v)) for k, v in m.items())


def _key(text: Any, at: KeyPath) -> str:
    try:
        parse_key(text)
    except ValueError as exc:
        raise at.error(str(exc)) from None
    return str(text)


def _axis(value: Any, at: KeyPath, seed: int, index: int) -> Axis:
    """Validate one axis and compute its values (random draws from ``seed`` and its index)."""
    m = mapping(value, at, ("key",), (*_AXIS_KINDS, "count", "labels"))
    key = _key(m["key"], at.key("key"))
    kinds = [k for k in _AXIS_KINDS if k in m]
    if len(kinds) != 1:
        raise at.error(f"give exactly one of {', '.join(_AXIS_KINDS)}; got "
                       f"{', '.join(kinds) or 'none'}")
    kind = kinds[0]
    random = kind in ("uniform", "normal", "choice")
    if random != ("count" in m):
        raise at.key("count").error("required with uniform, normal and choice" if random
                                    else f"only with uniform, normal and choice, not {kind}")
    rng = np.random.default_rng([seed, index])
    where = at.key(kind)
    values: list[Any]
    if kind == "values":
        values = sequence(m[kind], where, min_len=1)
    elif kind == "linspace":
        start, stop, count = _triple(m[kind], where)
        # rounded to 12 decimals: -0.30000000000000004 would be a poor column entry
        values = [float(np.round(v, 12)) for v in np.linspace(start, stop, count)]
    elif kind == "range":
        bounds = sequence(m[kind], where, min_len=2)
        if len(bounds) != 2:
            raise where.error(f"expected [start, stop], got {len(bounds)} items")
        lo, hi = (integer(b, where.index(i)) for i, b in enumerate(bounds))
        if hi <= lo:
            raise where.error(f"stop must be > start, got [{lo}, {hi}]")
        values = list(range(lo, hi))
    else:
        count = integer(m["count"], at.key("count"), ge=1, lt=MAX_CASES + 1)
        if kind == "choice":
            options = sequence(m[kind], where, min_len=1)
            values = [unshared(options[int(i)]) for i in rng.integers(0, len(options), count)]
        else:
            a, b = _pair(m[kind], where)
            if kind == "uniform" and b < a:
                raise where.error(f"expected [low, high] with low <= high, got [{a:g}, {b:g}]")
            if kind == "normal" and b < 0:
                raise where.error(f"the standard deviation must be >= 0, got {b:g}")
            draws = rng.uniform(a, b, count) if kind == "uniform" else rng.normal(a, b, count)
            values = [float(v) for v in draws]
    labels = _labels(m.get("labels"), at.key("labels"), values)
    return Axis(key=key, values=tuple(values), labels=labels)


def _labels(value: Any, at: KeyPath, values: list[Any]) -> tuple[Any, ...]:
    """Return the column entries: given labels, or the values (which must then be scalars)."""
    if value is None:
        for i, v in enumerate(values):
            if isinstance(v, dict | list):
                raise at.error(f"value {i} is a {'mapping' if isinstance(v, dict) else 'list'}; "
                               "give labels: (one scalar per value) for the table's column")
        return tuple(values)
    labels = sequence(value, at)
    if len(labels) != len(values):
        raise at.error(f"expected {len(values)} labels (one per value), got {len(labels)}")
    for i, label in enumerate(labels):
        if isinstance(label, dict | list) or label is None:
            raise at.index(i).error(f"expected a scalar label, got {label!r}")
    return tuple(labels)


def _pair(value: Any, at: KeyPath) -> tuple[float, float]:
    items = sequence(value, at)
    if len(items) != 2:
        raise at.error(f"expected two numbers, got {len(items)} items")
    return number(items[0], at.index(0)), number(items[1], at.index(1))


def _triple(value: Any, at: KeyPath) -> tuple[float, float, int]:
    items = sequence(value, at)
    if len(items) != 3:
        raise at.error(f"expected [start, stop, count], got {len(items)} items")
    count = integer(items[2], at.index(2), ge=1, lt=MAX_CASES + 1)
    return number(items[0], at.index(0)), number(items[1], at.index(1)), count


def _success(value: Any, at: KeyPath) -> Success:
    m = mapping(value, at, optional=("path_rms_m", "altitude_max_m"))
    default = Success()
    out: dict[str, float | None] = {}
    for key in ("path_rms_m", "altitude_max_m"):
        raw = m.get(key, getattr(default, key))
        out[key] = None if raw is None else number(raw, at.key(key), gt=0.0, unit="m")
    return Success(**out)


def _plots(value: Any, at: KeyPath, keys: list[str]) -> tuple[tuple[str, str], ...]:
    """Return the (x, y) axis pairs of the envelope plots (default: the first two axes)."""
    if value is None:
        return ((keys[0], keys[1]),) if len(keys) >= 2 else ()
    pairs = []
    for i, item in enumerate(sequence(value, at)):
        where = at.index(i)
        pair = sequence(item, where)
        if len(pair) != 2:
            raise where.error(f"expected [x axis key, y axis key], got {len(pair)} items")
        for j, k in enumerate(pair):
            if k not in keys:
                raise where.index(j).error(f"{k!r} is not an axis key; axes: {', '.join(keys)}")
        if pair[0] == pair[1]:
            raise where.error("x and y must be two different axes")
        pairs.append((str(pair[0]), str(pair[1])))
    return tuple(pairs)
