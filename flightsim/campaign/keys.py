"""Scenario key paths (``faults[0].loe``, ``trim.altitude_m``, ``faults[*].t_s``) on a document.

A campaign's axes and ``set:`` overrides name the scenario keys they change by the key paths
the loader prints in its error messages. They are applied to the scenario *document* (the YAML
mapping) before it is validated, so a bad value is reported by the normal loader with its key
path. ``[*]`` sets the key in every item of a list (every fault's ``t_s``).
"""

from __future__ import annotations

import re
from typing import Any

from flightsim.errors import ScenarioError

#: One step of a key path: a name, or ``[index]`` / ``[*]``.
_TOKEN = re.compile(r"\.?([A-Za-z_][A-Za-z0-9_]*)|\[(\d+|\*)\]")

#: A parsed key path: mapping keys (str), list indices (int) and ``"*"`` wildcards (None).
Tokens = tuple[str | int | None, ...]


def parse_key(text: str) -> Tokens:
    """Return the steps of a key path, or raise ValueError naming what is wrong.

    >>> parse_key("faults[0].loe")
    ('faults', 0, 'loe')
    """
    if not isinstance(text, str) or not text:
        raise ValueError(f"expected a key path such as 'faults[0].loe', got {text!r}")
    tokens: list[str | int | None] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or (pos == 0 and m.group(0).startswith(".")):
            raise ValueError(f"{text!r} is not a key path (at character {pos + 1}); expected "
                             "names joined by '.', list items as [0] or [*]")
        name, index = m.groups()
        if name is not None:
            tokens.append(name)
        else:
            tokens.append(None if index == "*" else int(index))
        pos = m.end()
    if not isinstance(tokens[0], str):
        raise ValueError(f"{text!r}: a key path starts with a top-level key")
    return tuple(tokens)


def unshared(value: Any) -> Any:
    """Return a copy of a YAML document whose every mapping and list is its own object.

    YAML anchors and merges (``<<: *bank``) leave nested values shared between keys; setting
    one key through a path must not change the others, so each case works on such a copy.
    """
    if isinstance(value, dict):
        return {k: unshared(v) for k, v in value.items()}
    if isinstance(value, list):
        return [unshared(v) for v in value]
    return value


def set_key(doc: dict[str, Any], key: str, value: Any) -> None:
    """Set ``key`` (a key path) to ``value`` in ``doc``, in place.

    Missing mappings on the way are created (``atmosphere.turbulence.severity`` on a scenario
    without ``atmosphere``); a list index must exist. A ``None`` value (YAML ``null``) removes
    a mapping key, so that the loader's default applies (``set: {seed: null, seeds: [1, 2]}``
    on a base with ``seed:``). The loader then checks the result.

    Raises
    ------
    ScenarioError
        When the path cannot be followed in this document (an index past the list's end, a
        step into a number), naming the key path and the step.
    """
    try:
        tokens = parse_key(key)
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
    _set(doc, tokens, unshared(value), key, 0)


def _set(node: Any, tokens: Tokens, value: Any, key: str, depth: int) -> None:
    step, last = tokens[depth], depth == len(tokens) - 1
    where = _prefix(tokens[:depth]) or "the document"
    if isinstance(step, str):
        if not isinstance(node, dict):
            raise ScenarioError(f"{key}: {where} is {_kind(node)}, not a mapping with {step!r}")
        if last:
            if value is None:  # null: the key is removed (the loader's default applies)
                node.pop(step, None)
            else:
                node[step] = unshared(value)
            return
        if step not in node or node[step] is None:
            node[step] = {} if isinstance(tokens[depth + 1], str) else []
        _set(node[step], tokens, value, key, depth + 1)
        return
    if not isinstance(node, list):
        raise ScenarioError(f"{key}: {where} is {_kind(node)}, not a list")
    indices = range(len(node)) if step is None else [step]
    if step is not None and step >= len(node):
        raise ScenarioError(f"{key}: {where} has {len(node)} item(s), no [{step}]")
    for i in indices:
        if last:
            node[i] = unshared(value)
        else:
            _set(node[i], tokens, value, key, depth + 1)


def _prefix(tokens: Tokens) -> str:
    out = ""
    for t in tokens:
        if isinstance(t, str):
            out += f".{t}" if out else t
        else:
            out += "[*]" if t is None else f"[{t}]"
    return out


def _kind(value: Any) -> str:
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return f"the value {value!r}"
