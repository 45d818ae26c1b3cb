"""Reading a YAML document and checking its values, with errors that name the file and key path.

Every check takes a :class:`KeyPath` (where the value sits, e.g. ``controllers[0].longitudinal.Q``)
and raises :class:`~flightsim.errors.ScenarioError` with one line: ``FILE: KEY.PATH: what was
expected, what was found``.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any, TypeVar

import yaml

from flightsim.errors import ScenarioError

E = TypeVar("E", bound=Enum)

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
        if not name.isprintable() or not name:
            name = repr(name)  # a newline or control character in a key stays on one line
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
    close = difflib.get_close_matches(str(word), options, n=1, cutoff=0.6)
    if not close:  # a unit-less spelling of a unit-tagged name: "altitude" -> "alt_m"
        stems = [(c.split("_")[0], c) for c in options]
        close = [c for stem, c in stems if len(stem) >= 3 and str(word).startswith(stem)][:1]
    return f" (did you mean {close[0]!r}?)" if close else ""


def one_of(word: str, choices: Sequence[str]) -> str:
    """Return ``"expected one of a, b; did you mean ..."`` text for an unknown name."""
    return f"expected one of {', '.join(choices)}{did_you_mean(word, choices)}"


# --- YAML -------------------------------------------------------------------------------------


_MERGE_TAG = "tag:yaml.org,2002:merge"


class _Loader(yaml.SafeLoader):
    """Safe loader that refuses duplicate keys and reads ``1e-3`` as a float (YAML 1.2)."""

    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        """Construct a node; a value Python cannot represent becomes a marked YAML error.

        PyYAML's scalar constructors raise plain ``ValueError``/``OverflowError`` (a date
        ``2001-13-45``, ``!!float abc``, an integer of more than 4300 digits), without a line.
        """
        try:
            return super().construct_object(node, deep=deep)
        except (ValueError, OverflowError) as exc:
            text = str(node.value) if isinstance(node, yaml.ScalarNode) else node.tag
            text = text if len(text) <= 40 else text[:37] + "..."
            reason = str(exc).split(";")[0]  # not Python's advice on sys.set_int_max_str_digits
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read the value {text!r}: {reason}", node.start_mark
            ) from None


def _construct_mapping(loader: _Loader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: dict[Any, Any] = {}
    for key_node, _ in node.value:
        if key_node.tag == _MERGE_TAG:  # "<<: *anchor": construct_mapping merges it
            continue
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in seen
        except TypeError:  # a list or mapping as a key ("? [a, b]")
            raise yaml.constructor.ConstructorError(
                None, None, f"a key must be a name, got {_kind(key)}",
                key_node.start_mark) from None
        if duplicate:
            line = key_node.start_mark.line + 1
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (line {line})", key_node.start_mark)
        seen[key] = True
    return loader.construct_mapping(node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                  |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                  |[-+]?\.(?:inf|Inf|INF)
                  |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."),
)


def read_yaml(path: Path) -> Any:
    """Read a YAML file, turning every failure into a one-line :class:`ScenarioError`."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except UnicodeDecodeError as exc:
        line = exc.object[: exc.start].count(b"\n") + 1
        raise ScenarioError(f"{path}: not UTF-8 text: byte 0x{exc.object[exc.start]:02x} at "
                            f"line {line} cannot be decoded") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        doc = yaml.load(text, Loader=_Loader)  # noqa: S506 - _Loader is a SafeLoader
    except yaml.MarkedYAMLError as exc:
        raise ScenarioError(f"{path}: YAML error{_marked(exc)}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: YAML error: {exc}") from None
    except RecursionError:  # PyYAML composes nested collections recursively
        raise ScenarioError(f"{path}: YAML error: lists or mappings nested too deeply") from None
    if doc is None:
        raise ScenarioError(f"{path}: the file is empty; expected a scenario mapping")
    return doc


def _marked(exc: yaml.MarkedYAMLError) -> str:
    """Return the ``at line L, column C: problem (context at line L2)`` part of a YAML error."""
    mark = exc.problem_mark or exc.context_mark
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    problem = exc.problem or exc.context or "invalid YAML"
    if exc.problem and exc.context:  # "but found another document" needs its "expected ..."
        at = exc.context_mark
        problem += f" ({exc.context}{f' at line {at.line + 1}' if at else ''})"
    return f"{where}: {problem}"


# --- typed values -----------------------------------------------------------------------------


def _kind(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "a mapping"}.get(type(value), type(value).__name__)


def _found(value: Any) -> str:
    """Return what was found, for messages: ``a string 'x'``, ``nothing (null)``."""
    return _kind(value) if value is None else f"{_kind(value)} {value!r}"


def mapping(value: Any, at: KeyPath, required: Sequence[str] = (),
            optional: Sequence[str] = ()) -> Mapping[str, Any]:
    """Check a mapping: no unknown keys (with a "did you mean"), all required keys present."""
    if not isinstance(value, dict):
        raise at.error(f"expected a mapping, got {_kind(value)}")
    allowed = (*required, *optional)
    for key in value:
        if not isinstance(key, str):
            raise at.error(f"keys must be strings, got {key!r}")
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
        raise at.error(f"expected a finite number, got {value!r}")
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
    if not SAFE_NAME.match(name):
        raise at.error(f"{name!r} is not a usable name: letters, digits, '_', '.', '-' "
                       "(starting with a letter or digit, at most 64 characters)")
    return name


def choice(value: Any, at: KeyPath, enum: type[E]) -> E:
    """Check a value of an option ``Enum`` (by its string value)."""
    names = [str(m.value) for m in enum]
    if not isinstance(value, str) or value not in names:
        raise at.error(f"{value!r}: {one_of(str(value), names)}")
    return enum(value)


def name_in(value: Any, at: KeyPath, names: Sequence[str], what: str) -> str:
    """Check a string that must be one of ``names`` (a state, a surface, ...)."""
    s = string(value, at)
    if s not in names:
        raise at.error(f"{s!r} is not a {what}; {one_of(s, names)}")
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
            raise at.index(i).error(f"{v!r} is listed twice")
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
