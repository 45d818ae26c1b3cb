"""A run's time history: a time vector and named signals, each name carrying its unit.

In the spirit of python-control's ``TimeResponseData``: ``alt_m``, ``u_elevator``, never a bare
array. The CSV files are written by :mod:`flightsim.results.csv`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flightsim.errors import FlightsimError
from flightsim.plants.base import signal_unit

#: How a unit suffix reads on axes and in summary.json.
UNIT_TEXT = {"mps": "m/s", "radps": "rad/s", "mps2": "m/s^2", "radps2": "rad/s^2", "fps": "ft/s"}


@dataclass(frozen=True)
class TimeHistory:
    """A run's time history: time and named signals.

    Attributes
    ----------
    t_s
        Time of each sample, seconds (length T).
    names
        Signal names, units in the names (``t_s`` excluded; it is the time axis).
    data
        Samples, shape (T, len(names)), in the units the names give.
    """

    t_s: np.ndarray
    names: tuple[str, ...]
    data: np.ndarray

    def __post_init__(self) -> None:
        if self.data.shape != (self.t_s.size, len(self.names)):
            raise ValueError(f"data is {self.data.shape}, expected "
                             f"{(self.t_s.size, len(self.names))}")
        if len(set(self.names)) != len(self.names):
            raise ValueError("signal names must be unique")

    def select(self, names: Sequence[str]) -> TimeHistory:
        """Return a copy holding only the signals ``names`` that this history has (in order)."""
        keep = [n for n in self.names if n in set(names)]
        idx = [self.names.index(n) for n in keep]
        return TimeHistory(t_s=self.t_s.copy(), names=tuple(keep), data=self.data[:, idx].copy())

    def __getitem__(self, name: str) -> np.ndarray:
        """Return the samples of signal ``name`` (or the time for ``"t_s"``)."""
        if name == "t_s":
            return self.t_s
        try:
            return self.data[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no signal {name!r}; signals are {', '.join(self.names)}") from None

    def __contains__(self, name: object) -> bool:
        return name == "t_s" or name in self.names

    @property
    def columns(self) -> tuple[str, ...]:
        """CSV column names: ``t_s`` then the signals."""
        return ("t_s", *self.names)

    @property
    def units(self) -> dict[str, str]:
        """Unit of each column, read from its name (``"-"`` for dimensionless or normalised)."""
        units = {name: column_unit(name) for name in self.columns}
        return {name: UNIT_TEXT.get(unit, unit) for name, unit in units.items()}


#: Column prefixes of inputs: applied command, actuator position, the MPC's unconstrained optimum.
INPUT_PREFIXES = ("u_", "du_", "pos_", "unc_", "ma_u_", "ma_uf_")
#: Column prefixes of dimensionless per-step diagnostics (QP, LOE truth and estimate).
QP_PREFIXES = ("qp_mode_", "qp_iter_", "loe_true_", "loe_est_", "loe_held_", "loe_conf_",
               "loe_reason_", "fdd_decision_", "loe_fault_")


def input_unit(column: str) -> str:
    """Return the unit of an input column (``u_elevator`` -> ``rad``, ``u_throttle`` -> ``-``)."""
    name = column
    for prefix in INPUT_PREFIXES:
        name = name.removeprefix(prefix)
    unit = signal_unit(name)
    if unit != "-":
        return unit
    return "-" if name.startswith("throttle") else "rad"


def column_unit(column: str) -> str:
    """Return the unit suffix of a CSV column (inputs by surface, QP diagnostics ``-``)."""
    if column.startswith(QP_PREFIXES):
        return "-"
    own = signal_unit(column)
    if own != "-":  # a name with its unit (u_mps, the generic model's speed; h_m; alt_m)
        return own
    if column.startswith(INPUT_PREFIXES):
        return input_unit(column)
    return own


#: Largest time history a run may hold, bytes (rows × columns × 8; the CSV is streamed from it).
MAX_RECORD_BYTES = 1_000_000_000


class Recorder:
    """Fills a :class:`TimeHistory` row by row without reallocating.

    Parameters
    ----------
    names
        Signal names (``t_s`` excluded), in column order.
    capacity
        Largest number of rows.
    """

    def __init__(self, names: Sequence[str], capacity: int) -> None:
        size = capacity * (len(names) + 1) * 8
        if size > MAX_RECORD_BYTES:
            raise FlightsimError(
                f"the run would record {capacity:,} rows × {len(names) + 1} columns "
                f"({size / 1e6:,.0f} MB); at most {MAX_RECORD_BYTES / 1e6:,.0f} MB per run: "
                "shorten duration_s or lengthen plant_dt_s")
        self.names = tuple(names)
        self._t = np.empty(capacity)
        self._data = np.empty((capacity, len(self.names)))
        self._n = 0

    def append(self, t_s: float, parts: Sequence[np.ndarray]) -> None:
        """Add one sample whose row is ``parts`` end to end (written in place, no copy)."""
        np.concatenate(parts, out=self._data[self._n])
        self._t[self._n] = t_s
        self._n += 1

    def __len__(self) -> int:
        return self._n

    def history(self) -> TimeHistory:
        """Return the rows recorded so far."""
        return TimeHistory(t_s=self._t[: self._n].copy(), names=self.names,
                           data=self._data[: self._n].copy())
