"""A loop's ``state_estimator`` key: the Kalman filter that feeds the law, and its covariances.

::

    longitudinal:
      ...
      state_estimator:
        type: kalman                      # the only kind so far
        disturbance: input                # input (B_d = B) | output (C_d on the CVs) | none
        offset_free: false                # use d̂: input shift / setpoint R − d̂ (law_gains)
        input_target: false               # with state_disturbances: the steady input too
        disturbance_std_per_sqrt_s: 1.0e-3   # random walk of each disturbance (scalar or list)
        model_error_std_per_sqrt_s: 1.0e-3   # white input-referred model error (scalar or list)
        process_std_per_sqrt_s: {}        # white model error on named states' rows, unit/√s
        state_disturbances: []            # states whose rate gets a disturbance state (unit/s)
        state_disturbance_std_per_sqrt_s: 1.0e-3  # their random walk, unit/s per √s
        turbulence: air_relative          # the Dryden turbulence: air_relative | inertial | none
        min_measurement_std: 1.0e-6       # floor of each R entry (noise-free signals)
        diagnosis: estimate               # the loop's fault estimator sees x̂ (or: measurement)
        input_delay_samples: auto         # as the fault estimators' (JSBSim: one frame)

Without the key the loop is exactly as before (the law sees the measurement, or the fault
estimator's x̂ with ``feed: estimate``). The filter is
:class:`controllers.estimation.SteadyStateKalmanFilter` on the loop's model (without its pure
integrators with ``integrator_states: false``) discretised at the controller's ``dt_s``, all
its states measured (C = I). Its covariances (docs/estimation.md derives them):

- **R** = diag(σᵢ² + resolutionᵢ²/12) of the loop's states from the scenario's ``sensors:``
  suite or ``noise:`` stds (white parts only: a bias or random walk is not noise the filter
  can average), floored at ``min_measurement_std``².
- **Q** = Q_model + Q_turb + 1e-12 I. Q_model: a white input-referred model error of intensity
  σ_me² per input, Q_model = ∫ e^{As} B diag(σ_me²) Bᵀ e^{Aᵀs} ds over dt (Van Loan).
  Q_turb, with turbulence in the scenario and ``turbulence: air_relative`` (the default):
  the filter's state is the *measured* (air-relative) one, x_a = x + D w (``WindInputs``:
  x' = A x + B u + E w, signals = x + D w). Since the still-air aerodynamics give E ≈ A D on
  the air-relative rows, x_a[k+1] = A_d x_a[k] + B_d u[k] + D (w[k+1] − w[k]) + (kinematic
  remainder E − A D), so Q_turb = D Σ_Δ Dᵀ with Σ_Δ the variance of the gust's increment
  over one step (the Dryden autocorrelation: u 2σ²(1 − e^{−h/τ}), v and w
  2σ²(1 − (1 − h/(2τ)) e^{−h/τ}), τ = L/V), plus the remainder
  driven by the Dryden spectrum's low-frequency equivalent white noise q = π Φ(0).
  ``turbulence: inertial``: the state is the still-air one x, Q_turb = ∫ e^{As} E diag(q) Eᵀ
  e^{Aᵀs} ds, and the gust's share of the air-relative readings, D diag(σ²) Dᵀ, is added to R
  (coloured, τ = L/V ≈ 3.5 s at the helix's trim: the filter then smooths the gusts out of
  V, α and β instead of following them).
  ``process_std_per_sqrt_s`` adds a white model error σ² dt on named states' rows (the
  decoupled models' neglected kinematic coupling shows on θ and φ in a turn).
- **Q_d** = σ_d² dt I: the disturbances' random walk. ``state_disturbances`` add one
  disturbance per named state, entering its row as a constant rate held over the sample
  (B_d = Γ(dt) eᵢ, Γ(dt) = ∫₀^dt e^{As} ds: the ZOH integral, ≈ dt eᵢ; unit/s):
  a slowly varying model error of that row, such as θ̇ ≠ q in a banked turn.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

from controllers.estimation import SteadyStateKalmanFilter, discrete_process_noise
from controllers.mpc import EfficientMPC
from controllers.mpc.model import transition
from flightsim.plants.dryden import Intensity, psd
from flightsim.plants.linearize import WindInputs
from flightsim.plants.models import LinearModel
from flightsim.scenario.fields import (
    KeyPath,
    boolean,
    choice,
    integer,
    mapping,
    names_list,
    number,
    sequence,
)

#: Keys of a ``state_estimator`` block.
KEYS = ("type", "disturbance", "offset_free", "input_target", "disturbance_std_per_sqrt_s",
        "model_error_std_per_sqrt_s", "process_std_per_sqrt_s", "state_disturbances",
        "state_disturbance_std_per_sqrt_s", "turbulence", "min_measurement_std", "diagnosis",
        "input_delay_samples")
#: Numerical floor added to Q's diagonal (keeps the DARE solvable on unexcited modes).
Q_FLOOR = 1e-12


class StateEstimatorType(StrEnum):
    """State estimator kinds."""

    KALMAN = "kalman"
    """Steady-state Kalman filter with disturbance states (controllers.estimation)."""


class DisturbanceModel(StrEnum):
    """The filter's disturbance states (offset-free estimation, thesis §2.6)."""

    INPUT = "input"
    """One per input, B_d = B, C_d = 0: the plant gets u + d."""
    OUTPUT = "output"
    """One per CV, B_d = 0, C_d picks the CVs: a constant offset of the measured CVs."""
    NONE = "none"
    """No disturbance states: the plain Kalman filter."""


class TurbulenceModel(StrEnum):
    """How the filter accounts for the scenario's turbulence (module notes)."""

    AIR_RELATIVE = "air_relative"
    """The state is the measured air-relative one; the gusts' increments are process noise."""
    INERTIAL = "inertial"
    """The state is the still-air (inertial-velocity) one: E w is process noise and the
    gust D w is measurement noise (coloured: the NIS then overstates its whiteness)."""
    NONE = "none"
    """Ignore the turbulence."""


class DiagnosisSignal(StrEnum):
    """What the loop's fault estimator (observer bank, TSKF) is given as y[k]."""

    ESTIMATE = "estimate"
    """The Kalman filter's x̂[k|k] (the same state the law sees)."""
    MEASUREMENT = "measurement"
    """The raw measurement."""


@dataclass(frozen=True)
class KalmanSpec:
    """A loop's Kalman filter (module notes for each covariance).

    Attributes
    ----------
    type
        The estimator kind.
    disturbance
        The disturbance states.
    offset_free
        Use d̂ in the law: the efficient MPC's unconstrained optimum shifted by −d̂ (input
        disturbance), the setpoint R − d̂ (output disturbance, any MPC), and with
        ``state_disturbances`` (efficient MPC) the setpoint R − G d̂, G their predicted effect
        on each CV at its horizon (:func:`law_gains`).
    input_target
        With ``offset_free`` and ``state_disturbances``: the efficient MPC's input weight acts
        on U − U_t, U_t the steady input that holds the CVs at their setpoints against the
        estimated state disturbances (:func:`law_gains`).
    disturbance_std_per_sqrt_s
        Random-walk intensity of each disturbance, its unit per √s (one per disturbance).
    model_error_std_per_sqrt_s
        White input-referred model error, input unit per √s (one per input).
    process_std_per_sqrt_s
        ``(state, σ)`` pairs: a white model error on those states' rows, state unit per √s.
    state_disturbances
        States whose row gets a disturbance state (a rate, state unit per second).
    state_disturbance_std_per_sqrt_s
        Random-walk intensity of each state disturbance, state unit per s per √s.
    turbulence
        How the scenario's turbulence enters Q and R (when it has one and the plant has wind
        columns).
    min_measurement_std
        Floor of each measurement standard deviation, in the state's unit.
    diagnosis
        What the loop's fault estimator sees.
    input_delay_samples
        Samples by which the input given to the filter lags the applied one; None (``auto``):
        the plant's input latency.
    """

    type: StateEstimatorType = StateEstimatorType.KALMAN
    disturbance: DisturbanceModel = DisturbanceModel.INPUT
    offset_free: bool = False
    input_target: bool = False
    disturbance_std_per_sqrt_s: tuple[float, ...] = (1e-3,)
    model_error_std_per_sqrt_s: tuple[float, ...] = (1e-3,)
    process_std_per_sqrt_s: tuple[tuple[str, float], ...] = ()
    state_disturbances: tuple[str, ...] = ()
    state_disturbance_std_per_sqrt_s: tuple[float, ...] = (1e-3,)
    turbulence: TurbulenceModel = TurbulenceModel.AIR_RELATIVE
    min_measurement_std: float = 1e-6
    diagnosis: DiagnosisSignal = DiagnosisSignal.ESTIMATE
    input_delay_samples: int | None = None


@dataclass(frozen=True)
class NoiseContext:
    """What the scenario says about the noise a loop's filter faces.

    Attributes
    ----------
    measurement_std
        White measurement standard deviation per plant signal (signal unit; absent: 0).
    turbulence
        The Dryden intensities and scale lengths at the trim altitude, or None (still air).
    airspeed_mps
        Trim airspeed the turbulence is flown through at, m/s.
    wind
        The linearisation's wind columns (None: a plant without them).
    actuator_std
        White noise of each surface's position sensor (plant input → input units; absent: 0),
        for the fault decisions' actuator monitor.
    """

    measurement_std: Mapping[str, float]
    turbulence: Intensity | None = None
    airspeed_mps: float = 0.0
    wind: WindInputs | None = None
    actuator_std: Mapping[str, float] = field(default_factory=dict)


def _stds(value: Any, at: KeyPath, count: int, what: str) -> tuple[float, ...]:
    if isinstance(value, list):
        items = sequence(value, at, min_len=1)
        if len(items) not in (1, count):
            raise at.error(f"expected one value or {count} (one per {what}), got {len(items)}")
        return tuple(number(v, at.index(i), gt=0.0) for i, v in enumerate(items))
    return (number(value, at, gt=0.0),)


def parse(value: Any, at: KeyPath, *, states: Sequence[str], inputs: Sequence[str],
          cvs: Sequence[str], efficient: bool, reconfiguration: str,
          estimator_feeds_law: bool) -> KalmanSpec:
    """Read a loop's ``state_estimator`` block; refuse the combinations that cannot work."""
    m = mapping(value, at, ("type",), KEYS[1:])
    kind = choice(m["type"], at.key("type"), StateEstimatorType)
    dist = choice(m.get("disturbance", DisturbanceModel.INPUT.value), at.key("disturbance"),
                  DisturbanceModel)
    offset_free = boolean(m.get("offset_free", False), at.key("offset_free"))
    of_at = at.key("offset_free")
    sd_states = names_list(m.get("state_disturbances", []), at.key("state_disturbances"),
                           states, "state of this loop's model")
    input_target = boolean(m.get("input_target", False), at.key("input_target"))
    if input_target and not (offset_free and sd_states):
        raise at.key("input_target").error("needs offset_free: true and state_disturbances "
                                           "(it is the steady input their estimate needs)")
    if offset_free and dist is DisturbanceModel.NONE and not sd_states:
        raise of_at.error("needs disturbance states: give disturbance input or output, or "
                          "state_disturbances")
    if offset_free and sd_states and not efficient:
        raise of_at.error("the setpoint correction for state_disturbances is the efficient "
                          "MPC's (their predicted effect at each CV's horizon); the "
                          "integral-action MPC is offset-free by its own integral action: "
                          "use false")
    if offset_free and dist is DisturbanceModel.INPUT and not efficient:
        raise of_at.error("the integral-action MPC is offset-free by its own integral action "
                          "(x̂ is unbiased with input disturbance states): use false, or "
                          "disturbance output for the setpoint correction")
    if offset_free and dist is DisturbanceModel.INPUT and reconfiguration != "off":
        raise of_at.error(f"reconfiguration {reconfiguration} already compensates the input "
                          "shortfall; shifting by −d̂ as well would count it twice: use false")
    if estimator_feeds_law:
        raise at.error("the law is fed the Kalman filter's x̂: give the loop's estimator "
                       "feed: measurement (what the estimator sees is this block's diagnosis)")
    n_dist = {DisturbanceModel.INPUT: len(inputs), DisturbanceModel.OUTPUT: len(cvs),
              DisturbanceModel.NONE: 1}[dist]
    delay = m.get("input_delay_samples", "auto")
    p_at = at.key("process_std_per_sqrt_s")
    process = mapping(m.get("process_std_per_sqrt_s", {}), p_at, (), tuple(states))
    return KalmanSpec(
        type=kind, disturbance=dist, offset_free=offset_free, input_target=input_target,
        disturbance_std_per_sqrt_s=_stds(m.get("disturbance_std_per_sqrt_s", 1e-3),
                                         at.key("disturbance_std_per_sqrt_s"), n_dist,
                                         "disturbance"),
        model_error_std_per_sqrt_s=_stds(m.get("model_error_std_per_sqrt_s", 1e-3),
                                         at.key("model_error_std_per_sqrt_s"), len(inputs),
                                         "input"),
        process_std_per_sqrt_s=tuple((st, number(v, p_at.key(st), ge=0.0))
                                     for st, v in process.items()),
        state_disturbances=sd_states,
        state_disturbance_std_per_sqrt_s=_stds(
            m.get("state_disturbance_std_per_sqrt_s", 1e-3),
            at.key("state_disturbance_std_per_sqrt_s"), max(len(sd_states), 1),
            "state disturbance"),
        turbulence=choice(m.get("turbulence", TurbulenceModel.AIR_RELATIVE.value),
                          at.key("turbulence"), TurbulenceModel),
        min_measurement_std=number(m.get("min_measurement_std", 1e-6),
                                   at.key("min_measurement_std"), gt=0.0),
        diagnosis=choice(m.get("diagnosis", DiagnosisSignal.ESTIMATE.value),
                         at.key("diagnosis"), DiagnosisSignal),
        input_delay_samples=(None if delay == "auto" else integer(
            delay, at.key("input_delay_samples"), ge=0, lt=100)),
    )


def dump(spec: KalmanSpec) -> dict[str, Any]:
    """Return the block with every default filled in."""
    return {"type": spec.type.value, "disturbance": spec.disturbance.value,
            "offset_free": spec.offset_free, "input_target": spec.input_target,
            "disturbance_std_per_sqrt_s": list(spec.disturbance_std_per_sqrt_s),
            "model_error_std_per_sqrt_s": list(spec.model_error_std_per_sqrt_s),
            "process_std_per_sqrt_s": dict(spec.process_std_per_sqrt_s),
            "state_disturbances": list(spec.state_disturbances),
            "state_disturbance_std_per_sqrt_s": list(spec.state_disturbance_std_per_sqrt_s),
            "turbulence": spec.turbulence.value, "min_measurement_std": spec.min_measurement_std,
            "diagnosis": spec.diagnosis.value,
            "input_delay_samples": ("auto" if spec.input_delay_samples is None
                                    else spec.input_delay_samples)}


def measurement_std(noise: object) -> dict[str, float]:
    """Return the white measurement standard deviation per signal of a scenario's sensor model.

    The ``noise:`` block's stds; the ``sensors:`` suite's ``noise_std`` with its quantisation
    (resolution / √12) added in quadrature. Biases, random walks, latency and faults are not
    white noise and are left out (module notes). Signals not named: 0.
    """
    from flightsim.scenario.sensors.suite import SensorSuiteSpec
    from flightsim.scenario.sensors.white import WhiteNoiseSpec

    if isinstance(noise, WhiteNoiseSpec):
        return {sig: float(std) for sig, std in noise.measurement_std}
    if isinstance(noise, SensorSuiteSpec):
        return {s.signal: math.hypot(s.noise_std, s.resolution / math.sqrt(12.0))
                for s in noise.signals}
    raise TypeError(f"no measurement noise known for a {type(noise).__name__}")


def gust_increment_variance(intensity: Intensity, airspeed_mps: float, dt_s: float
                            ) -> np.ndarray:
    """Return var(w[k+1] − w[k]) of the u, v, w Dryden velocities sampled every ``dt_s``, (m/s)².

    From the Dryden autocorrelations (Taylor's frozen field, τ = L / V):
    R_u(t) = σ² e^{−t/τ}, R_v(t) = R_w(t) = σ² (1 − t/(2τ)) e^{−t/τ}; the increment's variance
    is 2 (R(0) − R(dt)).
    """
    out = np.zeros(3)
    for i, (sigma, length) in enumerate(zip(intensity.sigma_mps, intensity.length_m,
                                            strict=True)):
        if sigma <= 0.0:
            continue
        x = dt_s * airspeed_mps / length
        rho = math.exp(-x) if i == 0 else (1.0 - 0.5 * x) * math.exp(-x)
        out[i] = 2.0 * sigma**2 * (1.0 - rho)
    return out


def turbulence_white_intensity(intensity: Intensity, airspeed_mps: float) -> np.ndarray:
    """Return q = π Φ(0) of each Dryden component: its low-frequency equivalent white noise.

    ``∫ R(t) dt = q`` ((m/s)² s): 2σ²τ for u, σ²τ for v and w.
    """
    return np.array([math.pi * float(psd(c, np.zeros(1), s, length, airspeed_mps)[0])
                     for c, s, length in zip("uvw", intensity.sigma_mps, intensity.length_m,
                                             strict=True)])


def _per(values: tuple[float, ...], count: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(values, dtype=float), (count,)).copy()


def covariances(spec: KalmanSpec, model: LinearModel, dt_s: float, noise: NoiseContext
                ) -> tuple[np.ndarray, np.ndarray]:
    """Return the filter's (Q, R) for ``model`` at ``dt_s`` (module notes)."""
    n, m = model.n_states, model.n_inputs
    std = np.array([max(noise.measurement_std.get(s, 0.0), spec.min_measurement_std)
                    for s in model.states])
    R = np.diag(std**2)
    me = _per(spec.model_error_std_per_sqrt_s, m)
    Q = discrete_process_noise(model.A, model.B @ np.diag(me**2) @ model.B.T, dt_s)
    turb = spec.turbulence
    if turb is not TurbulenceModel.NONE and noise.turbulence is not None \
            and noise.wind is not None:
        w = noise.wind.select(model.states)
        q = turbulence_white_intensity(noise.turbulence, noise.airspeed_mps)
        if turb is TurbulenceModel.AIR_RELATIVE:
            Q = Q + w.D @ np.diag(gust_increment_variance(noise.turbulence, noise.airspeed_mps,
                                                          dt_s)) @ w.D.T
            rest = w.E - model.A @ w.D  # the kinematic remainder (zero on aerodynamic rows)
            Q = Q + discrete_process_noise(model.A, rest @ np.diag(q) @ rest.T, dt_s)
        else:  # inertial: E w drives the state, the gust D w is read as measurement noise
            Q = Q + discrete_process_noise(model.A, w.E @ np.diag(q) @ w.E.T, dt_s)
            R = R + w.D @ np.diag(np.square(noise.turbulence.sigma_mps)) @ w.D.T
    for st, sigma in spec.process_std_per_sqrt_s:
        i = model.state_index(st)
        Q[i, i] += sigma**2 * dt_s
    return Q + Q_FLOOR * np.eye(n), R


def design(spec: KalmanSpec, model: LinearModel, cvs: Sequence[str], dt_s: float,
           noise: NoiseContext) -> SteadyStateKalmanFilter:
    """Return the loop's Kalman filter on ``model`` discretised at ``dt_s``.

    Raises
    ------
    ValueError
        When the disturbance-augmented pair is not detectable or the DARE has no solution.
    """
    disc = model.discretize(dt_s)
    n, m = model.n_states, model.n_inputs
    Q, R = covariances(spec, model, dt_s, noise)
    if spec.disturbance is DisturbanceModel.INPUT:
        B_d, C_d = disc.B, np.zeros((n, m))
    elif spec.disturbance is DisturbanceModel.OUTPUT:
        C_d = np.zeros((n, len(cvs)))
        for j, cv in enumerate(cvs):
            C_d[model.state_index(cv), j] = 1.0
        B_d = np.zeros((n, len(cvs)))
    else:
        B_d, C_d = np.zeros((n, 0)), np.zeros((n, 0))
    n_d = B_d.shape[1]
    sd = _per(spec.disturbance_std_per_sqrt_s, n_d) if n_d else np.zeros(0)
    if spec.state_disturbances:  # a constant rate on each named state's row, unit/s
        k = len(spec.state_disturbances)
        E = _rate_columns(spec, model)
        # Held over the sample and integrated with the model (ZOH, as the plant does): dt eᵢ
        # alone misses what the rate moves in the other states within one sample, and with
        # precise sensors that mismatch biases d̂ (72 % low on the helix's p row).
        extra = transition(model.A, E, dt_s)[1]
        B_d, C_d = np.hstack([B_d, extra]), np.hstack([C_d, np.zeros((n, k))])
        sd = np.concatenate([sd, _per(spec.state_disturbance_std_per_sqrt_s, k)])
        n_d += k
    return SteadyStateKalmanFilter(
        disc.A, disc.B, np.eye(n), B_d, C_d, Q=Q, Q_d=np.diag(sd**2 * dt_s), R=R,
        angle_outputs=[s.startswith("psi") for s in model.states])


def disturbance_names(spec: KalmanSpec, model: LinearModel, cvs: Sequence[str]
                      ) -> tuple[str, ...]:
    """Return the time-history column of each of the filter's disturbance states, d̂ order.

    ``dhat_input_<input>``, ``dhat_output_<cv>``, then ``dhat_rate_<state>`` (unit/s).
    """
    lead: tuple[str, ...] = {
        DisturbanceModel.INPUT: tuple(f"dhat_input_{u}" for u in model.inputs),
        DisturbanceModel.OUTPUT: tuple(f"dhat_output_{cv}" for cv in cvs),
        DisturbanceModel.NONE: ()}[spec.disturbance]
    return lead + tuple(f"dhat_rate_{st}" for st in spec.state_disturbances)


def _rate_columns(spec: KalmanSpec, model: LinearModel) -> np.ndarray:
    """Return E (n_states, k): column j the unit rate on ``state_disturbances[j]``'s row."""
    E = np.zeros((model.n_states, len(spec.state_disturbances)))
    for j, st in enumerate(spec.state_disturbances):
        E[model.state_index(st), j] = 1.0
    return E


def law_gains(spec: KalmanSpec, model: LinearModel, cvs: Sequence[str],
              mpc: EfficientMPC | None = None) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Return (G_u, G_r): how d̂ shifts the law's input and setpoint (thesis eq. 49).

    Without ``offset_free`` both are None. An input disturbance shifts the efficient MPC's
    unconstrained optimum by −d̂ (G_u picks the inputs' entries); an output disturbance moves
    the setpoint to R − d̂ (G_r picks the CVs' entries). A state-rate disturbance dⱼ (unit/s on
    state j) moves CV i at the efficient MPC's prediction point by ``eᵢᵀ Γ(N_pi) eⱼ dⱼ``
    (Γ(τ) = ∫₀^τ e^{A s} ds on the loop's continuous model, ``EfficientMPC.prediction_gain``):
    the MPC's prediction of CV i is F x̂ + G U + that, so subtracting it from the setpoint is
    the same as predicting with it.

    That alone leaves the efficient MPC's input-weight offset: it minimises
    |E − G U|²_Q + |U|²_R, and the input a disturbance needs is paid for with a CV error.
    With ``input_target`` the law aims at the steady target (x_t, U_t) = (X d̂, M d̂) instead
    (offset-free target calculation): the equilibrium ``A x + B U + E d̂ = 0`` of the loop's
    model (every row, so a pure integrator's rate, such as ψ̇ = r, is held at zero too) whose
    CVs are nearest their setpoints in Q's norm (:func:`steady_target`). Its CVs are offset by
    Z_t d̂ = S X d̂ — zero when the inputs can hold every CV against d̂ — so the setpoint is
    R − G_Γ d̂ + Z_t d̂ and the input weight acts on U − U_t: the optimum K E + H⁻¹ R U_t is
    the unconstrained one shifted by ``H⁻¹ R M d̂`` (H = GᵀQG + R). At a steady state on the
    model the law then sits at the target. ``mpc`` is the loop's efficient MPC (its prediction
    gain, Q, R and H), needed with ``state_disturbances``.

    Raises
    ------
    ValueError
        Without the efficient MPC, or when the model has no equilibrium for a state
        disturbance (``input_target``).
    """
    if not spec.offset_free:
        return None, None
    names = disturbance_names(spec, model, cvs)
    n_d, n_lead = len(names), len(names) - len(spec.state_disturbances)
    G_u = G_r = None
    if spec.disturbance is DisturbanceModel.INPUT:
        G_u = np.eye(model.n_inputs, n_d)
    if spec.disturbance is DisturbanceModel.OUTPUT or spec.state_disturbances:
        G_r = np.zeros((len(cvs), n_d))
        if spec.disturbance is DisturbanceModel.OUTPUT:
            G_r[:, :n_lead] = np.eye(len(cvs))
    if not spec.state_disturbances:
        return G_u, G_r
    if mpc is None:
        raise ValueError("the setpoint correction for state disturbances needs the loop's "
                         "efficient MPC")
    assert G_r is not None
    E = _rate_columns(spec, model)
    G_r[:, n_lead:] = mpc.prediction_gain(E)
    if spec.input_target:
        Z_t, M = steady_target(model, [model.state_index(cv) for cv in cvs], np.diag(mpc.Q), E)
        G_r[:, n_lead:] -= Z_t
        shift = np.zeros((model.n_inputs, n_d))
        shift[:, n_lead:] = np.linalg.solve(mpc.H_qp, mpc.R @ M)
        G_u = -shift if G_u is None else G_u - shift  # the law is handed −G_u d̂
    return G_u, G_r


#: Largest relative residual of the target's optimality system accepted (it is consistent
#: whenever the model has an equilibrium for the disturbance).
STEADY_RESIDUAL = 1e-8


def steady_target(model: LinearModel, cv_rows: Sequence[int], Q: np.ndarray, E: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Return (Z_t, M): the CV offsets and inputs of the steady target per unit disturbance.

    For each column e of ``E`` (a unit rate disturbance), the equilibrium ``A x + B u + e = 0``
    whose CVs ``S x`` minimise ``(S x)ᵀ diag(Q) (S x)``: the optimality (KKT) system
    ``[[W, Aₑᵀ], [Aₑ, 0]] [v; λ] = [0; −e]``, ``Aₑ = [A, B]``, ``W = blkdiag(SᵀQS, 0)``,
    solved by least squares (directions that change neither the CVs nor the equilibrium, a
    pure integrator's state, take the minimum norm). Z_t = S x (r×k), M = u (m×k).

    Raises
    ------
    ValueError
        When the model has no equilibrium for the disturbance (the system is inconsistent).
    """
    n, m = model.n_states, model.n_inputs
    S = np.zeros((len(cv_rows), n))
    S[np.arange(len(cv_rows)), cv_rows] = 1.0
    W = np.zeros((n + m, n + m))
    W[:n, :n] = S.T @ np.diag(Q) @ S
    A_eq = np.hstack([model.A, model.B])
    kkt = np.block([[W, A_eq.T], [A_eq, np.zeros((n, n))]])
    rhs = np.vstack([np.zeros((n + m, E.shape[1])), -E])
    sol = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    residual = float(np.linalg.norm(kkt @ sol - rhs)) / max(float(np.linalg.norm(rhs)), 1e-300)
    if residual > STEADY_RESIDUAL:
        raise ValueError(f"input_target: the loop's model has no equilibrium for these state "
                         f"disturbances (relative residual {residual:.2g})")
    return S @ sol[:n], sol[n:n + m]
