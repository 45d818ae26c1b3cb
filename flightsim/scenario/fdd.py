"""A loop's fault-diagnosis keys: ``estimator``, ``reconfiguration``, ``excitation``.

They sit in an MPC loop's block beside its weights. The estimator block's ``type`` picks an
estimator kind (``flightsim/scenario/estimators/``); ``docs/scenarios.md`` documents the YAML.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, cast

from controllers.fdd import Reconfiguration
from flightsim.scenario.fields import (
    KeyPath,
    choice,
    integer,
    mapping,
    name_in,
    names_list,
    number,
    one_of,
    sequence,
)
from flightsim.scenario.registry import ESTIMATORS

#: Loop-block keys handled here.
FDD_KEYS = ("estimator", "reconfiguration", "reconfigure_inputs", "excitation")
RECONFIGURATIONS: tuple[Reconfiguration, ...] = ("off", "eq58", "eq58_loe", "scaled")
#: Keys every estimator block has.
ESTIMATOR_COMMON = ("type", "feed", "loe_signal", "input_delay_samples")


class StateFeed(StrEnum):
    """Which state the control law sees."""

    ESTIMATE = "estimate"
    """The estimator's x̂ (thesis: the observers feed the MPC)."""
    MEASUREMENT = "measurement"
    """The measured state (the estimator only diagnoses)."""


class LOESignal(StrEnum):
    """What the LOE estimate compares."""

    DEVIATION = "deviation"
    """Deviations from trim, U and Û_f (the linear model's B (I + diag f) U)."""
    ABSOLUTE = "absolute"
    """Absolute deflections u₀ + U and u₀ + Û_f (a LOE that scales the whole deflection)."""


@dataclass(frozen=True, kw_only=True)
class EstimatorSpec:
    """What every estimator kind has; each kind derives its own spec from this one.

    The estimator runs every controller step on the loop's linear model discretised at the
    controller's ``dt_s``, with C = I (all the loop's states measured, as deviations from trim).

    Attributes
    ----------
    type
        The estimator kind's registered name.
    feed
        Which state the control law sees.
    loe_signal
        What the LOE estimate compares (deviations or absolute deflections).
    input_delay_samples
        Samples by which the input given to the estimator (and paired with Û_f in eq. 58) lags
        the applied one; None (``auto``): the plant's input latency (JSBSim one frame, the
        linear plant none).
    """

    type: str
    feed: StateFeed = StateFeed.ESTIMATE
    loe_signal: LOESignal = LOESignal.DEVIATION
    input_delay_samples: int | None = None


@dataclass(frozen=True)
class ExcitationSpec:
    """A sinusoidal dither added to one input's command (persistent excitation for the LOE FFT).

    Attributes
    ----------
    input
        Model input name.
    amplitude
        Amplitude, in the input's unit (rad for surfaces).
    frequency_hz
        Frequency, Hz.
    """

    input: str
    amplitude: float
    frequency_hz: float


@dataclass(frozen=True)
class LoopFDDSpec:
    """The fault-diagnosis settings of one MPC loop.

    Attributes
    ----------
    estimator
        The estimator, or None (the law sees the measured state; no LOE estimate).
    reconfiguration
        Efficient MPC only: ``"off"``, ``"eq58"`` (u_unc + u_prev − Û_f, thesis eq. 58),
        ``"eq58_loe"`` (u_unc − f̂ u_prev) or ``"scaled"`` (u_unc / (1 + f̂)), applied to the
        unconstrained optimum before the constraints.
    excitation
        Dithers added to the law's command (before the actuator clip).
    reconfigure_inputs
        The model inputs the reconfiguration acts on (empty: all of them).
    """

    estimator: EstimatorSpec | None = None
    reconfiguration: Reconfiguration = "off"
    excitation: tuple[ExcitationSpec, ...] = ()
    reconfigure_inputs: tuple[str, ...] = ()

    @property
    def active(self) -> bool:
        """Whether the loop has an estimator, a reconfiguration or a dither."""
        return (self.estimator is not None or self.reconfiguration != "off"
                or bool(self.excitation))


def parse_loop_fdd(m: Mapping[str, Any], at: KeyPath, *, states: Sequence[str],
                   inputs: Sequence[str], efficient: bool) -> LoopFDDSpec:
    """Return a loop's fault-diagnosis settings from its block ``m`` (keys :data:`FDD_KEYS`)."""
    estimator = None
    if "estimator" in m:
        estimator = _estimator(m["estimator"], at.key("estimator"), states, inputs)
    reconf_at = at.key("reconfiguration")
    reconf = cast(Reconfiguration, literal(m.get("reconfiguration", "off"), reconf_at,
                                           RECONFIGURATIONS))
    if reconf != "off":
        if not efficient:
            raise reconf_at.error("reconfiguration (eq. 58) applies to the efficient MPC; the "
                                  "integral-action MPC's incremental input absorbs a loss of "
                                  "effectiveness itself (thesis §5.2.3): use off")
        if estimator is None:
            raise reconf_at.error(f"{reconf} needs the loop's estimator (Û_f, f̂); add an "
                                  "estimator block or use off")
    excitation = tuple(_excitation(item, at.key("excitation").index(i), inputs)
                       for i, item in enumerate(sequence(m.get("excitation", []),
                                                         at.key("excitation"))))
    chosen: tuple[str, ...] = ()
    if "reconfigure_inputs" in m:
        r_at = at.key("reconfigure_inputs")
        if reconf == "off":
            raise r_at.error("needs a reconfiguration other than off")
        chosen = names_list(m["reconfigure_inputs"], r_at, inputs, "loop input", min_len=1)
    return LoopFDDSpec(estimator=estimator, reconfiguration=reconf, excitation=excitation,
                       reconfigure_inputs=chosen)


def _estimator(value: Any, at: KeyPath, states: Sequence[str], inputs: Sequence[str]
               ) -> EstimatorSpec:
    own_keys = tuple(k for name in ESTIMATORS.names()
                     for k in ESTIMATORS[name].traits["keys"])
    kind_raw = mapping(value, at, ("type",), ESTIMATOR_COMMON[1:] + own_keys)["type"]
    names = list(ESTIMATORS.names())
    if kind_raw not in names:
        raise at.key("type").error(one_of(str(kind_raw), names))
    kind = ESTIMATORS[kind_raw]
    required = kind.traits["required"]
    m = mapping(value, at, ("type", *required), ESTIMATOR_COMMON[1:] + tuple(
        k for k in kind.traits["keys"] if k not in required))
    common: dict[str, Any] = {
        "type": kind.name,
        "feed": choice(m.get("feed", StateFeed.ESTIMATE.value), at.key("feed"), StateFeed),
        "loe_signal": choice(m.get("loe_signal", LOESignal.DEVIATION.value),
                             at.key("loe_signal"), LOESignal),
        "input_delay_samples": _delay(m.get("input_delay_samples", "auto"),
                                      at.key("input_delay_samples")),
    }
    spec: EstimatorSpec = kind.parse(m, at, states, inputs, common)
    return spec


def dump_estimator(e: EstimatorSpec) -> dict[str, Any]:
    """Return an estimator block (its kind's keys after the common ones)."""
    out: dict[str, Any] = {"type": e.type, "feed": e.feed.value, "loe_signal": e.loe_signal.value,
                           "input_delay_samples": ("auto" if e.input_delay_samples is None
                                                   else e.input_delay_samples)}
    out.update(ESTIMATORS[e.type].dump(e))
    return out


def dump_loop_fdd(f: LoopFDDSpec) -> dict[str, Any]:
    """Return the fault-diagnosis keys of a loop block."""
    out: dict[str, Any] = {"reconfiguration": f.reconfiguration}
    if f.reconfigure_inputs:
        out["reconfigure_inputs"] = list(f.reconfigure_inputs)
    if f.excitation:
        out["excitation"] = [{"input": e.input, "amplitude": e.amplitude,
                              "frequency_hz": e.frequency_hz} for e in f.excitation]
    if f.estimator is not None:
        out["estimator"] = dump_estimator(f.estimator)
    return out


def _delay(value: Any, at: KeyPath) -> int | None:
    if value == "auto":
        return None
    if isinstance(value, str):
        raise at.error(f"expected auto or an integer 0 … 99, got {value!r}")
    return integer(value, at, ge=0, lt=100)


def literal(value: Any, at: KeyPath, options: tuple[str, ...]) -> str:
    """Check a string that must be one of ``options``."""
    if not isinstance(value, str) or value not in options:
        raise at.error(f"{value!r}: {one_of(str(value), options)}")
    return value


def _excitation(value: Any, at: KeyPath, inputs: Sequence[str]) -> ExcitationSpec:
    m = mapping(value, at, ("input", "amplitude", "frequency_hz"))
    return ExcitationSpec(
        input=name_in(m["input"], at.key("input"), inputs, "loop input"),
        amplitude=number(m["amplitude"], at.key("amplitude"), gt=0.0, le=1.0),
        frequency_hz=number(m["frequency_hz"], at.key("frequency_hz"), gt=0.0, le=50.0,
                            unit="Hz"),
    )
