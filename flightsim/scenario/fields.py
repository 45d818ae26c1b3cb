"""Reading a YAML document and checking its values, with errors that name the file and key path.

Every check takes a :class:`KeyPath` (where the value sits, e.g. ``controllers[0].longitudinal.Q``)
and raises :class:`~flightsim.errors.ScenarioError` with one line: ``FILE: KEY.PATH: what was
expected, what was found``.
"""

from __future__ import annotations

import difflib
import math
import re
import reprlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any, TypeVar

from flightsim.errors import ScenarioError
from flightsim.scenario.yaml_reader import read_yaml as read_yaml  # re-exported

E = TypeVar("E", bound=Enum)

#: Most characters of a value an error message quotes.
QUOTE_LIMIT = 100

_REPR = reprlib.Repr()  # keyword arguments only from Python 3.12
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict, _REPR.maxset = 3, 6, 6, 6, 6
_REPR.maxstring = _REPR.maxother = QUOTE_LIMIT
_REPR.maxlong = 40


def quote(value: Any) -> str:
    """Return ``repr(value)`` cut to about :data:`QUOTE_LIMIT` characters, however large the value.

    A message must not cost memory or time in the size of what it reports (a list of a million
    items, an alias bomb): :mod:`reprlib` stops at a few items per level and a few levels.
    """
    text = _REPR.repr(value)
    return text if len(text) <= QUOTE_LIMIT else text[: QUOTE_LIMIT - 3] + "..."

#: Names that become folder and file names (scenario and controller names).
SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


@dataclass(frozen=True)
class KeyPath:
    """Where a value sits in a scenario file.

    Attributes
    ----------
    file
        The scenario file, as given.
    path
        Dotted key path with list indices, ``""`` for the document itself.
    """

    file: str
    path: str = ""

    def key(self, name: str) -> KeyPath:
        """Return the path of mapping key ``name`` under this one (quoted if not printable)."""
        if not name.isprintable() or not name or len(name) > QUOTE_LIMIT:
            name = quote(name)  # a newline or control character in a key stays on one line
        return KeyPath(self.file, f"{self.path}.{name}" if self.path else name)

    def index(self, i: int) -> KeyPath:
        """Return the path of list item ``i`` under this one."""
        return KeyPath(self.file, f"{self.path}[{i}]")

    def error(self, message: str) -> ScenarioError:
        """Return the error for a bad value here (the caller raises it)."""
        where = f"{self.file}: {self.path}" if self.path else self.file
        return ScenarioError(f"{where}: {message}")


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest choice, or ``""``."""
    options = list(choices)
    word = str(word)[:QUOTE_LIMIT]  # difflib's cost grows with the product of the lengths
    close = difflib.get_close_matches(word, options, n=1, cutoff=0.6)
    if not close:  # a unit-less spelling of a unit-tagged name: "altitude" -> "alt_m"
        stems = [(c.split("_")[0], c) for c in options]
        close = [c for stem, c in stems if len(stem) >= 3 and word.startswith(stem)][:1]
    return f" (did you mean {close[0]!r}?)" if close else ""


def one_of(word: str, choices: Sequence[str]) -> str:
    """Return ``"expected one of a, b; did you mean ..."`` text for an unknown name."""
    return f"expected one of {', '.join(choices)}{did_you_mean(word, choices)}"


# --- typed values -----------------------------------------------------------------------------


def _kind(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "a mapping"}.get(type(value), type(value).__name__)


def _found(value: Any) -> str:
    """Return what was found, for messages: ``a string 'x'``, ``nothing (null)``."""
    return _kind(value) if value is None else f"{_kind(value)} {quote(value)}"


def mapping(value: Any, at: KeyPath, required: Sequence[str] = (),
            optional: Sequence[str] = ()) -> Mapping[str, Any]:
    """Check a mapping: no unknown keys (with a "did you mean"), all required keys present."""
    if not isinstance(value, dict):
        raise at.error(f"expected a mapping, got {_kind(value)}")
    allowed = (*required, *optional)
    for key in value:
        if not isinstance(key, str):
            raise at.error(f"keys must be strings, got {quote(key)}")
        if key not in allowed:
            raise at.key(key).error(
                f"unknown key{did_you_mean(key, allowed)}; allowed keys: {', '.join(allowed)}")
    for key in required:
        if key not in value:
            raise at.key(key).error("required key is missing")
    return value


def number(value: Any, at: KeyPath, *, ge: float | None = None, gt: float | None = None,
           le: float | None = None, lt: float | None = None, unit: str = "") -> float:
    """Check a finite real number within the given bounds; return it as float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise at.error(f"expected a number{f' in {unit}' if unit else ''}, got {_found(value)}")
    try:
        x = float(value)
    except OverflowError:  # an integer beyond the float range
        raise at.error(f"expected a finite number, got an integer of {int(value).bit_length()} "
                       "bits") from None
    if not math.isfinite(x):
        raise at.error(f"expected a finite number, got {quote(value)}")
    u = f" {unit}" if unit else ""
    if ge is not None and x < ge:
        raise at.error(f"must be >= {ge:g}{u}, got {x:g}")
    if gt is not None and x <= gt:
        raise at.error(f"must be > {gt:g}{u}, got {x:g}")
    if le is not None and x > le:
        raise at.error(f"must be <= {le:g}{u}, got {x:g}")
    if lt is not None and x >= lt:
        raise at.error(f"must be < {lt:g}{u}, got {x:g}")
    return x


def integer(value: Any, at: KeyPath, *, ge: int | None = None, lt: int | None = None) -> int:
    """Check an integer (not a boolean) within bounds."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise at.error(f"expected an integer, got {_found(value)}")
    if ge is not None and value < ge:
        raise at.error(f"must be >= {ge}, got {value}")
    if lt is not None and value >= lt:
        raise at.error(f"must be < {lt}, got {value}")
    return value


def boolean(value: Any, at: KeyPath) -> bool:
    """Check a boolean (``true``/``false``)."""
    if not isinstance(value, bool):
        raise at.error(f"expected true or false, got {_found(value)}")
    return value


def string(value: Any, at: KeyPath) -> str:
    """Check a string."""
    if not isinstance(value, str):
        raise at.error(f"expected a string, got {_found(value)}")
    return value


def safe_name(value: Any, at: KeyPath) -> str:
    """Check a name usable as a file or folder name (letters, digits, ``_.-``; ≤ 64)."""
    name = string(value, at)
    if not SAFE_NAME.fullmatch(name):
        raise at.error(f"{quote(name)} is not a usable name: letters, digits, '_', '.', '-' "
                       "(starting with a letter or digit, at most 64 characters)")
    return name


def choice(value: Any, at: KeyPath, enum: type[E]) -> E:
    """Check a value of an option ``Enum`` (by its string value)."""
    names = [str(m.value) for m in enum]
    if not isinstance(value, str) or value not in names:
        raise at.error(f"{quote(value)}: {one_of(str(value)[:QUOTE_LIMIT], names)}")
    return enum(value)


def name_in(value: Any, at: KeyPath, names: Sequence[str], what: str) -> str:
    """Check a string that must be one of ``names`` (a state, a surface, ...)."""
    s = string(value, at)
    if s not in names:
        raise at.error(f"{quote(s)} is not a {what}; {one_of(s, names)}")
    return s


def sequence(value: Any, at: KeyPath, *, min_len: int = 0) -> list[Any]:
    """Check a list (at least ``min_len`` items)."""
    if not isinstance(value, list):
        raise at.error(f"expected a list, got {_kind(value)}")
    if len(value) < min_len:
        raise at.error(f"expected at least {min_len} item{'s' if min_len != 1 else ''}, "
                       f"got {len(value)}")
    return value


def names_list(value: Any, at: KeyPath, names: Sequence[str], what: str, *,
               min_len: int = 0) -> tuple[str, ...]:
    """Check a list of distinct names, each one of ``names``."""
    items = sequence(value, at, min_len=min_len)
    out = tuple(name_in(v, at.index(i), names, what) for i, v in enumerate(items))
    for i, v in enumerate(out):
        if v in out[:i]:
            raise at.index(i).error(f"{quote(v)} is listed twice")
    return out


def weights(value: Any, at: KeyPath, labels: Sequence[str], *, positive: bool) -> tuple[float, ...]:
    """Check a diagonal weight list, one entry per label (>= 0, or > 0 if ``positive``)."""
    items = sequence(value, at)
    if len(items) != len(labels):
        raise at.error(f"expected {len(labels)} weights (one per {', '.join(labels)}), "
                       f"got {len(items)}")
    if positive:
        return tuple(number(v, at.index(i), gt=0.0) for i, v in enumerate(items))
    return tuple(number(v, at.index(i), ge=0.0) for i, v in enumerate(items))
