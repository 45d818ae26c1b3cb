"""Validation of a loop's fault-diagnosis keys and of the scenario's ``guidance`` block.

The loop keys (``estimator``, ``reconfiguration``, ``excitation``) sit in an MPC loop's block
beside its weights; see :mod:`flightsim.scenario.schema_fdd` for what each one means and
``docs/scenarios.md`` for the YAML.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, cast

from controllers.fdd import Reconfiguration
from controllers.fdd.loe import BinChoice
from controllers.fdd.observer_bank import OthersInput, Readout, UpdateOrder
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
    sequence,
    string,
    weights,
)
from flightsim.scenario.schema_fdd import (
    EstimatorSpec,
    EstimatorType,
    ExcitationSpec,
    GuidanceSpec,
    LOESignal,
    LoopFDDSpec,
    StateFeed,
    TrajectoryKind,
)

#: Loop-block keys handled here.
FDD_KEYS = ("estimator", "reconfiguration", "reconfigure_inputs", "excitation")
RECONFIGURATIONS: tuple[Reconfiguration, ...] = ("off", "eq58", "eq58_loe", "scaled")

_COMMON = ("type", "feed", "loe_signal", "input_delay_samples")
_BANK = ("epsilon", "ma_length", "fft_length", "min_amplitude", "bins", "gain_correction",
         "lag_samples", "update_order", "Q_w", "R_v", "L", "D", "others", "readout",
         "update_every")
_TSKF = ("Q_x", "Q_f", "R", "forgetting")
#: Longest FFT window and moving average, samples (the window is recomputed every step).
MAX_WINDOW = 4096


def parse_loop_fdd(m: Mapping[str, Any], at: KeyPath, *, states: Sequence[str],
                   inputs: Sequence[str], efficient: bool) -> LoopFDDSpec:
    """Return a loop's fault-diagnosis settings from its block ``m`` (keys :data:`FDD_KEYS`)."""
    estimator = None
    if "estimator" in m:
        estimator = _estimator(m["estimator"], at.key("estimator"), states, inputs)
    reconf_at = at.key("reconfiguration")
    reconf = cast(Reconfiguration, _literal(m.get("reconfiguration", "off"), reconf_at,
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
    kind_raw = mapping(value, at, ("type",), _COMMON + _BANK + _TSKF)["type"]
    names = [e.value for e in EstimatorType]
    if kind_raw not in names:
        raise at.key("type").error(one_of(str(kind_raw), names))
    kind = EstimatorType(kind_raw)
    own = _BANK if kind is EstimatorType.OBSERVER_BANK else _TSKF
    required = ("type", "epsilon") if kind is EstimatorType.OBSERVER_BANK else \
        ("type", "Q_x", "Q_f", "R")
    m = mapping(value, at, required, _COMMON + own)
    common: dict[str, Any] = {
        "type": kind,
        "feed": choice(m.get("feed", StateFeed.ESTIMATE.value), at.key("feed"), StateFeed),
        "loe_signal": choice(m.get("loe_signal", LOESignal.DEVIATION.value),
                             at.key("loe_signal"), LOESignal),
        "input_delay_samples": _delay(m.get("input_delay_samples", "auto"),
                                      at.key("input_delay_samples")),
    }
    if kind is EstimatorType.TSKF:
        return EstimatorSpec(
            **common,
            Q_x=weights(m["Q_x"], at.key("Q_x"), states, positive=False),
            Q_f=weights(m["Q_f"], at.key("Q_f"), inputs, positive=False),
            R=weights(m["R"], at.key("R"), states, positive=True),
            forgetting=number(m.get("forgetting", 1.0), at.key("forgetting"), gt=0.0, le=1.0),
        )
    fft_length = integer(m.get("fft_length", 32), at.key("fft_length"), ge=4,
                         lt=MAX_WINDOW + 1)
    amp_at = at.key("min_amplitude")
    amp_raw = m.get("min_amplitude", 1e-6)
    if isinstance(amp_raw, list):
        amplitude = weights(amp_raw, amp_at, inputs, positive=False)
    else:
        amplitude = (number(amp_raw, amp_at, ge=0.0),) * len(inputs)
    return EstimatorSpec(
        **common,
        epsilon=weights(m["epsilon"], at.key("epsilon"), inputs, positive=True),
        ma_length=integer(m.get("ma_length", 8), at.key("ma_length"), ge=1, lt=MAX_WINDOW + 1),
        fft_length=fft_length,
        min_amplitude=amplitude,
        bins=cast(BinChoice, _literal(m.get("bins", "nonzero"), at.key("bins"),
                                      ("nonzero", "any"))),
        gain_correction=boolean(m.get("gain_correction", False), at.key("gain_correction")),
        lag_samples=_lag(m.get("lag_samples", 0), at.key("lag_samples"), inputs, fft_length),
        update_order=cast(UpdateOrder, _literal(m.get("update_order", "input_first"),
                                                at.key("update_order"),
                                                ("input_first", "simultaneous"))),
        Q_w=(weights(m["Q_w"], at.key("Q_w"), states, positive=False) if "Q_w" in m else None),
        R_v=(weights(m["R_v"], at.key("R_v"), states, positive=True) if "R_v" in m else None),
        L=_matrix(m["L"], at.key("L"), len(states), len(states)) if "L" in m else None,
        D=_matrix(m["D"], at.key("D"), len(inputs), len(states)) if "D" in m else None,
        others=cast(OthersInput, _literal(m.get("others", "commanded"), at.key("others"),
                                          ("commanded", "estimated"))),
        readout=cast(Readout, _literal(m.get("readout", "current"), at.key("readout"),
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


def _delay(value: Any, at: KeyPath) -> int | None:
    if value == "auto":
        return None
    if isinstance(value, str):
        raise at.error(f"expected auto or an integer 0 … 99, got {value!r}")
    return integer(value, at, ge=0, lt=100)


def _literal(value: Any, at: KeyPath, options: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in options:
        raise at.error(one_of(str(value), options))
    return value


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


def _excitation(value: Any, at: KeyPath, inputs: Sequence[str]) -> ExcitationSpec:
    m = mapping(value, at, ("input", "amplitude", "frequency_hz"))
    return ExcitationSpec(
        input=name_in(m["input"], at.key("input"), inputs, "loop input"),
        amplitude=number(m["amplitude"], at.key("amplitude"), gt=0.0, le=1.0),
        frequency_hz=number(m["frequency_hz"], at.key("frequency_hz"), gt=0.0, le=50.0,
                            unit="Hz"),
    )


_GUIDANCE_KEYS = ("trajectory", "radius_m", "turn_angle_rad", "climb_m", "turn", "step_rad",
                  "offset_m", "waypoints_m", "dt_s", "k_xy_rad_per_rad", "k_z_rad_per_rad",
                  "speed_gain_mps_per_rad", "delta_theta_limit_rad", "phi_limit_rad",
                  "acceptance_radius_m", "use_normal_plane", "capture_s")
_TRAJECTORY_KEYS = {
    TrajectoryKind.SEMI_HELIX: ("radius_m", "turn_angle_rad", "climb_m", "turn", "step_rad"),
    TrajectoryKind.SINGLE_WAYPOINT: ("offset_m",),
    TrajectoryKind.WAYPOINTS: ("waypoints_m",),
}


def parse_guidance(value: Any, at: KeyPath, *, plant_dt_s: float, duration_s: float
                   ) -> GuidanceSpec:
    """Return the ``guidance`` block (see :class:`GuidanceSpec`)."""
    m = mapping(value, at, ("trajectory",), _GUIDANCE_KEYS[1:])
    names = [t.value for t in TrajectoryKind]
    if m["trajectory"] not in names:
        raise at.key("trajectory").error(one_of(str(m["trajectory"]), names))
    kind = TrajectoryKind(m["trajectory"])
    for other, keys in _TRAJECTORY_KEYS.items():
        for key in keys:
            if other is not kind and key in m and key not in _TRAJECTORY_KEYS[kind]:
                raise at.key(key).error(f"belongs to trajectory {other.value}, not {kind.value}")
    if kind is TrajectoryKind.WAYPOINTS and "waypoints_m" not in m:
        raise at.error("trajectory waypoints needs waypoints_m (rows of north, east, up in m)")
    d = GuidanceSpec(trajectory=kind)
    dt_s = number(m.get("dt_s", d.dt_s), at.key("dt_s"), gt=0.0, le=10.0, unit="s")
    ratio = dt_s / plant_dt_s
    if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
        raise at.key("dt_s").error(f"must be a whole multiple of plant_dt_s = {plant_dt_s:g} s, "
                                   f"got {dt_s:g} s")
    turn = string(m.get("turn", d.turn), at.key("turn"))
    if turn not in ("right", "left"):
        raise at.key("turn").error(one_of(turn, ("right", "left")))
    half_pi = math.pi / 2.0
    return GuidanceSpec(
        trajectory=kind,
        radius_m=number(m.get("radius_m", d.radius_m), at.key("radius_m"), ge=500.0, le=1e5,
                        unit="m"),
        turn_angle_rad=number(m.get("turn_angle_rad", d.turn_angle_rad),
                              at.key("turn_angle_rad"), gt=0.0, le=4.0 * math.pi, unit="rad"),
        climb_m=number(m.get("climb_m", d.climb_m), at.key("climb_m"), ge=-5000.0, le=5000.0,
                       unit="m"),
        turn=turn,
        step_rad=number(m.get("step_rad", d.step_rad), at.key("step_rad"), gt=0.0, le=0.5,
                        unit="rad"),
        offset_m=_point(m.get("offset_m", list(d.offset_m)), at.key("offset_m")),
        waypoints_m=_points(m.get("waypoints_m", []), at.key("waypoints_m")),
        dt_s=dt_s,
        k_xy_rad_per_rad=number(m.get("k_xy_rad_per_rad", d.k_xy_rad_per_rad),
                                at.key("k_xy_rad_per_rad"), gt=0.0, le=100.0),
        k_z_rad_per_rad=number(m.get("k_z_rad_per_rad", d.k_z_rad_per_rad),
                               at.key("k_z_rad_per_rad"), gt=0.0, le=100.0),
        speed_gain_mps_per_rad=number(m.get("speed_gain_mps_per_rad",
                                            d.speed_gain_mps_per_rad),
                                      at.key("speed_gain_mps_per_rad"), ge=-1000.0, le=1000.0),
        delta_theta_limit_rad=number(m.get("delta_theta_limit_rad", d.delta_theta_limit_rad),
                                     at.key("delta_theta_limit_rad"), gt=0.0, lt=half_pi,
                                     unit="rad"),
        phi_limit_rad=number(m.get("phi_limit_rad", d.phi_limit_rad), at.key("phi_limit_rad"),
                             gt=0.0, lt=half_pi, unit="rad"),
        acceptance_radius_m=number(m.get("acceptance_radius_m", d.acceptance_radius_m),
                                   at.key("acceptance_radius_m"), gt=0.0, le=1e5, unit="m"),
        use_normal_plane=boolean(m.get("use_normal_plane", d.use_normal_plane),
                                 at.key("use_normal_plane")),
        capture_s=number(m.get("capture_s", d.capture_s), at.key("capture_s"), ge=0.0,
                         lt=duration_s, unit="s"),
    )


def _point(value: Any, at: KeyPath) -> tuple[float, float, float]:
    items = sequence(value, at)
    if len(items) != 3:
        raise at.error(f"expected [north_m, east_m, up_m], got {len(items)} numbers")
    n, e, u = (number(v, at.index(i), ge=-1e6, le=1e6, unit="m") for i, v in enumerate(items))
    return (n, e, u)


def _points(value: Any, at: KeyPath) -> tuple[tuple[float, float, float], ...]:
    rows = tuple(_point(row, at.index(i)) for i, row in enumerate(sequence(value, at)))
    if value and len(rows) < 1:
        raise at.error("expected at least one waypoint")
    return rows
