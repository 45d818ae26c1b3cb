"""The cascaded heading-to-roll loop of thesis §5.1.2 (eq. 114 with a precompensator N).

The outer loop turns a heading error into the roll-angle setpoint of the inner (MPC) loop, which
tracks φ while regulating β (thesis Fig. 5.5):

    e     = wrap(ψ_ref − ψ)                                   heading error, in (−π, π]
    φ_cmd = K_p e + K_i ∫ e dt − K_d ψ̇                        eq. (114), plus optional I and D
    φ_sp  = clip(N · φ_cmd, −φ_max, φ_max)

**How "a precompensator N = 7.5 was used for the setpoint φ" is read.** N scales the PID
output before it becomes the φ setpoint, and the clip to the "maximum permissible value"
φ_max = 0.3 rad acts on the scaled value (the bank angle the inner loop is asked for), so N·K_p
is the outer-loop gain in rad of bank per rad of heading error. It cannot be a classical
precompensator (a reference scaling that removes a steady-state error): ψ integrates φ, so the
outer loop has no steady-state error without it, and the inner efficient MPC passes a constant φ
setpoint with a DC gain of ≈ 1 (0.999 measured on the §4.2.3 model with Table 5.5 weights). The
thesis prints no K_p; with K_p = 1 the loop banks at φ_max for heading errors above
φ_max / N = 0.04 rad (2.3°) and rolls out linearly below.

The derivative acts on the measured heading (no kick at a ψ_ref step) and the integrator stops
while the output is saturated in the direction of the error (conditional integration). Plain
numpy, no flightsim: angles in rad, time in s.
"""

from __future__ import annotations

import math

from controllers.angles import wrap_angle

#: The thesis's values (§5.1.2): precompensator N and the largest roll setpoint, rad.
THESIS_PRECOMPENSATOR = 7.5
THESIS_PHI_MAX_RAD = 0.3


class HeadingLoop:
    """Outer heading loop: ψ_ref and ψ in, roll-angle setpoint φ_sp out.

    Parameters
    ----------
    k_p : float
        Proportional gain K_p, rad of φ command per rad of heading error (≥ 0).
    dt_s : float
        Sampling time in seconds (the inner loop's), for the integral and derivative terms.
    precompensator : float
        N, the scaling of the PID output into the φ setpoint (> 0).
    phi_max_rad : float
        Largest |φ_sp| in rad (> 0).
    k_i : float
        Integral gain, rad of φ per (rad · s) of heading error (≥ 0; 0 for a P loop).
    k_d : float
        Derivative gain on the measured heading rate, rad of φ per rad/s (≥ 0).

    Attributes
    ----------
    integral_rad_s : float
        The integrated heading error ∫e dt, rad · s.
    """

    def __init__(
        self,
        *,
        k_p: float,
        dt_s: float,
        precompensator: float = THESIS_PRECOMPENSATOR,
        phi_max_rad: float = THESIS_PHI_MAX_RAD,
        k_i: float = 0.0,
        k_d: float = 0.0,
    ) -> None:
        for name, value in (("k_p", k_p), ("k_i", k_i), ("k_d", k_d)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")
        for name, value in (("dt_s", dt_s), ("precompensator", precompensator),
                            ("phi_max_rad", phi_max_rad)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0, got {value}")
        self.k_p = float(k_p)
        self.k_i = float(k_i)
        self.k_d = float(k_d)
        self.dt_s = float(dt_s)
        self.precompensator = float(precompensator)
        self.phi_max_rad = float(phi_max_rad)
        self.integral_rad_s = 0.0
        self._psi_prev: float | None = None

    def reset(self) -> None:
        """Clear the integrator and the previous heading."""
        self.integral_rad_s = 0.0
        self._psi_prev = None

    def unsaturated(self, error_rad: float, psi_rate_radps: float = 0.0) -> float:
        """Return N · (K_p e + K_i ∫e − K_d ψ̇) before the clip, rad (no state change)."""
        pid = self.k_p * error_rad + self.k_i * self.integral_rad_s - self.k_d * psi_rate_radps
        return self.precompensator * pid

    def step(self, psi_ref_rad: float, psi_rad: float) -> float:
        """Return the roll setpoint φ_sp in rad for one sampling instant.

        Parameters
        ----------
        psi_ref_rad : float
            Heading reference, rad.
        psi_rad : float
            Measured heading, rad (any multiple of 2π; the error is wrapped).

        Returns
        -------
        float
            φ_sp in [−φ_max, φ_max].
        """
        error = wrap_angle(psi_ref_rad - psi_rad)
        rate = 0.0
        if self._psi_prev is not None:
            rate = wrap_angle(psi_rad - self._psi_prev) / self.dt_s
        self._psi_prev = psi_rad
        raw = self.unsaturated(error, rate)
        saturated_with_error = abs(raw) >= self.phi_max_rad and raw * error > 0.0
        if self.k_i > 0.0 and not saturated_with_error:
            self.integral_rad_s += error * self.dt_s
            raw = self.unsaturated(error, rate)
        return min(self.phi_max_rad, max(-self.phi_max_rad, raw))
