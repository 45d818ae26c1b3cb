"""Estimator ``observer_bank``: Walcott–Zak observer bank + moving-window FFT LOE (thesis §3.2)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from controllers.fdd import ObserverBankEstimator
from controllers.fdd.loe import BinChoice
from controllers.fdd.observer_bank import OthersInput, Readout, UpdateOrder
from flightsim.plants.models import LinearModel
from flightsim.scenario.fdd import EstimatorSpec, LOESignal, literal
from flightsim.scenario.fields import KeyPath, boolean, integer, number, sequence, weights
from flightsim.scenario.registry import ESTIMATORS, Kind

#: Longest FFT window and moving average, samples (the window is recomputed every step).
MAX_WINDOW = 4096
KEYS = ("epsilon", "ma_length", "fft_length", "min_amplitude", "bins", "gain_correction",
        "lag_samples", "update_order", "Q_w", "R_v", "L", "D", "others", "readout",
        "update_every")


@dataclass(frozen=True, kw_only=True)
class ObserverBankSpec(EstimatorSpec):
    """The observer bank's settings (``controllers.fdd.ObserverBankEstimator``).

    Attributes
    ----------
    epsilon
        Adaptation gain ε_i per model input (dimensionless, > 0).
    ma_length, fft_length
        Moving-average length M_v and FFT window M_v2, controller samples.
    min_amplitude
        Amplitude of U_i at its dominant bin below which f̂_i is held, per input, in the
        input's unit.
    bins
        ``"nonzero"`` (the DC bin never dominant) or ``"any"``.
    gain_correction
        Divide the ratio by the adaptive loop's gain at the bin.
    lag_samples
        Delay of U before it is paired with Û_f, samples: one whole number, or one (possibly
        fractional) number per input (the bank's group delay per actuator).
    update_order
        ``"input_first"`` or ``"simultaneous"`` (``ObserverBank``).
    Q_w, R_v
        Diagonals of the DARE weights of L (n and p values), None for I.
    L, D
        Given gains (n × p and m × p rows), None to compute them (thesis §5.2.1 prints its own).
    others
        What observer i assumes the other actuators deliver, ``"commanded"`` (the thesis's
        bank) or ``"estimated"`` (their Û_f).
    readout
        The Û_f a step returns, ``"current"`` (after Y[k], what eq. 58 needs in a closed loop)
        or ``"predicted"`` (Û_f[k] from measurements up to k−1).
    update_every
        Recompute the FFT ratio every this many samples (held in between).
    """

    epsilon: tuple[float, ...]
    ma_length: int = 8
    fft_length: int = 32
    min_amplitude: tuple[float, ...] = ()
    bins: BinChoice = "nonzero"
    gain_correction: bool = False
    lag_samples: int | tuple[float, ...] = 0
    update_order: UpdateOrder = "input_first"
    Q_w: tuple[float, ...] | None = None
    R_v: tuple[float, ...] | None = None
    L: tuple[tuple[float, ...], ...] | None = None
    D: tuple[tuple[float, ...], ...] | None = None
    others: OthersInput = "commanded"
    readout: Readout = "current"
    update_every: int = 1


def parse(m: Mapping[str, Any], at: KeyPath, states: Sequence[str], inputs: Sequence[str],
          common: dict[str, Any]) -> ObserverBankSpec:
    """Read the observer bank's keys of an estimator block."""
    fft_length = integer(m.get("fft_length", 32), at.key("fft_length"), ge=4,
                         lt=MAX_WINDOW + 1)
    amp_at = at.key("min_amplitude")
    amp_raw = m.get("min_amplitude", 1e-6)
    if isinstance(amp_raw, list):
        amplitude = weights(amp_raw, amp_at, inputs, positive=False)
    else:
        amplitude = (number(amp_raw, amp_at, ge=0.0),) * len(inputs)
    return ObserverBankSpec(
        **common,
        epsilon=weights(m["epsilon"], at.key("epsilon"), inputs, positive=True),
        ma_length=integer(m.get("ma_length", 8), at.key("ma_length"), ge=1, lt=MAX_WINDOW + 1),
        fft_length=fft_length,
        min_amplitude=amplitude,
        bins=cast(BinChoice, literal(m.get("bins", "nonzero"), at.key("bins"),
                                     ("nonzero", "any"))),
        gain_correction=boolean(m.get("gain_correction", False), at.key("gain_correction")),
        lag_samples=_lag(m.get("lag_samples", 0), at.key("lag_samples"), inputs, fft_length),
        update_order=cast(UpdateOrder, literal(m.get("update_order", "input_first"),
                                               at.key("update_order"),
                                               ("input_first", "simultaneous"))),
        Q_w=(weights(m["Q_w"], at.key("Q_w"), states, positive=False) if "Q_w" in m else None),
        R_v=(weights(m["R_v"], at.key("R_v"), states, positive=True) if "R_v" in m else None),
        L=_matrix(m["L"], at.key("L"), len(states), len(states)) if "L" in m else None,
        D=_matrix(m["D"], at.key("D"), len(inputs), len(states)) if "D" in m else None,
        others=cast(OthersInput, literal(m.get("others", "commanded"), at.key("others"),
                                         ("commanded", "estimated"))),
        readout=cast(Readout, literal(m.get("readout", "current"), at.key("readout"),
                                      ("current", "predicted"))),
        update_every=integer(m.get("update_every", 1), at.key("update_every"), ge=1,
                             lt=fft_length + 1),
    )


def _lag(value: Any, at: KeyPath, inputs: Sequence[str], fft_length: int
         ) -> int | tuple[float, ...]:
    if isinstance(value, list):
        lags = weights(value, at, inputs, positive=False)
        for i, v in enumerate(lags):
            if v >= fft_length:
                raise at.index(i).error(f"must be < fft_length = {fft_length}, got {v:g}")
        return lags
    return integer(value, at, ge=0, lt=fft_length)


def _matrix(value: Any, at: KeyPath, rows: int, cols: int) -> tuple[tuple[float, ...], ...]:
    items = sequence(value, at)
    if len(items) != rows:
        raise at.error(f"expected {rows} rows of {cols} numbers, got {len(items)} rows")
    out = []
    for i, row in enumerate(items):
        r = sequence(row, at.index(i))
        if len(r) != cols:
            raise at.index(i).error(f"expected {cols} numbers, got {len(r)}")
        out.append(tuple(number(v, at.index(i).index(j)) for j, v in enumerate(r)))
    return tuple(out)


def dump(e: ObserverBankSpec) -> dict[str, Any]:
    """Return the observer bank's keys."""
    out: dict[str, Any] = {
        "epsilon": list(e.epsilon), "ma_length": e.ma_length, "fft_length": e.fft_length,
        "min_amplitude": list(e.min_amplitude), "bins": e.bins,
        "gain_correction": e.gain_correction,
        "lag_samples": list(e.lag_samples) if isinstance(e.lag_samples, tuple) else e.lag_samples,
        "update_order": e.update_order, "others": e.others, "readout": e.readout,
        "update_every": e.update_every}
    for key in ("Q_w", "R_v"):
        if getattr(e, key) is not None:
            out[key] = list(getattr(e, key))
    for key in ("L", "D"):
        if getattr(e, key) is not None:
            out[key] = [list(row) for row in getattr(e, key)]
    return out


def build(spec: ObserverBankSpec, model: LinearModel, dt_s: float) -> ObserverBankEstimator:
    """Design the bank on ``model`` discretised at ``dt_s`` (all states measured)."""
    disc = model.discretize(dt_s)
    u0 = np.asarray(model.u0, dtype=float)
    offset = u0 if spec.loe_signal is LOESignal.ABSOLUTE else None
    return ObserverBankEstimator.design(
        disc.A, disc.B, np.eye(model.n_states), np.array(spec.epsilon),
        ma_length=spec.ma_length, fft_length=spec.fft_length,
        min_amplitude=np.array(spec.min_amplitude), gain_correction=spec.gain_correction,
        lag_samples=spec.lag_samples if isinstance(spec.lag_samples, int) else 0,
        u_lag_samples=(None if isinstance(spec.lag_samples, int)
                       else np.array(spec.lag_samples)),
        bins=spec.bins, input_offset=offset, update_order=spec.update_order,
        others=spec.others, readout=spec.readout, update_every=spec.update_every,
        L=None if spec.L is None else np.array(spec.L),
        D=None if spec.D is None else np.array(spec.D),
        Q_w=None if spec.Q_w is None else np.diag(spec.Q_w),
        R_v=None if spec.R_v is None else np.diag(spec.R_v))


ESTIMATORS.register(Kind(name="observer_bank", spec=ObserverBankSpec, parse=parse, dump=dump,
                         build=build, traits={"keys": KEYS, "required": ("epsilon",)}))
