"""Reading a scenario file: bounded in size and in alias expansion, YAML 1.2 core scalars.

A scenario is a small hand-written document, so every limit here is far above what one needs
and far below what would cost memory or minutes: a file of at most :data:`MAX_SCENARIO_BYTES`,
a regular file (not ``/dev/zero`` or a FIFO), and at most :data:`MAX_YAML_VALUES` values once
every alias is expanded (a few hundred bytes of nested aliases — a "billion laughs" — would
otherwise stand for 10⁹ values, and every error message or copy of it would walk them all).

Scalars are read by YAML 1.2's core schema, as a reader of a modern YAML file expects: ``yes``,
``on`` and ``2024-01-01`` are strings (YAML 1.1 made them a boolean and a date), ``1e-3`` is a
number. The two YAML 1.1 integer forms whose meaning silently changed between the versions are
refused with a message rather than guessed: ``1:30`` (1.1: sexagesimal 90) and ``010``
(1.1: octal 8; 1.2: ten).
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path
from typing import Any

import yaml

from flightsim.errors import ScenarioError

#: Largest scenario file read, bytes (docs/scenarios.md).
MAX_SCENARIO_BYTES = 1_000_000
#: Most values (scalars, lists, mappings) a document may stand for with its aliases expanded.
MAX_YAML_VALUES = 100_000

_MERGE_TAG = "tag:yaml.org,2002:merge"
_AMBIGUOUS_TAG = "tag:flightsim,2026:yaml11-integer"

#: YAML 1.1 integers that YAML 1.2 reads otherwise: sexagesimal and leading-zero forms.
_AMBIGUOUS_INT = re.compile(r"^[-+]?(?:0[0-9_]+|[1-9][0-9_]*(?::[0-5]?[0-9])+)$")
_CORE_RESOLVERS: tuple[tuple[str, str, str], ...] = (
    ("tag:yaml.org,2002:null", r"^(?:~|null|Null|NULL|)$", "~nN"),
    ("tag:yaml.org,2002:bool", r"^(?:true|True|TRUE|false|False|FALSE)$", "tTfF"),
    (_AMBIGUOUS_TAG, _AMBIGUOUS_INT.pattern, "-+0123456789"),
    ("tag:yaml.org,2002:int", r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", "-+0123456789"),
    ("tag:yaml.org,2002:float",
     r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", "-+0123456789."),
    (_MERGE_TAG, r"^<<$", "<"),
)


class _Loader(yaml.SafeLoader):
    """Safe loader: YAML 1.2 core scalars, no duplicate keys, a bound on expanded aliases."""

    yaml_implicit_resolvers: dict[Any, Any] = {}

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._values = 0
        self._sizes: dict[int, int] = {}

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        """Compose a node, counting the values it stands for (an alias: its anchor's)."""
        alias = self.check_event(yaml.AliasEvent)
        mark = self.peek_event().start_mark
        node = super().compose_node(parent, index)
        self._values += self._expanded_size(node) if alias and node is not None else 1
        if self._values > MAX_YAML_VALUES:
            raise yaml.composer.ComposerError(
                None, None, f"the document stands for more than {MAX_YAML_VALUES:,} values "
                "once its aliases are expanded", mark)
        return node

    def _expanded_size(self, node: yaml.Node) -> int:
        """Return how many values ``node`` stands for, each shared node counted per use."""
        key = id(node)
        if key in self._sizes:
            return self._sizes[key]
        self._sizes[key] = 1  # a node still being composed (recursive alias): itself
        size = 1
        if isinstance(node, yaml.SequenceNode):
            size += sum(self._expanded_size(child) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            size += sum(self._expanded_size(k) + self._expanded_size(v) for k, v in node.value)
        self._sizes[key] = min(size, MAX_YAML_VALUES + 1)
        return self._sizes[key]

    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        """Construct a node; a value Python cannot represent becomes a marked YAML error.

        PyYAML's scalar constructors raise plain ``ValueError``/``OverflowError`` (``!!float
        abc``, an integer of more than 4300 digits), without a line.
        """
        try:
            return super().construct_object(node, deep=deep)
        except (ValueError, OverflowError) as exc:
            text = str(node.value) if isinstance(node, yaml.ScalarNode) else node.tag
            reason = str(exc).split(";")[0]  # not Python's advice on sys.set_int_max_str_digits
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read the value {_short(text)!r}: {reason}", node.start_mark
            ) from None


for _tag, _pattern, _first in _CORE_RESOLVERS:
    # PyYAML looks an empty scalar up under the first character "" (the null resolver's).
    _starts = [*_first, ""] if _tag.endswith(":null") else list(_first)
    _Loader.add_implicit_resolver(_tag, re.compile(_pattern, re.X), _starts)


def _short(text: str, limit: int = 40) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _article(value: Any) -> str:
    names: dict[type, str] = {list: "a list", dict: "a mapping"}
    return names.get(type(value), type(value).__name__)


def _construct_int(loader: _Loader, node: yaml.ScalarNode) -> int:
    """Read a YAML 1.2 core integer: decimal, ``0o`` octal or ``0x`` hexadecimal."""
    text = str(loader.construct_scalar(node))
    if text.startswith(("0o", "0x")):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text)


def _refuse_yaml11_integer(loader: _Loader, node: yaml.ScalarNode) -> Any:
    text = str(node.value)
    if ":" in text:
        meaning = "YAML 1.1 reads it as a base-60 number"
    else:
        meaning = "YAML 1.1 reads a leading zero as octal, YAML 1.2 as decimal"
    raise yaml.constructor.ConstructorError(
        None, None, f"{_short(text)!r} is ambiguous ({meaning}): write the number without "
        "a leading zero or colon, or quote it to mean a string", node.start_mark)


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
                None, None, f"a key must be a name, got {_article(key)}",
                key_node.start_mark) from None
        if duplicate:
            line = key_node.start_mark.line + 1
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {_short(str(key))!r} (line {line})",
                key_node.start_mark)
        seen[key] = True
    return loader.construct_mapping(node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Loader.add_constructor(_AMBIGUOUS_TAG, _refuse_yaml11_integer)


def read_text_bounded(path: Path, what: str = "scenario file") -> str:
    """Return a regular file's UTF-8 text, refusing files over :data:`MAX_SCENARIO_BYTES`.

    Raises
    ------
    ScenarioError
        One line naming the file: missing, not a regular file, too large, unreadable or not
        UTF-8.
    """
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such {what}") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        if stat.S_ISDIR(mode):
            raise ScenarioError(f"{path}: cannot read: Is a directory")
        raise ScenarioError(f"{path}: not a regular file (a device, pipe or socket); "
                            f"a {what} must be a file")
    with os.fdopen(fd, "rb") as f:
        try:
            data = f.read(MAX_SCENARIO_BYTES + 1)
        except OSError as exc:
            raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if len(data) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"{path}: larger than {MAX_SCENARIO_BYTES:,} bytes, the most a "
                            f"{what} may be")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ScenarioError(f"{path}: not UTF-8 text: byte 0x{data[exc.start]:02x} at "
                            f"line {line} cannot be decoded") from None


def _check_expanded_size(text: str, path: Path) -> None:
    """Refuse a document that stands for more than :data:`MAX_YAML_VALUES` values.

    A first pass over libyaml's events (C speed: PyYAML's own scanner takes tens of seconds
    on a megabyte of flow list before the loader's count would stop it), each alias counted at
    its anchor's expanded size. A syntax error is left to the loader, whose messages the
    scenario files' tests pin.
    """
    parser = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    sizes: dict[str, int] = {}  # anchor -> values it stands for
    open_: list[list[Any]] = []  # per open collection: [its anchor, its values so far]
    try:
        for event in yaml.parse(text, Loader=parser):
            if isinstance(event, yaml.CollectionStartEvent):
                open_.append([event.anchor, 1])
                continue
            if isinstance(event, yaml.CollectionEndEvent):
                anchor, size = open_.pop()
            elif isinstance(event, yaml.ScalarEvent):
                anchor, size = event.anchor, 1
            elif isinstance(event, yaml.AliasEvent):
                anchor, size = None, sizes.get(event.anchor or "", 1)
            else:
                continue
            if anchor is not None:
                sizes[anchor] = size
            if open_:
                open_[-1][1] += size
                size = open_[-1][1]
            if size > MAX_YAML_VALUES:
                raise ScenarioError(
                    f"{path}: YAML error{_line(event.start_mark)}: the document "
                    f"stands for more than {MAX_YAML_VALUES:,} values once its aliases are "
                    "expanded")
    except yaml.YAMLError:
        return


def read_yaml(path: Path) -> Any:
    """Read a YAML file, turning every failure into a one-line :class:`ScenarioError`."""
    text = read_text_bounded(path)
    _check_expanded_size(text, path)
    try:
        doc = yaml.load(text, Loader=_Loader)  # noqa: S506 - _Loader is a SafeLoader
    except yaml.MarkedYAMLError as exc:
        raise ScenarioError(f"{path}: YAML error{_marked(exc)}") from None
    except yaml.YAMLError as exc:  # the reader's errors (a NUL byte) span two lines
        raise ScenarioError(f"{path}: YAML error: {_one_line(str(exc))}") from None
    except RecursionError:  # PyYAML composes nested collections recursively
        raise ScenarioError(f"{path}: YAML error: lists or mappings nested too deeply") from None
    if doc is None:
        raise ScenarioError(f"{path}: the file is empty; expected a scenario mapping")
    return doc


def _line(mark: Any) -> str:
    return f" at line {mark.line + 1}" if mark is not None else ""


def _one_line(text: str) -> str:
    return " ".join(part.strip() for part in text.splitlines() if part.strip())


def _marked(exc: yaml.MarkedYAMLError) -> str:
    """Return the ``at line L, column C: problem (context at line L2)`` part of a YAML error."""
    mark = exc.problem_mark or exc.context_mark
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    problem = exc.problem or exc.context or "invalid YAML"
    if exc.problem and exc.context:  # "but found another document" needs its "expected ..."
        at = exc.context_mark
        problem += f" ({exc.context}{f' at line {at.line + 1}' if at else ''})"
    return f"{where}: {_one_line(problem)}"
