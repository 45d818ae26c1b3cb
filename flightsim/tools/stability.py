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
MARGINAL_TOL = 1e-9
"""A closed loop whose largest |z| is within MARGINAL_TOL of 1 is marginal: a pure integrator
that the CVs do not see (ψ in the lateral models when ψ is not a CV) stays at z = 1."""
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
    """

    controller: str
    loop: str
    model: str
    kind: str
    dT_s: float
    horizon: str
    open_loop: tuple[Pole, ...]
    closed_loop: tuple[Pole, ...]

    @property
    def spectral_radius(self) -> float:
        """Largest |z| of the closed loop."""
        return max((p.magnitude for p in self.closed_loop), default=0.0)

    @property
    def stable(self) -> bool:
        """Whether every closed-loop pole lies strictly inside the unit circle."""
        return self.spectral_radius < 1.0 - MARGINAL_TOL

    @property
    def verdict(self) -> str:
        """``"stable"``, ``"marginal"`` (largest |z| = 1 to MARGINAL_TOL) or ``"unstable"``."""
        if self.stable:
            return "stable"
        return "marginal" if self.spectral_radius <= 1.0 + MARGINAL_TOL else "unstable"

    def to_json(self) -> dict[str, Any]:
        """Plain data for ``stability --json``."""
        return {"controller": self.controller, "loop": self.loop, "model": self.model,
                "kind": self.kind, "dT_s": self.dT_s, "horizon": self.horizon,
                "stable": self.stable, "verdict": self.verdict,
                "spectral_radius": self.spectral_radius,
                "open_loop": [p.to_json() for p in self.open_loop],
                "closed_loop": [p.to_json() for p in self.closed_loop]}


def analyse(mpc: EfficientMPC | IntegralMPC, *, controller: str, loop: str,
            model: str = "") -> LoopStability:
    """Open- and closed-loop poles of one MPC.

    Parameters
    ----------
    mpc : EfficientMPC or IntegralMPC
        The controller as built for the loop.
    controller, loop, model : str
        Labels.

    Returns
    -------
    LoopStability
        The poles.
    """
    if isinstance(mpc, EfficientMPC):
        kind = "efficient"
        horizon = "N_p = " + ", ".join(f"{h:g}" for h in mpc.horizons_s) + " s"
    else:
        kind = "integral"
        horizon = f"N_p = {mpc.n_p}, N_c = {mpc.n_c} steps"
    return LoopStability(controller, loop, model, kind, mpc.dT, horizon,
                         poles(np.linalg.eigvals(mpc.A), mpc.dT),
                         poles(mpc.closed_loop_eigenvalues, mpc.dT))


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
                                       model=model.name))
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


def _rows(label: str, pole_list: Sequence[Pole]) -> list[str]:
    lines = []
    for p in pole_list:
        if p.z.imag < -IMAG_TOL:  # the conjugate is printed with ±
            continue
        none = "unstable" if p.magnitude > 1.0 + MARGINAL_TOL else "marginal"
        lines.append(f"  {label:<14}{_pair_text(p):<24}{p.magnitude:>9.5f}"
                     f"{_num(p.settling_s, '.3f', 'inf'):>12}"
                     f"{_num(p.overshoot_pct, '.2f', none):>12}")
        label = ""
    return lines


def format_stability(results: Sequence[LoopStability]) -> str:
    """Return the Table 2.2/2.3-style text of ``stability``: one block per model and dT."""
    lines = ["settling 4/|Re s|, overshoot 100 exp(-zeta pi / sqrt(1 - zeta^2)), s = ln(z)/dT"]
    done: set[tuple[str, str, float]] = set()
    for r in results:
        key = (r.loop, r.model, r.dT_s)
        if key in done:
            continue
        done.add(key)
        group = [g for g in results if (g.loop, g.model, g.dT_s) == key]
        lines.append("")
        lines.append(f"{loop_label(r)}, dT = {r.dT_s:g} s")
        lines.append(f"  {'system':<14}{'eigenvalue z':<24}{'|z|':>9}{'settling s':>12}"
                     f"{'overshoot %':>12}")
        lines += _rows("open loop", r.open_loop)
        for g in group:
            verdict = g.verdict.upper() if g.verdict == "unstable" else g.verdict
            lines.append(f"  {g.controller} ({g.kind}, {g.horizon}): max |z| = "
                         f"{g.spectral_radius:.6f}, {verdict}")
            lines += _rows("closed loop", g.closed_loop)
    return "\n".join(lines)
