"""The thesis's linear models, stored as YAML in ``aircraft/thesis/`` and loaded as LinearModels.

Each file holds one model of chapter 4 of the thesis exactly as printed, with the ERRATA
corrections noted in its ``comment``: ``name``, ``description``, ``comment``, ``source``, the name
lists ``states``, ``inputs``, ``outputs``, ``cvs`` (units in the names), the matrices ``A``,
``B``, ``C``, ``H`` as nested lists, and optionally ``operating_point`` (``x0``, ``u0``,
``altitude_ft``, ``source``). The §4.2.2–4.2.6 F-16 models are in ft, ft/s and rad;
:func:`to_si` converts them.

A file that cannot be read as a model raises :class:`flightsim.errors.ModelError` naming the file
and the key path (``A[3][6]``, ``operating_point.x0``).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from flightsim.errors import ModelError
from flightsim.plants.models import LinearModel
from flightsim.resources import aircraft_dir
from flightsim.units import FT_TO_M

#: Unit suffixes that :func:`to_si` converts: imperial suffix -> (SI suffix, factor to SI).
SI_CONVERSIONS: dict[str, tuple[str, float]] = {
    "_ft": ("_m", FT_TO_M),
    "_fps": ("_mps", FT_TO_M),
}

_NAME_KEYS = ("states", "inputs", "outputs", "cvs")
_REQUIRED_KEYS = ("name", "description", *_NAME_KEYS, "A", "B", "C", "H")


def library_dir() -> Path:
    """Return the folder holding the thesis model files."""
    return aircraft_dir() / "thesis"


def available_models() -> list[str]:
    """Return the names (file stems) of the models in :func:`library_dir`, sorted."""
    folder = library_dir()
    if not folder.is_dir():
        return []
    return sorted(path.stem for path in folder.glob("*.yaml"))


def model_path(name: str) -> Path:
    """Return the file of model ``name`` (a file stem such as ``"f16_longitudinal"``)."""
    return library_dir() / f"{name}.yaml"


def load_model(name: str) -> LinearModel:
    """Load thesis model ``name`` (a file stem, see :func:`available_models`).

    Parameters
    ----------
    name
        File stem in ``aircraft/thesis/``, e.g. ``"reduced_longitudinal"``.

    Returns
    -------
    LinearModel
        The model in the units of its file (ft-based for the F-16 models; see :func:`to_si`).

    Raises
    ------
    ModelError
        When the file is missing or malformed; the message names the file and the key.
    """
    path = model_path(name)
    if not path.is_file():
        known = ", ".join(available_models()) or "none"
        raise ModelError(f"{path}: no such model file (available models: {known})")
    return load_model_file(path)


def load_model_file(path: Path) -> LinearModel:
    """Load a model file from any ``path`` (same format as the library's files)."""
    return model_from_mapping(_read_yaml(path), str(path))


def trim_altitude_m(name: str) -> float | None:
    """Return the trim altitude of model ``name`` in metres, or None when its file gives none."""
    path = model_path(name)
    data = _read_yaml(path)
    point = data.get("operating_point")
    if not isinstance(point, Mapping) or "altitude_ft" not in point:
        return None
    return _number(point["altitude_ft"], str(path), "operating_point.altitude_ft") * FT_TO_M


def model_from_mapping(data: Mapping[str, Any], source: str) -> LinearModel:
    """Build a :class:`LinearModel` from the parsed contents of a model file.

    Parameters
    ----------
    data
        The mapping read from the YAML file.
    source
        Where ``data`` came from (a file path), used in error messages.

    Raises
    ------
    ModelError
        On a missing key, a non-numeric or non-finite entry, or a matrix of the wrong shape.
    """
    missing = [key for key in _REQUIRED_KEYS if key not in data]
    if missing:
        raise ModelError(f"{source}: missing key(s) {', '.join(missing)}")
    name = _text(data["name"], source, "name")
    names = {key: _names(data[key], source, key) for key in _NAME_KEYS}
    n, m = len(names["states"]), len(names["inputs"])
    p, r = len(names["outputs"]), len(names["cvs"])
    matrices = {
        "A": _matrix(data["A"], source, "A", (n, n)),
        "B": _matrix(data["B"], source, "B", (n, m)),
        "C": _matrix(data["C"], source, "C", (p, n)),
        "H": _matrix(data["H"], source, "H", (r, p)),
    }
    x0, u0 = np.zeros(n), np.zeros(m)
    if "operating_point" in data:
        point = data["operating_point"]
        if not isinstance(point, Mapping):
            raise ModelError(f"{source}: key 'operating_point' must be a mapping")
        if "x0" in point:
            x0 = _vector(point["x0"], source, "operating_point.x0", n)
        if "u0" in point:
            u0 = _vector(point["u0"], source, "operating_point.u0", m)
    parts = [_text(data["description"], source, "description")]
    for key in ("source", "comment"):
        if key in data:
            parts.append(f"{key.capitalize()}: {_text(data[key], source, key)}")
    try:
        return LinearModel(
            name=name,
            states=names["states"],
            inputs=names["inputs"],
            outputs=names["outputs"],
            cvs=names["cvs"],
            x0=x0,
            u0=u0,
            description=" ".join(parts),
            **matrices,
        )
    except ValueError as exc:  # LinearModel's own consistency checks
        raise ModelError(f"{source}: {exc}") from exc


def to_si(model: LinearModel) -> LinearModel:
    """Return ``model`` with its ft-based states, inputs, outputs and CVs converted to SI.

    A signal whose name ends in a suffix of :data:`SI_CONVERSIONS` (``h_ft``, ``v_fps``) is
    scaled to SI and renamed (``h_m``, ``v_mps``); the others keep their values. With the
    diagonal scalings ``x' = T x``, ``u' = S u``, ``y' = Ty y`` and ``z' = Tz z``:
    ``A' = T A T⁻¹``, ``B' = T B S⁻¹``, ``C' = Ty C T⁻¹``, ``H' = Tz H Ty⁻¹``. ``A'`` is similar
    to ``A``, so the eigenvalues are unchanged.

    Parameters
    ----------
    model
        Any linear model; one without imperial names is returned with equal matrices.

    Returns
    -------
    LinearModel
        The converted model, named ``model.name + "_si"``.
    """
    states, t = _si_names(model.states)
    inputs, s = _si_names(model.inputs)
    outputs, ty = _si_names(model.outputs)
    cvs, tz = _si_names(model.cvs)
    return LinearModel(
        name=f"{model.name}_si",
        A=(t[:, None] * model.A) / t[None, :],
        B=(t[:, None] * model.B) / s[None, :],
        C=(ty[:, None] * model.C) / t[None, :],
        H=(tz[:, None] * model.H) / ty[None, :],
        states=states,
        inputs=inputs,
        outputs=outputs,
        cvs=cvs,
        x0=t * model.x0,
        u0=s * model.u0,
        description=f"{model.description} Converted to SI by flightsim.plants.library.to_si.",
    )


def _si_names(names: tuple[str, ...]) -> tuple[tuple[str, ...], np.ndarray]:
    """Return SI names and the factors that take each named signal to SI."""
    renamed: list[str] = []
    factors = np.ones(len(names))
    for i, name in enumerate(names):
        for suffix, (si_suffix, factor) in SI_CONVERSIONS.items():
            if name.endswith(suffix):
                name = name[: -len(suffix)] + si_suffix
                factors[i] = factor
                break
        renamed.append(name)
    return tuple(renamed), factors


def _read_yaml(path: Path) -> Mapping[str, Any]:
    """Read ``path`` as a YAML mapping, or raise ModelError naming the file."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ModelError(f"{path}: cannot read model file ({exc.strerror})") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ModelError(f"{path}: not valid YAML ({exc})") from exc
    if not isinstance(data, Mapping):
        raise ModelError(f"{path}: a model file must be a mapping of keys, "
                         f"got {type(data).__name__}")
    return data


def _text(value: Any, source: str, key: str) -> str:
    """Return ``value`` as a non-empty string."""
    if not isinstance(value, str) or not value.strip():
        raise ModelError(f"{source}: key '{key}' must be a non-empty string")
    return value.strip()


def _names(value: Any, source: str, key: str) -> tuple[str, ...]:
    """Return ``value`` as a tuple of distinct non-empty strings."""
    if not isinstance(value, list) or not value:
        raise ModelError(f"{source}: key '{key}' must be a non-empty list of names")
    names = tuple(_text(item, source, f"{key}[{i}]") for i, item in enumerate(value))
    if len(set(names)) != len(names):
        raise ModelError(f"{source}: key '{key}' repeats a name: {list(names)}")
    return names


def _number(value: Any, source: str, key: str) -> float:
    """Return ``value`` as a finite float (YAML bools and strings are refused)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        hint = ""
        if isinstance(value, str):
            hint = " (YAML 1.1 reads an exponent without a dot, e.g. 2e-3, as text: write 2.0e-3)"
        raise ModelError(f"{source}: key '{key}' = {value!r} is not a number{hint}")
    number = float(value)
    if not np.isfinite(number):
        raise ModelError(f"{source}: key '{key}' = {value!r} is not finite")
    return number


def _vector(value: Any, source: str, key: str, size: int) -> np.ndarray:
    """Return ``value`` as a float vector of length ``size``."""
    if not isinstance(value, list):
        raise ModelError(f"{source}: key '{key}' must be a list of {size} numbers")
    if len(value) != size:
        raise ModelError(f"{source}: key '{key}' has {len(value)} entries, expected {size}")
    return np.array([_number(item, source, f"{key}[{i}]") for i, item in enumerate(value)])


def _matrix(value: Any, source: str, key: str, shape: tuple[int, int]) -> np.ndarray:
    """Return ``value`` (a list of rows) as a float matrix of ``shape``."""
    rows, cols = shape
    if not isinstance(value, list) or not value or not all(isinstance(row, list) for row in value):
        raise ModelError(f"{source}: key '{key}' must be a non-empty list of rows "
                         "(lists of numbers)")
    widths = {len(row) for row in value}
    actual = (len(value), widths.pop() if len(widths) == 1 else -1)
    if actual[1] == -1:
        raise ModelError(f"{source}: key '{key}' has rows of different lengths "
                         f"{[len(row) for row in value]}")
    if actual != shape:
        raise ModelError(f"{source}: key '{key}' is {actual[0]}x{actual[1]}, expected "
                         f"{rows}x{cols} from the state/input/output/cv names")
    return np.array([[_number(item, source, f"{key}[{i}][{j}]") for j, item in enumerate(row)]
                     for i, row in enumerate(value)])
