"""A loop's fault-diagnosis keys: ``estimator``, ``reconfiguration``, ``excitation``, ``decisions``.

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
    boolean,
    choice,
    integer,
    mapping,
    name_in,
    names_list,
    number,
    one_of,
    quote,
    sequence,
)
from flightsim.scenario.registry import ESTIMATORS

#: Loop-block keys handled here.
FDD_KEYS = ("estimator", "reconfiguration", "reconfigure_inputs", "excitation", "decisions")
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


class ReconfigureWhen(StrEnum):
    """When the reconfiguration acts on an input."""

    ALWAYS = "always"
    """From the start, on every ``reconfigure_inputs`` input (as without decisions)."""
    DECLARED = "declared"
    """Only once a loss of effectiveness has been declared on the input."""


@dataclass(frozen=True)
class DecisionsSpec:
    """Fault decisions on the observer bank's LOE window fit (``controllers.fdd.decision``).

    Attributes
    ----------
    false_alarms_per_h
        Target false declarations per flight hour and actuator; the CUSUM threshold is
        h = ln(ARL₀) with ARL₀ = 3600 / (rate · interval_s) updates.
    min_loss
        Smallest loss of effectiveness worth declaring, δ (LOE units).
    sigma_floor
        Floor on the noise of the window gain ĝ, σ (LOE units).
    max_residual
        Largest window-fit residual ρ of a usable sample, and the confidence scale of
        ``loe_conf_<input>`` (LOE units).
    interval_s
        Seconds between two CUSUM updates (rounded to controller steps).
    position_tolerance
        Fraction of each input's travel (max − min) within which two effective deflections
        count as equal (floating; stuck against hard-over).
    start_s
        No decision sample before this time (the observers' start-up), seconds.
    exclusive
        One declaration per loop (the other observers then assume the declared surface's
        command, so their estimates are no evidence).
    memory_s
        The motion test (a surface holding still while its command moves) runs only within
        this many seconds of the surface's last known-healthy window, seconds.
    calibrate_s
        Seconds from ``start_s`` in which the decider measures each input's healthy noise
        RMS(1 − ĝ) and declares nothing (0: none); an input whose noise reaches
        ``min_loss`` / 2 is never watched (``too_noisy``).
    reconfigure
        When the reconfiguration acts (``always``, or on an input after a fault is
        ``declared`` on it).
    watch
        The loop inputs the decider watches (empty: all); the others are never declared and
        their f̂ reads ``not_watched``.
    position_monitor
        Also compare each surface's measured position (the ``sensors`` block's ``actuators``
        noise) with the command it was given: frozen surfaces (``stuck``, ``hard_over``) are
        then declared by this actuator monitor alone
        (``controllers.fdd.actuator_monitor``).
    valid_within
        ``(plant signal, largest |deviation from trim|)`` pairs (signal units): while a measured
        signal is farther from its trim value the loop's models are not trusted, the window
        fit's statistics are held and its f̂ reads ``off_model`` (empty: always trusted).
    """

    false_alarms_per_h: float = 0.01
    min_loss: float = 0.2
    sigma_floor: float = 0.02
    max_residual: float = 0.2
    interval_s: float = 0.4
    position_tolerance: float = 0.02
    start_s: float = 10.0
    exclusive: bool = True
    memory_s: float = 5.0
    calibrate_s: float = 0.0
    reconfigure: ReconfigureWhen = ReconfigureWhen.ALWAYS
    watch: tuple[str, ...] = ()
    position_monitor: bool = False
    valid_within: tuple[tuple[str, float], ...] = ()


DECISION_KEYS = ("false_alarms_per_h", "min_loss", "sigma_floor", "max_residual", "interval_s",
                 "position_tolerance", "start_s", "exclusive", "memory_s", "calibrate_s",
                 "reconfigure", "watch", "position_monitor", "valid_within")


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
    decisions
        Fault decisions (``observer_bank`` estimator only), or None.
    """

    estimator: EstimatorSpec | None = None
    reconfiguration: Reconfiguration = "off"
    excitation: tuple[ExcitationSpec, ...] = ()
    reconfigure_inputs: tuple[str, ...] = ()
    decisions: DecisionsSpec | None = None

    @property
    def active(self) -> bool:
        """Whether the loop has an estimator, a reconfiguration or a dither."""
        return (self.estimator is not None or self.reconfiguration != "off"
                or bool(self.excitation))


def parse_loop_fdd(m: Mapping[str, Any], at: KeyPath, *, states: Sequence[str],
                   inputs: Sequence[str], efficient: bool, signals: Sequence[str] = ()
                   ) -> LoopFDDSpec:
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
    decisions = None
    if "decisions" in m:
        d_at = at.key("decisions")
        if estimator is None or estimator.type != "observer_bank":
            raise d_at.error("needs an observer_bank estimator (its LOE window fit)")
        decisions = _decisions(m["decisions"], d_at, inputs, signals or states)
        if decisions.reconfigure is ReconfigureWhen.DECLARED and reconf == "off":
            raise d_at.key("reconfigure").error("declared needs a reconfiguration other than off")
    return LoopFDDSpec(estimator=estimator, reconfiguration=reconf, excitation=excitation,
                       reconfigure_inputs=chosen, decisions=decisions)


def _decisions(value: Any, at: KeyPath, inputs: Sequence[str], signals: Sequence[str]
               ) -> DecisionsSpec:
    m = mapping(value, at, (), DECISION_KEYS)
    v_at = at.key("valid_within")
    within = mapping(m.get("valid_within", {}), v_at, (), tuple(signals))
    valid = tuple((name, number(within[name], v_at.key(name), gt=0.0))
                  for name in signals if name in within)
    d = DecisionsSpec()
    watch: tuple[str, ...] = ()
    if "watch" in m:
        watch = names_list(m["watch"], at.key("watch"), inputs, "loop input", min_len=1)
    return DecisionsSpec(
        false_alarms_per_h=number(m.get("false_alarms_per_h", d.false_alarms_per_h),
                                  at.key("false_alarms_per_h"), gt=0.0, le=3600.0),
        min_loss=number(m.get("min_loss", d.min_loss), at.key("min_loss"), gt=0.0, le=1.0),
        sigma_floor=number(m.get("sigma_floor", d.sigma_floor), at.key("sigma_floor"), gt=0.0,
                           le=1.0),
        max_residual=number(m.get("max_residual", d.max_residual), at.key("max_residual"),
                            gt=0.0, le=10.0),
        interval_s=number(m.get("interval_s", d.interval_s), at.key("interval_s"), gt=0.0,
                          le=60.0, unit="s"),
        position_tolerance=number(m.get("position_tolerance", d.position_tolerance),
                                  at.key("position_tolerance"), ge=0.0, le=1.0),
        start_s=number(m.get("start_s", d.start_s), at.key("start_s"), ge=0.0, unit="s"),
        exclusive=boolean(m.get("exclusive", d.exclusive), at.key("exclusive")),
        memory_s=number(m.get("memory_s", d.memory_s), at.key("memory_s"), ge=0.0, unit="s"),
        calibrate_s=number(m.get("calibrate_s", d.calibrate_s), at.key("calibrate_s"), ge=0.0,
                           unit="s"),
        reconfigure=choice(m.get("reconfigure", d.reconfigure.value), at.key("reconfigure"),
                           ReconfigureWhen),
        watch=watch,
        position_monitor=boolean(m.get("position_monitor", d.position_monitor),
                                 at.key("position_monitor")),
        valid_within=valid,
    )


def dump_decisions(d: DecisionsSpec) -> dict[str, Any]:
    """Return a ``decisions`` block."""
    return {"false_alarms_per_h": d.false_alarms_per_h, "min_loss": d.min_loss,
            "sigma_floor": d.sigma_floor, "max_residual": d.max_residual,
            "interval_s": d.interval_s, "position_tolerance": d.position_tolerance,
            "start_s": d.start_s, "exclusive": d.exclusive, "memory_s": d.memory_s,
            "calibrate_s": d.calibrate_s,
            "reconfigure": d.reconfigure.value, **({"watch": list(d.watch)} if d.watch else {}),
            **({"position_monitor": True} if d.position_monitor else {}),
            **({"valid_within": dict(d.valid_within)} if d.valid_within else {})}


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
    if f.decisions is not None:
        out["decisions"] = dump_decisions(f.decisions)
    return out


def _delay(value: Any, at: KeyPath) -> int | None:
    if value == "auto":
        return None
    if isinstance(value, str):
        raise at.error(f"expected auto or an integer 0 … 99, got {quote(value)}")
    return integer(value, at, ge=0, lt=100)


def literal(value: Any, at: KeyPath, options: tuple[str, ...]) -> str:
    """Check a string that must be one of ``options``."""
    if not isinstance(value, str) or value not in options:
        raise at.error(f"{quote(value)}: {one_of(str(value), options)}")
    return value


def _excitation(value: Any, at: KeyPath, inputs: Sequence[str]) -> ExcitationSpec:
    m = mapping(value, at, ("input", "amplitude", "frequency_hz"))
    return ExcitationSpec(
        input=name_in(m["input"], at.key("input"), inputs, "loop input"),
        amplitude=number(m["amplitude"], at.key("amplitude"), gt=0.0, le=1.0),
        frequency_hz=number(m["frequency_hz"], at.key("frequency_hz"), gt=0.0, le=50.0,
                            unit="Hz"),
    )
