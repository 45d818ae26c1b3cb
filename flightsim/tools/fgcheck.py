"""Cross-check of the project's linearisation against jsbsim's own ``FGLinearization``.

``FGLinearization`` works in JSBSim's units (ft, ft/s) and in normalised pilot commands through
the FCS. The project's FCS (generated from ``aircraft/f16/aircraft.yaml``) adds each normalised
pilot command times the surface's ``full_deflection`` to its physical command, so a ``DeCmd``
column divided by 0.4363 rad is a per-radian elevator column. Latitude and longitude rows and
columns are dropped (the project's model carries no geodetic position).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from flightsim.plants.base import F16, F16_SURFACES
from flightsim.plants.linearize import FULL_STATES, LAT_INPUTS, LAT_STATES, LON_INPUTS, LON_STATES
from flightsim.units import FT_TO_M

#: FGLinearization state name -> (project state name, factor from JSBSim unit to SI).
FG_STATES: dict[str, tuple[str, float]] = {
    "Vt": ("airspeed_mps", FT_TO_M), "Alpha": ("alpha_rad", 1.0), "Theta": ("theta_rad", 1.0),
    "Q": ("q_radps", 1.0), "Beta": ("beta_rad", 1.0), "Phi": ("phi_rad", 1.0),
    "P": ("p_radps", 1.0), "Psi": ("psi_rad", 1.0), "R": ("r_radps", 1.0),
    "Alt": ("alt_m", FT_TO_M),
}

#: FGLinearization's inputs (JSBSim's FGStateSpace), in its order, and the pilot command
#: property each perturbs.
FG_PILOT_COMMANDS: dict[str, str] = {
    "ThtlCmd": "fcs/throttle-cmd-norm", "DaCmd": "fcs/aileron-cmd-norm",
    "DeCmd": "fcs/elevator-cmd-norm", "DrCmd": "fcs/rudder-cmd-norm",
}

#: FGLinearization input -> (surface, physical deflection per unit of normalised command), from
#: the F-16's surfaces (``pilot_command``, ``full_deflection``).
FG_INPUTS: dict[str, tuple[str, float]] = {
    fg: (s.name, s.full_deflection)
    for fg, pilot in FG_PILOT_COMMANDS.items() for s in F16.surfaces if s.pilot_command == pilot
}

#: Entries smaller than this fraction of the largest entry in their matrix are compared in
#: absolute terms against that floor (relative error of near-zero entries means nothing).
RELATIVE_FLOOR = 1e-3


@dataclass(frozen=True)
class FGComparison:
    """Own linearisation against FGLinearization, both in the project's states and SI units.

    Attributes
    ----------
    A_fg, B_fg
        FGLinearization's matrices converted to :data:`flightsim.plants.linearize.FULL_STATES` and
        physical inputs.
    A_err, B_err
        Entry-wise ``|own - fg| / max(|fg|, floor)``.
    max_rel_error
        The largest error over the decoupled longitudinal and lateral blocks (the models the
        controllers are designed on).
    full_max_rel_error, full_worst_entry
        The largest error over the whole model and where it is. It sits in a lon/lat coupling
        entry that depends on the trim bank angle (e.g. ∂ḣ/∂β = −V sin φ cos θ), where
        FGLinearization's β perturbation also re-sets β in degrees as radians.
    """

    A_fg: np.ndarray
    B_fg: np.ndarray
    A_err: np.ndarray
    B_err: np.ndarray
    max_rel_error: float
    full_max_rel_error: float
    full_worst_entry: str


def convert(fg: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """Convert FGLinearization's ``A``, ``B`` to the project's states, inputs and SI units."""
    xs = [fg["x_names"].index(name) for name in FG_STATES]
    scale = np.array([factor for _, factor in FG_STATES.values()])
    order = [FULL_STATES.index(state) for state, _ in FG_STATES.values()]
    A_sub = fg["A"][np.ix_(xs, xs)] * scale[:, None] / scale[None, :]
    us = [fg["u_names"].index(name) for name in FG_INPUTS]
    per = np.array([k for _, k in FG_INPUTS.values()])
    B_sub = fg["B"][np.ix_(xs, us)] * scale[:, None] / per[None, :]
    n = len(FULL_STATES)
    A, B = np.zeros((n, n)), np.zeros((n, len(F16_SURFACES)))
    A[np.ix_(order, order)] = A_sub
    B[np.ix_(order, [F16_SURFACES.index(s) for s, _ in FG_INPUTS.values()])] = B_sub
    return A, B


def _rel(own: np.ndarray, ref: np.ndarray) -> np.ndarray:
    floor = RELATIVE_FLOOR * float(np.max(np.abs(ref)))
    return np.abs(own - ref) / np.maximum(np.abs(ref), floor)


def compare_with_fglinearization(prepared: Any) -> FGComparison:
    """Run FGLinearization on a prepared (trimmed) F-16 and compare with its own linearisation.

    Parameters
    ----------
    prepared
        A :class:`flightsim.plants.prepare.PreparedAircraft`; its plant is reset afterwards.
    """
    A_fg, B_fg = convert(prepared.plant.fg_linearization())
    full = prepared.linearization.full
    A_err, B_err = _rel(full.A, A_fg), _rel(full.B, B_fg)
    blocks = []
    for states, inputs in ((LON_STATES, LON_INPUTS), (LAT_STATES, LAT_INPUTS)):
        si = [FULL_STATES.index(x) for x in states]
        ui = [F16_SURFACES.index(u) for u in inputs]
        blocks += [A_err[np.ix_(si, si)].max(), B_err[np.ix_(si, ui)].max()]
    i, j = np.unravel_index(int(np.argmax(A_err)), A_err.shape)
    where = f"A[{FULL_STATES[i]}, {FULL_STATES[j]}]: own {full.A[i, j]:.4g}, fg {A_fg[i, j]:.4g}"
    return FGComparison(A_fg=A_fg, B_fg=B_fg, A_err=A_err, B_err=B_err,
                        max_rel_error=float(max(blocks)),
                        full_max_rel_error=float(max(A_err.max(), B_err.max())),
                        full_worst_entry=where)
