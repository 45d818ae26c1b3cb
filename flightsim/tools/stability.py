"""Open- and closed-loop poles of a scenario's MPC loops, as in thesis §2.7 (``stability``).

For each MPC loop the open loop is the loop model's discrete A at the controller's dT (for the
integral-action MPC too: the r integrators the augmented Ā adds sit at z = 1 and are left out,
as in Table 2.3). The closed loop is the unconstrained one: A − B K F for the efficient MPC
(eq. 19, ERRATA) and Ā − B̄ K for the integral-action MPC (eq. 32–33), taken from the
controllers themselves (``closed_loop_eigenvalues``).

Each discrete pole z is described in the sense of Tables 2.2 and 2.3 through its continuous
equivalent s = ln(z) / dT (principal logarithm):

- settling time t_s = 4 / |Re s| = 4 dT / |ln |z||, the 2 % envelope of e^{Re s · t}
  (None for |z| ≥ 1: it never settles; 0 for z = 0, a dead-beat pole);
- damping ζ = −Re s / |s| and, for a complex pole (or a real negative one, which oscillates at
  the Nyquist frequency), overshoot 100 · exp(−ζπ / √(1 − ζ²)) %; 0 for a real positive pole,
  None for an unstable one.

Marginal or unstable (:func:`classify`). A pole is known only as well as the matrix it is an
eigenvalue of: a perturbation δA of A_cl moves an eigenvalue λ by at most about κ(λ)·‖δA‖₂,
with κ(λ) = ‖y‖‖x‖ / |yᴴx| its condition number (x, y its right and left eigenvectors). So

- a pole with ||z| − 1| ≤ n·ε·κ·‖A_cl‖₂ (ε the machine precision, n the order) is on the unit
  circle to rounding: **marginal** ("on the unit circle to rounding");
- a pole just outside the circle whose eigenvector lies on one state (≥ 99 % of its norm) that
  is not a CV of the loop, with |z| − 1 ≤ √ε·κ·‖A_cl‖₂, is that state's **integrator**: the
  controller does not regulate the state, so the open loop's pole at z = 1 stays where it is,
  and the loop model knows it only to √ε ≈ 1.5e-8 relative (its entries come from difference
  quotients of JSBSim or from the thesis's printed tables; the heading of the helix job's
  lateral loops sits at 1 + 4.2e-9 because the linearisation gives ψ couplings of ~4e-7):
  **marginal**, with the state named;
- any other pole with |z| > 1 is **unstable**, with its growth rate σ = ln|z| / dT and
  doubling time ln 2 / σ (the §5.1.1 height mode at 1.000018, dT = 0.01 s: σ = 1.8e-3 1/s,
  doubling in ~390 s, on h, which is a CV there: not an integrator the loop ignores).
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from controllers.mpc import EfficientMPC, IntegralMPC
from flightsim.errors import FlightsimError

IMAG_TOL = 1e-12
"""A pole with |Im z| ≤ IMAG_TOL is real."""
EPS = float(np.finfo(float).eps)
"""Machine precision of the float64 the poles are computed in."""
DOMINANT_SHARE = 0.99
"""A pole belongs to one state when that state carries this share of its eigenvector's norm."""
SETTLING_FACTOR = 4.0
"""t_s = SETTLING_FACTOR / |Re s| (the 2 % criterion, ln 50 ≈ 3.9, rounded to 4)."""


@dataclass(frozen=True)
class Pole:
    """One discrete pole and its continuous-time reading.

    Attributes
    ----------
    z : complex
        The eigenvalue in the z-plane.
    dT_s : float
        Sampling time it belongs to, seconds.
    """

    z: complex
    dT_s: float

    @property
    def magnitude(self) -> float:
        """|z| (stable when < 1)."""
        return abs(self.z)

    @property
    def s(self) -> complex:
        """Continuous equivalent ln(z) / dT in 1/s (−inf for z = 0)."""
        if self.z == 0:
            return complex(-math.inf, 0.0)
        return cmath.log(self.z) / self.dT_s

    @property
    def oscillatory(self) -> bool:
        """Complex, or real and negative (oscillates at the Nyquist frequency)."""
        return abs(self.z.imag) > IMAG_TOL or self.z.real < 0.0

    @property
    def damping(self) -> float | None:
        """ζ = −Re s / |s| (None for z = 1, where s = 0)."""
        s = self.s
        if math.isinf(s.real):
            return 1.0
        size = abs(s)
        return None if size == 0.0 else -s.real / size

    @property
    def settling_s(self) -> float | None:
        """4 / |Re s| in seconds; None when |z| ≥ 1, 0 for z = 0."""
        if self.magnitude >= 1.0:
            return None
        if self.z == 0:
            return 0.0
        return SETTLING_FACTOR * self.dT_s / abs(math.log(self.magnitude))

    @property
    def overshoot_pct(self) -> float | None:
        """100 exp(−ζπ/√(1−ζ²)) for an oscillatory stable pole, 0 for a real positive one."""
        if self.magnitude >= 1.0:
            return None
        if not self.oscillatory:
            return 0.0
        zeta = self.damping
        if zeta is None or zeta >= 1.0:
            return 0.0
        return 100.0 * math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta))

    def to_json(self) -> dict[str, Any]:
        """Plain data: re, im, magnitude, settling_s, overshoot_pct."""
        return {"re": self.z.real, "im": self.z.imag, "magnitude": self.magnitude,
                "settling_s": self.settling_s, "overshoot_pct": self.overshoot_pct}


def poles(eigenvalues: Sequence[complex] | np.ndarray, dT_s: float) -> tuple[Pole, ...]:
    """Wrap eigenvalues as poles, sorted by decreasing magnitude then by imaginary part."""
    values = sorted((complex(z) for z in np.asarray(eigenvalues).ravel()),
                    key=lambda z: (-abs(z), -z.imag))
    return tuple(Pole(z, dT_s) for z in values)


@dataclass(frozen=True)
class LoopStability:
    """Poles of one MPC loop.

    Attributes
    ----------
    controller : str
        Controller name in the scenario.
    loop : str
        Loop name.
    model : str
        Name of the loop's model.
    kind : str
        ``"efficient"`` or ``"integral"``.
    dT_s : float
        Controller sampling time, seconds.
    horizon : str
        The horizons, readable (``N_p = 1.5, 2 s`` or ``N_p = 30, N_c = 2 steps``).
    open_loop, closed_loop : tuple of Pole
        Discrete open-loop poles (the model's A at dT) and unconstrained closed-loop poles.
    findings : tuple of PoleFinding
        The closed-loop poles on or outside the unit circle, each with its verdict and reason
        (:func:`classify`); empty when every pole is inside. Without findings (a hand-built
        result) a pole with |z| ≥ 1 is taken as unstable.
    open_findings : tuple of PoleFinding
        The same for the open loop (the table's remarks; no verdict is drawn from them).
    """

    controller: str
    loop: str
    model: str
    kind: str
    dT_s: float
    horizon: str
    open_loop: tuple[Pole, ...]
    closed_loop: tuple[Pole, ...]
    findings: tuple[PoleFinding, ...] = ()
    open_findings: tuple[PoleFinding, ...] = ()

    @property
    def spectral_radius(self) -> float:
        """Largest |z| of the closed loop."""
        return max((p.magnitude for p in self.closed_loop), default=0.0)

    @property
    def verdict(self) -> str:
        """``"stable"``, ``"marginal"`` (on the circle, :func:`classify`) or ``"unstable"``."""
        verdicts = {f.verdict for f in self.findings}
        if "unstable" in verdicts or (not self.findings and self.spectral_radius >= 1.0):
            return "unstable"
        return "marginal" if verdicts else "stable"

    @property
    def stable(self) -> bool:
        """Whether every closed-loop pole lies inside the unit circle (verdict ``"stable"``)."""
        return self.verdict == "stable"

    @property
    def reasons(self) -> list[str]:
        """One line per pole on or outside the circle: its verdict and why."""
        return [f"{f.verdict}: {f.reason}" for f in self.findings]

    def to_json(self) -> dict[str, Any]:
        """Plain data for ``stability --json``."""
        return {"controller": self.controller, "loop": self.loop, "model": self.model,
                "kind": self.kind, "dT_s": self.dT_s, "horizon": self.horizon,
                "stable": self.stable, "verdict": self.verdict,
                "spectral_radius": self.spectral_radius,
                "findings": [f.to_json() for f in self.findings],
                "open_loop": [p.to_json() for p in self.open_loop],
                "closed_loop": [p.to_json() for p in self.closed_loop]}


@dataclass(frozen=True)
class PoleFinding:
    """A closed-loop pole on or outside the unit circle, and what it is.

    Attributes
    ----------
    z : complex
        The pole.
    verdict : str
        ``"marginal"`` or ``"unstable"``.
    reason : str
        Why, in words with the numbers (the tolerance it was held against).
    state : str or None
        The state carrying its eigenvector (≥ 99 %), or None when it is spread over several.
    tolerance : float
        The bound ||z| − 1| was compared with.
    """

    z: complex
    verdict: str
    reason: str
    state: str | None
    tolerance: float

    def to_json(self) -> dict[str, Any]:
        """Plain data."""
        return {"re": self.z.real, "im": self.z.imag, "magnitude": abs(self.z),
                "verdict": self.verdict, "reason": self.reason, "state": self.state,
                "tolerance": self.tolerance}


def classify(A_cl: np.ndarray, dT_s: float, *, states: Sequence[str] = (),
             cvs: Sequence[str] = ()) -> tuple[PoleFinding, ...]:
    """Return the closed-loop poles on or outside the unit circle, each marginal or unstable.

    See the module notes for the two tolerances (rounding: n·ε·κ·‖A‖; an integrator of a state
    that is not a CV: √ε·κ·‖A‖, κ the pole's condition number).

    Parameters
    ----------
    A_cl : numpy.ndarray
        Closed-loop matrix (n×n), its first ``len(states)`` states the model's.
    dT_s : float
        Sampling time, s (the growth rate of an unstable pole).
    states : sequence of str
        The model's state names (none: no pole is called an integrator).
    cvs : sequence of str
        The loop's CVs (an integrator of a CV is not left alone by the controller).

    Returns
    -------
    tuple of PoleFinding
        One per pole with |z| ≥ 1 − its rounding bound, by decreasing |z|.
    """
    import scipy.linalg

    A = np.asarray(A_cl, dtype=float)
    n = A.shape[0]
    w, left, right = scipy.linalg.eig(A, left=True, right=True)
    norm = float(np.linalg.norm(A, 2))
    found = []
    for i in np.argsort(-np.abs(w)):
        z = complex(w[i])
        x, y = right[:, i], left[:, i]
        kappa = float(np.linalg.norm(x) * np.linalg.norm(y) / max(abs(np.vdot(y, x)), 1e-300))
        rounding = n * EPS * kappa * norm
        excess = abs(z) - 1.0
        if excess < -rounding:
            break
        if z.imag < -IMAG_TOL:  # its conjugate speaks for both
            continue
        share = np.abs(x) / np.linalg.norm(x)
        j = int(np.argmax(share))
        state = states[j] if share[j] >= DOMINANT_SHARE and j < len(states) else None
        found.append(_finding(z, excess, rounding, EPS ** 0.5 * kappa * norm, state, cvs, dT_s))
    return tuple(found)


def _finding(z: complex, excess: float, rounding: float, model_tol: float, state: str | None,
             cvs: Sequence[str], dT_s: float) -> PoleFinding:
    """Classify one pole with |z| ≥ 1 − rounding (see :func:`classify`)."""
    where = f"z = {_z_text(z)}, |z| - 1 = {excess:.2g}"
    if abs(excess) <= rounding:
        return PoleFinding(z, "marginal", f"{where}: on the unit circle to rounding "
                           f"(n·eps·kappa·||A|| = {rounding:.2g})", state, rounding)
    if state is not None and state not in cvs and excess <= model_tol:
        return PoleFinding(z, "marginal", f"{where}: integrator of {state} (not a CV, so the "
                           f"controller leaves its z = 1 pole; within the model's precision "
                           f"sqrt(eps)·kappa·||A|| = {model_tol:.2g})", state, model_tol)
    sigma = math.log(abs(z)) / dT_s
    on = f"on {state}" if state is not None else "over several states"
    cv = " (a CV)" if state is not None and state in cvs else ""
    return PoleFinding(z, "unstable", f"{where} {on}{cv}: grows as exp(sigma t), sigma = "
                       f"{sigma:.3g} 1/s, doubling in {math.log(2.0) / sigma:.4g} s", state,
                       model_tol if state is not None and state not in cvs else rounding)


def _z_text(z: complex) -> str:
    if abs(z.imag) > IMAG_TOL:
        return f"{z.real:.6g} ± {abs(z.imag):.6g}i"
    return radius_text(z.real)


def radius_text(value: float) -> str:
    """Return |z| with enough digits to tell it from 1 (1.000018, 1.0000000042; 0.9871)."""
    gap = abs(value - 1.0)
    digits = 4 if gap == 0.0 or gap >= 1e-3 else min(13, math.ceil(-math.log10(gap)) + 1)
    return f"{value:.{digits}f}"


def analyse(mpc: EfficientMPC | IntegralMPC, *, controller: str, loop: str,
            model: str = "", states: Sequence[str] = (), cvs: Sequence[str] = ()
            ) -> LoopStability:
    """Open- and closed-loop poles of one MPC.

    Parameters
    ----------
    mpc : EfficientMPC or IntegralMPC
        The controller as built for the loop.
    controller, loop, model : str
        Labels.
    states, cvs : sequence of str
        The loop model's states and CVs (which poles are integrators, :func:`classify`).

    Returns
    -------
    LoopStability
        The poles and the findings on those on or outside the unit circle.
    """
    if isinstance(mpc, EfficientMPC):
        kind = "efficient"
        horizon = "N_p = " + ", ".join(f"{h:g}" for h in mpc.horizons_s) + " s"
    else:
        kind = "integral"
        horizon = f"N_p = {mpc.n_p}, N_c = {mpc.n_c} steps"
    return LoopStability(controller, loop, model, kind, mpc.dT, horizon,
                         poles(np.linalg.eigvals(mpc.A), mpc.dT),
                         poles(mpc.closed_loop_eigenvalues, mpc.dT),
                         classify(mpc.A_cl, mpc.dT, states=states, cvs=cvs),
                         classify(mpc.A, mpc.dT, states=states))


def find_mpc(law: object) -> EfficientMPC | IntegralMPC | None:
    """Return the MPC behind a loop law: the law itself, or one of its attributes."""
    if isinstance(law, EfficientMPC | IntegralMPC):
        return law
    for value in vars(law).values() if hasattr(law, "__dict__") else ():
        if isinstance(value, EfficientMPC | IntegralMPC):
            return value
    return None


def scenario_stability(path: Path) -> list[LoopStability]:
    """Build every controller of a scenario as the runner does and return its MPC loops' poles.

    Parameters
    ----------
    path : Path
        Scenario YAML file.

    Returns
    -------
    list of LoopStability
        One per MPC loop, in file order.

    Raises
    ------
    FlightsimError
        For an invalid scenario, models that cannot be built, or a scenario without an MPC.
    """
    from flightsim.scenario import CONTROLLERS, load_scenario
    from flightsim.scenario.build import build_setups

    scenario = load_scenario(path)
    setups = build_setups(scenario)
    setup = next((s for s in setups.values() if not isinstance(s, str)), None)
    if setup is None:
        raise FlightsimError(f"{path}: {next(iter(setups.values()))}")
    results = []
    for spec in scenario.controllers:
        builder = CONTROLLERS[spec.type].build
        for loop_spec in spec.loops:
            model = setup.models[loop_spec.loop]
            mpc = find_mpc(builder(model, loop_spec, spec.dt_s))
            if mpc is not None:
                results.append(analyse(mpc, controller=spec.name, loop=loop_spec.loop.value,
                                       model=model.name, states=model.states,
                                       cvs=model.cvs))
    if not results:
        kinds = ", ".join(sorted({c.type for c in scenario.controllers}))
        raise FlightsimError(f"{path}: no MPC controller to analyse (controller types: {kinds})")
    return results


def loop_label(r: LoopStability) -> str:
    """Model name, with the loop's name when it is not the single ``loop``."""
    return r.model if r.loop == "loop" else f"{r.loop} loop, {r.model}"


def _pair_text(p: Pole) -> str:
    if abs(p.z.imag) > IMAG_TOL:
        return f"{p.z.real:.4f} ± {abs(p.z.imag):.4f}i"
    return f"{p.z.real:.4f}"


def _num(value: float | None, fmt: str, none: str) -> str:
    return none if value is None else format(value, fmt)


def _rows(label: str, pole_list: Sequence[Pole],
          findings: Sequence[PoleFinding] = ()) -> list[str]:
    lines = []
    for p in pole_list:
        if p.z.imag < -IMAG_TOL:  # the conjugate is printed with ±
            continue
        verdicts = [f.verdict for f in findings if abs(f.z - p.z) <= 1e-12 * max(1.0, abs(p.z))]
        none = verdicts[0] if verdicts else ("unstable" if p.magnitude > 1.0 else "marginal")
        lines.append(f"  {label:<14}{_pair_text(p):<24}{radius_text(p.magnitude):>13}"
                     f"{_num(p.settling_s, '.3f', 'inf'):>12}"
                     f"{_num(p.overshoot_pct, '.2f', none):>12}")
        label = ""
    return lines


def format_stability(results: Sequence[LoopStability]) -> str:
    """Return the Table 2.2/2.3-style text of ``stability``: one block per model and dT."""
    lines = ["settling 4/|Re s|, overshoot 100 exp(-zeta pi / sqrt(1 - zeta^2)), s = ln(z)/dT",
             "marginal: |z| = 1 to rounding (n·eps·kappa·||A||), or an integrator of a state "
             "that is not a CV", "within sqrt(eps)·kappa·||A|| (kappa: the pole's condition "
             "number); see flightsim.tools.stability"]
    done: set[tuple[str, str, float]] = set()
    for r in results:
        key = (r.loop, r.model, r.dT_s)
        if key in done:
            continue
        done.add(key)
        group = [g for g in results if (g.loop, g.model, g.dT_s) == key]
        lines.append("")
        lines.append(f"{loop_label(r)}, dT = {r.dT_s:g} s")
        lines.append(f"  {'system':<14}{'eigenvalue z':<24}{'|z|':>13}{'settling s':>12}"
                     f"{'overshoot %':>12}")
        lines += _rows("open loop", r.open_loop, r.open_findings)
        for g in group:
            verdict = g.verdict.upper() if g.verdict == "unstable" else g.verdict
            lines.append(f"  {g.controller} ({g.kind}, {g.horizon}): max |z| = "
                         f"{radius_text(g.spectral_radius)}, {verdict}")
            lines += [f"    {reason}" for reason in g.reasons]
            lines += _rows("closed loop", g.closed_loop, g.findings)
    return "\n".join(lines)
