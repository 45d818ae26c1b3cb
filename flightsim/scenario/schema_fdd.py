"""Scenario dataclasses of the fault-diagnosis and guidance components.

A loop's ``estimator`` (the observer bank with its FFT LOE estimate, thesis §3.2, or the two-stage
Kalman filter baseline), its ``reconfiguration`` (eq. 58) and ``excitation`` (a documented dither
on the inputs), and the scenario's ``guidance`` (Algorithm 2, thesis §5.3). As in
:mod:`flightsim.scenario.schema`, nothing here checks values: the loader does.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from controllers.fdd import Reconfiguration
from controllers.fdd.loe import BinChoice
from controllers.fdd.observer_bank import OthersInput, Readout, UpdateOrder


class EstimatorType(StrEnum):
    """State-and-fault estimators a loop can run (``controllers.fdd``)."""

    OBSERVER_BANK = "observer_bank"
    """Walcott–Zak observer bank + moving-window FFT LOE estimate (thesis §3.2)."""
    TSKF = "tskf"
    """Two-stage Kalman filter of states and LOE (TSKF.md), the baseline."""


class StateFeed(StrEnum):
    """Which state the control law sees."""

    ESTIMATE = "estimate"
    """The estimator's x̂ (thesis: the observers feed the MPC)."""
    MEASUREMENT = "measurement"
    """The measured state (the estimator only diagnoses)."""


class LOESignal(StrEnum):
    """What the FFT ratio compares."""

    DEVIATION = "deviation"
    """Deviations from trim, U and Û_f (the linear model's B (I + diag f) U)."""
    ABSOLUTE = "absolute"
    """Absolute deflections u₀ + U and u₀ + Û_f (a LOE that scales the whole deflection)."""


@dataclass(frozen=True)
class EstimatorSpec:
    """A loop's state-and-fault estimator, run every controller step on the loop's model.

    The model is the loop's linear model discretised at the controller's ``dt_s``, with C = I
    (all the loop's states measured, as deviations from trim).

    Attributes
    ----------
    type
        Estimator type.
    feed
        Which state the control law sees.
    loe_signal
        What the observer bank's FFT ratio compares (and what TSKF's fault scales).
    epsilon
        Observer bank: adaptation gain ε_i per model input (dimensionless, > 0).
    ma_length, fft_length
        Observer bank: moving-average length M_v and FFT window M_v2, controller samples.
    min_amplitude
        Observer bank: amplitude of U_i at its dominant bin below which f̂_i is held, per input,
        in the input's unit.
    bins
        Observer bank: ``"nonzero"`` (the DC bin never dominant) or ``"any"``.
    gain_correction
        Observer bank: divide the ratio by the adaptive loop's gain at the bin.
    lag_samples
        Observer bank: delay of U before it is paired with Û_f, samples: one whole number, or
        one (possibly fractional) number per input (the bank's group delay per actuator).
    update_order
        Observer bank: ``"input_first"`` or ``"simultaneous"`` (``ObserverBank``).
    Q_w, R_v
        Observer bank: diagonals of the DARE weights of L (n and p values), None for I.
    L, D
        Observer bank: given gains (n × p and m × p rows), None to compute them (thesis §5.2.1
        prints its own).
    Q_x, Q_f, R
        TSKF: diagonals of the state-noise (n), fault random-walk (m) and measurement-noise (p)
        covariances, in squared state, LOE and measurement units.
    forgetting
        TSKF: forgetting factor λ ∈ (0, 1].
    others
        Observer bank: what observer i assumes the other actuators deliver, ``"commanded"``
        (the thesis's bank) or ``"estimated"`` (their Û_f).
    readout
        Observer bank: the Û_f a step returns, ``"current"`` (after Y[k], what eq. 58 needs in
        a closed loop) or ``"predicted"`` (Û_f[k] from measurements up to k−1).
    update_every
        Observer bank: recompute the FFT ratio every this many samples (held in between).
    input_delay_samples
        Samples by which the input given to the estimator (and paired with Û_f in eq. 58) lags
        the applied one: 1 on JSBSim at dT = plant step, whose response to an input starts one
        frame later than the zero-order-hold linear model's; 0 on the linear plant.
    """

    type: EstimatorType
    feed: StateFeed = StateFeed.ESTIMATE
    loe_signal: LOESignal = LOESignal.DEVIATION
    epsilon: tuple[float, ...] = ()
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
    Q_x: tuple[float, ...] = ()
    Q_f: tuple[float, ...] = ()
    R: tuple[float, ...] = ()
    forgetting: float = 1.0
    others: OthersInput = "commanded"
    readout: Readout = "current"
    update_every: int = 1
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


#: CVs the guidance commands (Δθ, ΔV, φ, β of Algorithm 2), as deviations from trim.
GUIDED_CVS: tuple[str, ...] = ("theta_rad", "airspeed_mps", "phi_rad", "beta_rad")


class TrajectoryKind(StrEnum):
    """Reference trajectories of the guidance (``guidance.trajectories``)."""

    SEMI_HELIX = "semi_helix"
    SINGLE_WAYPOINT = "single_waypoint"
    WAYPOINTS = "waypoints"


@dataclass(frozen=True)
class GuidanceSpec:
    """Algorithm 2 guidance (thesis §5.3.3): waypoints in, CV setpoints out.

    The guidance commands the CVs ``theta_rad`` (Δθ), ``airspeed_mps`` (ΔV), ``phi_rad`` and
    ``beta_rad`` of every controller that has them; other CVs follow ``setpoints``. Waypoints are
    relative to the aircraft's position at t = 0 (north, east, up), and a helix starts tangent to
    the trim heading.

    Attributes
    ----------
    trajectory
        Reference kind.
    radius_m, turn_angle_rad, climb_m, turn, step_rad
        Semi-helix: radius, total turn, climb to the halfway point (then back down), turn
        direction, angular spacing of its waypoints.
    offset_m
        Single waypoint: (north, east, up) offset from the start, m.
    waypoints_m
        Waypoint list: (north, east, up) rows relative to the start, m.
    dt_s
        Guidance period, seconds (a whole multiple of the plant step).
    k_xy_rad_per_rad, k_z_rad_per_rad, speed_gain_mps_per_rad
        K_xy, |K_z| and the ΔV_cmd per rad of Δθ_cmd.
    delta_theta_limit_rad, phi_limit_rad
        Command limits, rad.
    acceptance_radius_m
        Waypoint acceptance radius, m.
    use_normal_plane
        Also pass a waypoint when crossing its normal plane.
    capture_s
        Seconds excluded from the path-error RMS and altitude-error statistics (capture).
    """

    trajectory: TrajectoryKind
    radius_m: float = 8000.0
    turn_angle_rad: float = 3.839724354387525  # 220°
    climb_m: float = 500.0
    turn: str = "right"
    step_rad: float = 0.017453292519943295  # 1°
    offset_m: tuple[float, float, float] = (10000.0, 3600.0, 300.0)
    waypoints_m: tuple[tuple[float, float, float], ...] = ()
    dt_s: float = 0.1
    k_xy_rad_per_rad: float = 1.15
    k_z_rad_per_rad: float = 1.0
    speed_gain_mps_per_rad: float = -20.0
    delta_theta_limit_rad: float = 0.1
    phi_limit_rad: float = 0.5
    acceptance_radius_m: float = 300.0
    use_normal_plane: bool = True
    capture_s: float = 20.0
