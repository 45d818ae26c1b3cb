"""Fault-estimation metrics per fault step and actuator, from time histories.

A *fault step* is a sample where the true LOE changes (by more than ``step_tol``), a run of
consecutive changing samples (a ramp) counting as one step that ends at the ramp's last value;
its *segment* runs from that sample to the sample before the next step (or the end of the run).
Per step, with f_before the true LOE before it and Δ the change (to the value the step ends at):

- ``detection_delay_s``: time from the step to the first sample of the segment with
  ``|f̂ − f_before| > |Δ| / 2``; ``None`` when that never happens within the segment.
- ``settling_time_s``: time from the step to the first sample from which ``|f̂ − f_true| ≤ band``
  holds for every remaining sample of the segment; ``None`` when the segment ends outside the band.
- ``final_error``: mean of ``f̂ − f_true`` (signed) over the last ``final_window_s`` of the
  segment, samples with t in (t_last − final_window_s, t_last]: the error the estimate settles to.

``false_alarm``: some sample at least ``false_alarm_after_s`` after the start, while the actuator is
still healthy (before its first step, f_true = 0, and before ``healthy_until_s``: a fault of
another kind, e.g. a stuck surface, ends the healthy part without changing f_true), has
``f̂ < false_alarm_threshold``. In a fault-free run that is every sample after the first 2 s.

The result has the run-summary shape ``{"steps": [{"t_s", "true_loe", "detection_delay_s",
"settling_time_s", "final_error"}], "false_alarm": bool}`` with plain Python floats and None.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt


def fault_step_indices(f_true: npt.ArrayLike, *, step_tol: float = 1e-9) -> list[int]:
    """Return the sample indices where the true LOE changes by more than ``step_tol``."""
    f = np.asarray(f_true, dtype=float).reshape(-1)
    return [int(j) + 1 for j in np.flatnonzero(np.abs(np.diff(f)) > step_tol)]


def loe_metrics(
    t_s: npt.ArrayLike,
    f_true: npt.ArrayLike,
    f_hat: npt.ArrayLike,
    *,
    band: float = 0.05,
    final_window_s: float = 1.0,
    false_alarm_threshold: float = -0.05,
    false_alarm_after_s: float = 2.0,
    step_tol: float = 1e-9,
    healthy_until_s: float | None = None,
) -> dict[str, Any]:
    """Return the metrics of one actuator (see the module docstring).

    Parameters
    ----------
    t_s
        Sample times in seconds (N,), increasing.
    f_true, f_hat
        True and estimated LOE (N,), in [−1, 0].
    band
        Half-width of the settling band, in LOE units.
    final_window_s
        Length in seconds of the end-of-segment window of ``final_error``.
    false_alarm_threshold
        An estimate below this while healthy is a false alarm.
    false_alarm_after_s
        Seconds from the start before false alarms count.
    step_tol
        Smallest change of ``f_true`` that counts as a step.
    healthy_until_s
        Time (s) a fault that is not a loss of effectiveness starts, or None: false alarms are
        not counted from then on.

    Returns
    -------
    dict
        ``{"steps": [...], "false_alarm": bool}``.
    """
    t = np.asarray(t_s, dtype=float).reshape(-1)
    truth = np.asarray(f_true, dtype=float).reshape(-1)
    est = np.asarray(f_hat, dtype=float).reshape(-1)
    if not (t.shape == truth.shape == est.shape):
        raise ValueError(f"t_s {t.shape}, f_true {truth.shape} and f_hat {est.shape} differ")
    if t.size and np.any(np.diff(t) <= 0.0):
        raise ValueError("t_s must be strictly increasing")
    changes = fault_step_indices(truth, step_tol=step_tol)
    # a ramp changes at every sample: one step from its first change to its last
    groups: list[tuple[int, int]] = []
    for j in changes:
        if groups and j == groups[-1][1] + 1:
            groups[-1] = (groups[-1][0], j)
        else:
            groups.append((j, j))
    starts = [first for first, _ in groups]
    ends = [*starts[1:], t.size] if starts else []
    steps = []
    for (start, last), end in zip(groups, ends, strict=True):
        before, after = truth[start - 1], truth[last]
        seg_t, seg_est, seg_true = t[start:end], est[start:end], truth[start:end]
        detected = np.flatnonzero(np.abs(seg_est - before) > 0.5 * abs(after - before))
        delay = float(seg_t[detected[0]] - t[start]) if detected.size else None
        outside = np.flatnonzero(np.abs(seg_est - seg_true) > band)
        if not outside.size:
            settling: float | None = 0.0
        elif outside[-1] == seg_t.size - 1:
            settling = None
        else:
            settling = float(seg_t[outside[-1] + 1] - t[start])
        final = seg_t > seg_t[-1] - final_window_s
        steps.append({
            "t_s": float(t[start]),
            "true_loe": float(after),
            "detection_delay_s": delay,
            "settling_time_s": settling,
            "final_error": float(np.mean(seg_est[final] - seg_true[final])),
        })
    healthy_until = starts[0] if starts else t.size
    if healthy_until_s is not None:
        healthy_until = min(healthy_until, int(np.searchsorted(t, healthy_until_s)))
    watch = slice(0, healthy_until)
    counted = ((t[watch] >= t[0] + false_alarm_after_s) & (truth[watch] == 0.0)
               if t.size else np.zeros(0, dtype=bool))
    false_alarm = bool(np.any(est[watch][counted] < false_alarm_threshold))
    return {"steps": steps, "false_alarm": false_alarm}


def fault_estimation_summary(
    t_s: npt.ArrayLike,
    f_true: npt.ArrayLike,
    f_hat: npt.ArrayLike,
    names: Sequence[str],
    healthy_until_s: Mapping[str, float] | None = None,
    **settings: Any,
) -> dict[str, dict[str, Any]]:
    """Return :func:`loe_metrics` for every actuator, keyed by surface name.

    Parameters
    ----------
    t_s
        Sample times in seconds (N,).
    f_true, f_hat
        True and estimated LOE, (N, m) arrays.
    names
        The m surface names (``"throttle"``, ``"elevator"``).
    healthy_until_s
        Per surface, when a fault that is not a loss of effectiveness starts (see
        :func:`loe_metrics`); surfaces not in it have none.
    **settings
        Keyword arguments of :func:`loe_metrics`.

    Returns
    -------
    dict
        ``{"<surface>": {"steps": [...], "false_alarm": bool}}``, the run summary's
        ``"fault_estimation"`` entry.
    """
    truth = np.atleast_2d(np.asarray(f_true, dtype=float))
    est = np.atleast_2d(np.asarray(f_hat, dtype=float))
    if truth.shape != est.shape or truth.shape[1] != len(names):
        raise ValueError(f"f_true {truth.shape} and f_hat {est.shape} must both be "
                         f"(N, {len(names)}) for names {list(names)}")
    until = healthy_until_s or {}
    return {name: loe_metrics(t_s, truth[:, i], est[:, i], healthy_until_s=until.get(name),
                              **settings)
            for i, name in enumerate(names)}


#: The declared type that isolates each true fault kind (``flightsim.sim.faults.FAULT_CODES``):
#: a ramp is a loss of effectiveness; a floating surface (effectiveness 0) is also an LOE of −1.
ISOLATING_TYPES: dict[str, tuple[str, ...]] = {
    "loe": ("loe",), "ramp": ("loe",), "floating": ("floating", "loe"), "stuck": ("stuck",),
    "hard_over": ("hard_over",)}


def decision_metrics(t_s: npt.ArrayLike, declared: npt.ArrayLike, fault_onset_s: float | None,
                     fault_type: str | None, *, codes: Mapping[str, int],
                     known: npt.ArrayLike | None = None) -> dict[str, Any]:
    """Return the fault-decision metrics of one actuator from its declared-type time history.

    Parameters
    ----------
    t_s
        Sample times (N,), seconds.
    declared
        Declared type code at each sample (N,), 0 before a declaration (``codes``' values).
    fault_onset_s, fault_type
        The true fault's onset and kind (a key of :data:`ISOLATING_TYPES`), or None for a
        healthy actuator.
    codes
        Type name → code (``controllers.fdd.decision.DECISION_CODES``).
    known
        Optional (N,) bool: whether the LOE estimate was known (confidence > 0) at each sample.

    Returns
    -------
    dict
        ``declared_at_s`` (first declaration, None), ``type`` (the final declared type, None),
        ``fault_t_s``, ``true_type``, ``isolated`` (declared at or after the onset with a type
        that isolates the true kind), ``detection_delay_s`` (declaration − onset; None unless
        declared after the onset), ``false_alarms`` (1 for a declaration before the onset or on
        a healthy actuator, else 0; a declaration latches, so at most one per flight),
        ``missed`` (1 for a fault never declared after its onset, else 0), ``known_share``
        (share of the samples with a known estimate; None without ``known``).
    """
    t = np.asarray(t_s, dtype=float).reshape(-1)
    code = np.asarray(declared, dtype=float).reshape(-1)
    names = {v: k for k, v in codes.items()}
    hit = np.flatnonzero(code != 0)
    declared_at = float(t[hit[0]]) if hit.size else None
    final = names.get(int(code[-1])) if code.size and code[-1] != 0 else None
    early = declared_at is not None and (fault_onset_s is None
                                         or declared_at < fault_onset_s - 1e-9)
    after = declared_at is not None and not early and fault_onset_s is not None
    isolated = bool(after and fault_type is not None
                    and final in ISOLATING_TYPES.get(fault_type, ()))
    return {
        "declared_at_s": declared_at, "type": final, "fault_t_s": fault_onset_s,
        "true_type": fault_type, "isolated": isolated,
        "detection_delay_s": (declared_at - fault_onset_s
                              if after and declared_at is not None
                              and fault_onset_s is not None else None),
        "false_alarms": int(early), "missed": int(fault_onset_s is not None and not after),
        "known_share": (None if known is None or not np.size(known)
                        else float(np.mean(np.asarray(known, dtype=bool)))),
    }
