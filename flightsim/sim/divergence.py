"""When a flight counts as diverged: non-finite signals, or the envelope left."""

from __future__ import annotations

import math

import numpy as np

from flightsim.sim.plan import DivergenceLimits


def all_finite(a: np.ndarray) -> bool:
    """Whether every element of the float array ``a`` is finite (no NaN, no ±inf).

    ``np.count_nonzero`` of the test: about half the cost of ``np.isfinite(a).all()`` on the
    loop's short vectors (``ndarray.all`` goes through a Python wrapper).
    """
    return int(np.count_nonzero(np.isfinite(a))) == a.size


class DivergenceCheck:
    """Decides when a flight has diverged; only the signals the plant has are checked.

    Parameters
    ----------
    names
        The plant's signal names.
    spec
        The thresholds.
    """

    def __init__(self, names: tuple[str, ...], spec: DivergenceLimits) -> None:
        self.names = names
        self.spec = spec
        self._alt = names.index("alt_m") if "alt_m" in names else None
        self._alpha = names.index("alpha_rad") if "alpha_rad" in names else None
        self._speed = names.index("airspeed_mps") if "airspeed_mps" in names else None

    def reason(self, y: np.ndarray) -> str | None:
        """Return why signals ``y`` count as diverged, or None."""
        spec = self.spec
        v = y.tolist()  # Python floats: these tests run at every plant step
        if not all(map(math.isfinite, v)):
            bad = [n for n, x in zip(self.names, v, strict=True) if not math.isfinite(x)]
            return f"non-finite signal(s): {', '.join(bad)}"
        if self._alt is not None and v[self._alt] < spec.min_alt_m:
            return f"altitude {v[self._alt]:.1f} m below {spec.min_alt_m:g} m"
        if self._alpha is not None and abs(v[self._alpha]) > spec.max_abs_alpha_rad:
            return f"|alpha| {abs(v[self._alpha]):.3f} rad above {spec.max_abs_alpha_rad:g} rad"
        if self._speed is not None and not (spec.min_airspeed_mps <= v[self._speed]
                                            <= spec.max_airspeed_mps):
            return (f"airspeed {v[self._speed]:.1f} m/s outside "
                    f"{spec.min_airspeed_mps:g}..{spec.max_airspeed_mps:g} m/s")
        return None
