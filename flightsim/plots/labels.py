"""Axis labels of every figure: one table from column name to symbol, unit and display scale.

The histories keep SI units and radians (their column names say so: ``phi_rad``); a reader of a
paper expects degrees and symbols. :func:`axis_label` and :func:`display_scale` are the one place
that maps a column to what an axis shows, so every figure says ``φ [deg]`` for ``phi_rad`` and
multiplies by the same 180/π. Columns the table lacks fall back to their name with the unit of
their suffix, radians still shown in degrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flightsim.plants.base import signal_unit
from flightsim.sim.history import UNIT_TEXT, input_unit

__all__ = ["DEG", "SURFACE_SYMBOLS", "SYMBOLS", "Label", "axis_label", "display_scale",
           "display_unit", "label_of", "symbol"]

#: Radians to degrees.
DEG = 180.0 / math.pi


@dataclass(frozen=True)
class Label:
    """What an axis shows for one column.

    Attributes
    ----------
    symbol
        Matplotlib mathtext or plain text.
    unit
        Unit shown in brackets, after the scale (``"deg"``).
    scale
        Factor from the column's SI value to the shown one (180/π for radians).
    """

    symbol: str
    unit: str
    scale: float = 1.0

    @property
    def text(self) -> str:
        """``"<symbol> [<unit>]"``."""
        return f"{self.symbol} [{self.unit}]"


#: Signals of the F-16 and the thesis models: symbol (the unit and scale follow the suffix).
SYMBOLS: dict[str, str] = {
    "airspeed_mps": "$V_T$", "v_mps": "$V_T$", "alpha_rad": r"$\alpha$", "beta_rad": r"$\beta$",
    "p_radps": "$p$", "q_radps": "$q$", "r_radps": "$r$",
    "phi_rad": r"$\phi$", "theta_rad": r"$\theta$", "psi_rad": r"$\psi$",
    "north_m": "north", "east_m": "east", "alt_m": "$h$", "h_m": "$h$",
    "path_error_m": r"$e_\mathrm{path}$", "altitude_error_m": "$e_h$",
    "gamma_rad": r"$\gamma$", "chi_rad": r"$\chi$",
}
#: Control surfaces: the δ of the thesis.
SURFACE_SYMBOLS: dict[str, str] = {
    "throttle": r"\delta_t", "elevator": r"\delta_e", "aileron": r"\delta_a",
    "rudder": r"\delta_r", "flaperon": r"\delta_f", "canard": r"\delta_c",
}
#: Input column prefixes and how their symbol is decorated.
_INPUT_FORMS: tuple[tuple[str, str], ...] = (
    ("ma_uf_", r"$\bar{{\hat{{U}}}}_f({s})$"), ("ma_u_", r"$\bar{{U}}({s})$"),
    ("unc_", r"${s}^\mathrm{{unc}}$"), ("pos_", "${s}$"), ("du_", r"$\Delta {s}$"),
    ("u_", "${s}$"),
)
#: SI unit text -> (shown unit, scale).
_SHOWN: dict[str, tuple[str, float]] = {
    "rad": ("deg", DEG), "rad/s": ("deg/s", DEG), "rad/s^2": ("deg/s²", DEG),
    "m/s^2": ("m/s²", 1.0),
}


def _si_unit(column: str) -> str:
    if column.startswith(("u_", "pos_", "du_", "unc_", "ma_u_", "ma_uf_")):
        unit = input_unit(column)
    elif column.startswith(("loe_", "qp_", "fdd_")):
        unit = "-"
    else:
        unit = signal_unit(column)
    return UNIT_TEXT.get(unit, unit)


def _surface_symbol(name: str) -> str:
    return SURFACE_SYMBOLS.get(name, rf"\delta_\mathrm{{{name}}}")


def symbol(column: str) -> str:
    """Return the symbol of a column (``u_elevator`` -> δ_e, ``sp_phi_rad`` -> φ_sp).

    Parameters
    ----------
    column
        A history column name.

    Returns
    -------
    str
        Mathtext or plain text.
    """
    if column.startswith("sp_"):
        inner = symbol(column.removeprefix("sp_"))
        return inner[:-1] + r"_\mathrm{sp}$" if inner.endswith("$") else f"{inner} setpoint"
    if column.startswith("loe_"):
        return f"LOE {column.split('_', 2)[-1]}"
    for prefix, form in _INPUT_FORMS:
        if column.startswith(prefix):
            return form.format(s=_surface_symbol(column.removeprefix(prefix)))
    if column in SYMBOLS:
        return SYMBOLS[column]
    unit = signal_unit(column)
    return column.removesuffix(f"_{unit}") if unit != "-" else column


def label_of(column: str) -> Label:
    """Return the :class:`Label` of a column: symbol, shown unit and scale."""
    unit, scale = _SHOWN.get(_si_unit(column), (_si_unit(column), 1.0))
    return Label(symbol(column), unit, scale)


def axis_label(column: str) -> str:
    """Return the axis text of a column, ``"φ [deg]"`` for ``phi_rad``."""
    return label_of(column).text


def display_scale(column: str) -> float:
    """Return the factor from a column's SI value to the value its axis shows."""
    return label_of(column).scale


def display_unit(column: str) -> str:
    """Return the unit a column's axis shows (``deg`` for radians)."""
    return label_of(column).unit
