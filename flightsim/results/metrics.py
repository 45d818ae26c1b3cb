"""Step-response metrics from a time history: overshoot, peak, settling, steady-state error.

A *step* is a change of a CV's piecewise-constant setpoint at ``t_step_s`` from ``sp_before`` to
``sp_after``; its *window* runs from the step to the CV's next setpoint change (or the end of the
run). Inside the window, with y₀ the response at the step and y_f its value at the end:

* ``overshoot_pct``: how far the response goes beyond the **setpoint**, in per cent of the
  setpoint step: 100 · max(0, maxₜ s·(y − sp_after)) / |sp_after − sp_before|, s = sign of the
  step. This is what a tracking plot shows (response against setpoint, thesis Figs. 5.1, 5.4);
  a response that never reaches its setpoint has none.
* ``overshoot_final_pct``: how far it goes beyond its own **final value** (MATLAB's
  ``stepinfo``): 100 · max(0, maxₜ s_f·(y − y_f)) / |y_f − y₀|, s_f = sign(y_f − y₀); the
  useful number when a controller without integral action leaves a steady-state offset. None
  when the response did not move (|y_f − y₀| ≤ 1e-12).
* ``settling_time_s``: time after the step after which |y − y_f| stays within ``band`` (2 %) of
  |y_f − y₀|; None when the response did not move. It is measured against y_f, so it is only
  meaningful when the window is long enough for the response to settle.
* ``steady_state_error``: sp_after − y_f, in the CV's unit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

#: Settling band, fraction of the response's change (stepinfo's default 2 %).
SETTLING_BAND = 0.02
#: A response that changes by less than this (CV units) "did not move".
MOVE_EPS = 1e-12


@dataclass(frozen=True)
class StepMetrics:
    """Metrics of one step response (see the module docstring for the definitions).

    Attributes
    ----------
    t_step_s, t_end_s
        Window of the step, seconds.
    setpoint_from, setpoint_to
        Setpoint before and after the step (CV unit; deviation or absolute, as given).
    initial, final, peak
        Response at the step, at the end of the window, and its extreme value in the direction
        of the step (CV unit).
    peak_time_s
        Time of the peak after the step, seconds.
    overshoot_pct
        Beyond the setpoint, per cent of the setpoint step.
    overshoot_final_pct
        Beyond the final value, per cent of the response's change (None: it did not move).
    settling_time_s
        Into the 2 % band about the final value, seconds after the step (None: it did not move).
    steady_state_error
        ``setpoint_to − final`` (CV unit).
    """

    t_step_s: float
    t_end_s: float
    setpoint_from: float
    setpoint_to: float
    initial: float
    final: float
    peak: float
    peak_time_s: float
    overshoot_pct: float
    overshoot_final_pct: float | None
    settling_time_s: float | None
    steady_state_error: float

    def to_json(self) -> dict[str, Any]:
        """Return the metrics as a JSON-ready mapping, in field order."""
        return asdict(self)

    @classmethod
    def from_json(cls, entry: Mapping[str, Any]) -> StepMetrics:
        """Read the metrics back from :meth:`to_json`'s mapping.

        Raises
        ------
        ValueError
            When the keys are not exactly the field names.
        """
        names = [f.name for f in fields(cls)]
        if set(entry) != set(names):
            raise ValueError(f"StepMetrics needs the keys {names}, got {list(entry)}")
        return cls(**{name: entry[name] for name in names})


def step_metrics(t_s: np.ndarray, y: np.ndarray, *, t_step_s: float, setpoint_from: float,
                 setpoint_to: float, t_end_s: float | None = None,
                 band: float = SETTLING_BAND) -> StepMetrics:
    """Return the metrics of the response ``y(t_s)`` to a setpoint step at ``t_step_s``.

    Parameters
    ----------
    t_s
        Sample times, seconds, increasing.
    y
        The CV, same length (CV unit).
    t_step_s
        Time of the step, seconds.
    setpoint_from, setpoint_to
        Setpoint before and after the step; they must differ.
    t_end_s
        End of the window (exclusive unless it is the last sample); default the end of ``t_s``.
    band
        Settling band as a fraction of the response's change.

    Raises
    ------
    ValueError
        When the setpoint does not change or the window holds fewer than two samples.
    """
    step = setpoint_to - setpoint_from
    if step == 0.0:
        raise ValueError("the setpoint does not change: no step response to measure")
    t = np.asarray(t_s, dtype=float)
    end = t[-1] if t_end_s is None else t_end_s
    eps = 1e-9
    inside = t >= t_step_s - eps
    if end < t[-1] - eps:  # the window closes before the last sample: the next step's own
        inside &= t < end - eps
    tw, yw = t[inside], np.asarray(y, dtype=float)[inside]
    if tw.size < 2:
        raise ValueError(f"the window {t_step_s:g}..{end:g} s holds fewer than two samples")
    y0, yf = float(yw[0]), float(yw[-1])
    sign = np.sign(step)
    k = int(np.argmax(sign * yw))
    overshoot = 100.0 * max(0.0, float(np.max(sign * (yw - setpoint_to)))) / float(abs(step))
    change = yf - y0
    over_final: float | None = None
    settling: float | None = None
    if abs(change) > MOVE_EPS:
        s_f = np.sign(change)
        over_final = 100.0 * max(0.0, float(np.max(s_f * (yw - yf)))) / abs(change)
        outside = np.flatnonzero(np.abs(yw - yf) > band * abs(change))
        # y_f is the last sample, so the last sample outside the band is never the last one
        settling = 0.0 if outside.size == 0 else float(tw[outside[-1] + 1] - tw[0])
    return StepMetrics(
        t_step_s=float(tw[0]), t_end_s=float(end), setpoint_from=float(setpoint_from),
        setpoint_to=float(setpoint_to), initial=y0, final=yf, peak=float(yw[k]),
        peak_time_s=float(tw[k] - tw[0]), overshoot_pct=overshoot,
        overshoot_final_pct=over_final, settling_time_s=settling,
        steady_state_error=float(setpoint_to - yf))


def schedule_steps(steps: tuple[tuple[float, float], ...], duration_s: float
                   ) -> list[tuple[float, float, float, float]]:
    """Return ``(t_step, t_end, from, to)`` for each change of a piecewise-constant schedule.

    The schedule is 0 before its first entry; entries that do not change the value are skipped
    and their window merges into the previous step's.
    """
    changes: list[tuple[float, float, float]] = []
    value = 0.0
    for t, v in steps:
        if v != value:
            changes.append((t, value, v))
            value = v
    out = []
    for i, (t, before, after) in enumerate(changes):
        t_end = changes[i + 1][0] if i + 1 < len(changes) else duration_s
        out.append((t, t_end, before, after))
    return out
