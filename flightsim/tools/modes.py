"""Name the eigenmodes of the decoupled F-16 models (short period, phugoid, roll, spiral, ...)."""

from __future__ import annotations

import numpy as np

#: Eigenvalues with |λ| below this are pure integrators (altitude, heading), 1/s.
INTEGRATOR_TOL = 1e-6


def _split(eigs: np.ndarray) -> tuple[list[complex], list[float], list[float]]:
    """Return (complex pairs with Im > 0, nonzero real roots, integrator roots)."""
    pairs = [complex(e) for e in eigs if e.imag > 1e-9]
    reals = [float(e.real) for e in eigs if abs(e.imag) <= 1e-9]
    zeros = [r for r in reals if abs(r) < INTEGRATOR_TOL]
    return pairs, [r for r in reals if abs(r) >= INTEGRATOR_TOL], zeros


def _describe(name: str, e: complex) -> dict[str, object]:
    wn = abs(e)
    entry: dict[str, object] = {"mode": name, "eigenvalue": [e.real, e.imag],
                                "natural_frequency_radps": wn}
    if e.imag > 0:
        entry["damping_ratio"] = -e.real / wn
        entry["period_s"] = 2.0 * np.pi / e.imag
    elif e.real != 0.0:
        entry["time_constant_s"] = -1.0 / e.real
    return entry


def longitudinal_modes(eigs: np.ndarray) -> list[dict[str, object]]:
    """Name longitudinal modes.

    The faster oscillation is the short period, the slower the phugoid; a zero root is the
    altitude integrator.
    """
    pairs, reals, zeros = _split(eigs)
    pairs.sort(key=abs, reverse=True)
    out = [_describe(n, e) for n, e in zip(("short period", "phugoid"), pairs, strict=False)]
    out += [_describe("oscillation", e) for e in pairs[2:]]
    reals.sort(key=abs, reverse=True)
    if not pairs:  # a short period split into two real roots
        names = ["short period (real)", "short period (real)", "phugoid (real)", "phugoid (real)"]
    elif len(pairs) == 1:
        names = ["phugoid (real)", "phugoid (real)"]
    else:  # with an altitude state, the slow real root is the height (density) mode
        names = ["height mode"] + ["real"] * max(len(reals) - 1, 0)
    out += [_describe(n, complex(r)) for n, r in zip(names, reals, strict=False)]
    out += [_describe("altitude (integrator)", complex(z)) for z in zeros]
    return out


def lateral_modes(eigs: np.ndarray) -> list[dict[str, object]]:
    """Name lateral modes.

    The oscillation is the Dutch roll, the fastest real root the roll subsidence, the slowest
    the spiral, a zero root the heading integrator.
    """
    pairs, reals, zeros = _split(eigs)
    out = [_describe("Dutch roll" if i == 0 else "oscillation", e)
           for i, e in enumerate(sorted(pairs, key=abs, reverse=True))]
    reals.sort(key=abs, reverse=True)
    for i, r in enumerate(reals):
        name = "roll" if i == 0 else "spiral" if i == len(reals) - 1 else "real"
        out.append(_describe(name, complex(r)))
    out += [_describe("heading (integrator)", complex(z)) for z in zeros]
    return out
