"""Actuator position and rate constraints as M U ≤ γ (thesis §2.5, eq. 34–39).

Limits are given per input in the unit of that input (rad, or a throttle fraction), in whatever
frame the controller works in (here deviations from trim; the caller converts absolute limits,
e.g. a throttle's [0, 1] becomes [−δ_t0, 1 − δ_t0]). Rate limits are per second (Tables 5.1, 5.4,
5.6, 5.9, 5.11) and become per-step limits rate · dT (ERRATA).

Rows are always +eᵢ (upper bound) and −eᵢ (lower bound). The thesis writes sgn(bound) in M, which
is right only when min < 0 < max; its note that a zero bound needs a 0 in M comes from that
choice, and a zero row would silently drop a real bound such as 0 ≤ δ_t. Here a zero bound is an
ordinary row with γᵢ = 0; only an absent (infinite) bound gives a zero row of M, with γᵢ = 0, which
:class:`controllers.qp.DualQP` then drops from the dual.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from controllers.qp.types import FloatArray


@dataclass(frozen=True, eq=False)
class ActuatorLimits:
    """Position and rate limits of m actuators.

    Attributes
    ----------
    names : tuple of str
        Input names, used in error messages.
    position_min, position_max : FloatArray
        Position bounds, shape (m,), in each input's unit; ±inf for none.
    rate_min_per_s, rate_max_per_s : FloatArray
        Rate bounds in units per second, shape (m,); rate_min < 0 < rate_max, ±inf for none.
    """

    names: tuple[str, ...]
    position_min: FloatArray
    position_max: FloatArray
    rate_min_per_s: FloatArray
    rate_max_per_s: FloatArray

    @classmethod
    def from_values(
        cls,
        names: Sequence[str],
        position_min: npt.ArrayLike,
        position_max: npt.ArrayLike,
        rate_min_per_s: npt.ArrayLike,
        rate_max_per_s: npt.ArrayLike,
    ) -> ActuatorLimits:
        """Build and validate limits (see :meth:`validate`)."""
        m = len(names)
        arrays = [
            np.broadcast_to(np.asarray(a, dtype=np.float64), (m,)).copy()
            for a in (position_min, position_max, rate_min_per_s, rate_max_per_s)
        ]
        limits = cls(tuple(names), *arrays)
        limits.validate()
        return limits

    @property
    def m(self) -> int:
        """Number of inputs."""
        return len(self.names)

    @classmethod
    def symmetric(cls, names: Sequence[str], position_min: npt.ArrayLike,
                  position_max: npt.ArrayLike, rate_max_per_s: npt.ArrayLike) -> ActuatorLimits:
        """Build limits whose rate bounds are ±``rate_max_per_s`` (validated)."""
        rate = np.asarray(rate_max_per_s, dtype=np.float64)
        return cls.from_values(names, position_min, position_max, -rate, rate)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ActuatorLimits):
            return NotImplemented
        return self.names == other.names and all(
            np.array_equal(a, b) for a, b in zip(self._arrays(), other._arrays(), strict=True))

    __hash__ = None  # type: ignore[assignment]

    def _arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        return self.position_min, self.position_max, self.rate_min_per_s, self.rate_max_per_s

    def __len__(self) -> int:
        return len(self.names)

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def select(self, names: Sequence[str]) -> ActuatorLimits:
        """Return the limits of ``names`` (each one of :attr:`names`), in that order."""
        idx = [self.names.index(n) for n in names]
        return ActuatorLimits(tuple(names), *(a[idx].copy() for a in self._arrays()))

    def updated(self, other: ActuatorLimits) -> ActuatorLimits:
        """Return these limits with ``other``'s rows replacing those of the same names."""
        arrays = [a.copy() for a in self._arrays()]
        for j, name in enumerate(other.names):
            i = self.names.index(name)
            for mine, theirs in zip(arrays, other._arrays(), strict=True):
                mine[i] = theirs[j]
        return ActuatorLimits(self.names, *arrays)

    def intersect(self, other: ActuatorLimits) -> ActuatorLimits:
        """Return these limits narrowed by ``other`` for the inputs both name.

        Raises
        ------
        ValueError
            Naming the input whose position ranges do not overlap.
        """
        lo, hi, r_lo, r_hi = (a.copy() for a in self._arrays())
        for j, name in enumerate(other.names):
            if name not in self.names:
                continue
            i = self.names.index(name)
            lo[i], hi[i] = max(lo[i], other.position_min[j]), min(hi[i], other.position_max[j])
            r_lo[i], r_hi[i] = max(r_lo[i], other.rate_min_per_s[j]), min(r_hi[i],
                                                                         other.rate_max_per_s[j])
            if not lo[i] < hi[i]:
                raise ValueError(f"{name}: limits {self.position_min[i]:g}.."
                                 f"{self.position_max[i]:g} do not overlap the actuator's "
                                 f"{other.position_min[j]:g}..{other.position_max[j]:g}")
        return ActuatorLimits(self.names, lo, hi, r_lo, r_hi)

    def shifted(self, offset: npt.ArrayLike) -> ActuatorLimits:
        """Return the limits in a frame moved by ``offset`` (positions minus it; e.g. the trim)."""
        u0 = np.asarray(offset, dtype=np.float64)
        return ActuatorLimits.from_values(self.names, self.position_min - u0,
                                          self.position_max - u0, self.rate_min_per_s,
                                          self.rate_max_per_s)

    def clip(self, u_cmd: npt.ArrayLike, u_prev: npt.ArrayLike, dT: float) -> FloatArray:
        """Clip a command to the position limits and to one step's rate from ``u_prev``.

        When the two disagree (``u_prev`` outside the position range) the position limit wins.
        """
        prev = np.asarray(u_prev, dtype=np.float64)
        lo = np.maximum(self.position_min, prev + self.rate_min_per_s * dT)
        hi = np.minimum(self.position_max, prev + self.rate_max_per_s * dT)
        lo = np.minimum(lo, self.position_max)
        hi = np.maximum(hi, self.position_min)
        return np.clip(np.asarray(u_cmd, dtype=np.float64), lo, hi)

    def position_violations(self, u: npt.ArrayLike, tol: float = 0.0) -> npt.NDArray[np.bool_]:
        """Return per input whether ``u`` lies outside its position limits by more than ``tol``."""
        x = np.asarray(u, dtype=np.float64)
        return (x < self.position_min - tol) | (x > self.position_max + tol)

    def rate_violations(self, u: npt.ArrayLike, u_prev: npt.ArrayLike, dT: float,
                        tol: float = 0.0) -> npt.NDArray[np.bool_]:
        """Return per input whether the move from ``u_prev`` to ``u`` exceeds one step's rate."""
        move = np.asarray(u, dtype=np.float64) - np.asarray(u_prev, dtype=np.float64)
        return (move > self.rate_max_per_s * dT + tol) | (move < self.rate_min_per_s * dT - tol)

    def validate(self) -> None:
        """Check the limits.

        Raises
        ------
        ValueError
            Naming the input, when a bound is NaN, position_min ≥ position_max, or a rate bound
            does not let the actuator move (rate_max ≤ 0 or rate_min ≥ 0).
        """
        for i, name in enumerate(self.names):
            lo, hi = self.position_min[i], self.position_max[i]
            r_lo, r_hi = self.rate_min_per_s[i], self.rate_max_per_s[i]
            if np.isnan([lo, hi, r_lo, r_hi]).any():
                raise ValueError(f"input {name!r}: limits must not be NaN")
            if lo >= hi:
                raise ValueError(f"input {name!r}: position_min {lo} ≥ position_max {hi}")
            if r_hi <= 0.0 or r_lo >= 0.0:
                raise ValueError(
                    f"input {name!r}: need rate_min_per_s < 0 < rate_max_per_s, got {r_lo}, {r_hi}"
                )

    def rate_per_step(self, dT: float) -> tuple[FloatArray, FloatArray]:
        """Per-step rate bounds (ΔU_min, ΔU_max) = rate · dT.

        Parameters
        ----------
        dT : float
            Sampling time in seconds.

        Returns
        -------
        tuple of FloatArray
            Lower and upper per-step increments, shape (m,).

        Raises
        ------
        ValueError
            If dT ≤ 0, or naming the input whose rate · dT cannot move it in one step.
        """
        if not dT > 0.0:
            raise ValueError(f"dT must be positive, got {dT}")
        lo, hi = self.rate_min_per_s * dT, self.rate_max_per_s * dT
        for i, name in enumerate(self.names):
            if hi[i] <= 0.0 or lo[i] >= 0.0:
                raise ValueError(f"input {name!r}: rate · dT = ({lo[i]}, {hi[i]}) cannot move it")
        return lo, hi

    def box(self, u_prev: npt.ArrayLike, dT: float) -> tuple[FloatArray, FloatArray]:
        """Bounds of the next input: position ∩ [u_prev + ΔU_min, u_prev + ΔU_max].

        Returns
        -------
        tuple of FloatArray
            Lower and upper bounds, shape (m,); lower > upper where the box is empty.
        """
        u = np.asarray(u_prev, dtype=np.float64)
        d_lo, d_hi = self.rate_per_step(dT)
        return np.maximum(self.position_min, u + d_lo), np.minimum(self.position_max, u + d_hi)

    def nearest_admissible(
        self, u: npt.ArrayLike, u_prev: npt.ArrayLike, dT: float
    ) -> tuple[FloatArray, bool]:
        """Nearest point to u in the position ∩ rate box (the fallback input).

        Where the box is empty (u_prev too far outside the position limits to return in one
        step), the rate limit wins: the rate-feasible point nearest to the position box.

        Returns
        -------
        u_out : FloatArray
            The admissible input, shape (m,).
        box_empty : bool
            Whether some coordinate had an empty box.
        """
        u_ = np.asarray(u, dtype=np.float64)
        prev = np.asarray(u_prev, dtype=np.float64)
        d_lo, d_hi = self.rate_per_step(dT)
        lo = np.maximum(self.position_min, prev + d_lo)  # self.box(prev, dT)
        hi = np.minimum(self.position_max, prev + d_hi)
        empty = lo > hi
        if not empty.any():
            return np.minimum(np.maximum(u_, lo), hi), False  # np.clip(u, lo, hi), faster
        out = np.clip(u_, lo, np.maximum(lo, hi))
        nearest = np.clip(
            np.clip(u_, self.position_min, self.position_max), prev + d_lo, prev + d_hi
        )
        out[empty] = nearest[empty]
        return out, True


def _interleaved_rows(upper: FloatArray, lower: FloatArray) -> FloatArray:
    """Rows +eᵢ, −eᵢ for i = 1 … m; a zero row where the bound is infinite."""
    eye = np.eye(upper.size)
    rows = np.empty((2 * upper.size, upper.size))
    rows[0::2] = eye * np.isfinite(upper)[:, None]
    rows[1::2] = -eye * np.isfinite(lower)[:, None]
    return rows


def _finite(values: FloatArray) -> FloatArray:
    return np.where(np.isfinite(values), values, 0.0)


@dataclass(frozen=True, eq=False)
class EfficientConstraints:
    """M U ≤ γ for the efficient MPC (eq. 36, 38): 4m rows, N_c = 1.

    Rows, for i = 1 … m: Uᵢ ≤ U_max,ᵢ; −Uᵢ ≤ −U_min,ᵢ; then Uᵢ ≤ U_prev,ᵢ + ΔU_max,ᵢ;
    −Uᵢ ≤ −U_prev,ᵢ − ΔU_min,ᵢ. M is fixed; :meth:`gamma` follows U_prev.

    Attributes
    ----------
    limits : ActuatorLimits
        The limits.
    dT : float
        Sampling time in seconds.
    M : FloatArray
        Constraint map, shape (4m, m).
    """

    limits: ActuatorLimits
    dT: float
    M: FloatArray = field(init=False)
    _base: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        lim = self.limits
        d_lo, d_hi = lim.rate_per_step(self.dT)
        M = np.vstack(
            [
                _interleaved_rows(lim.position_max, lim.position_min),
                _interleaved_rows(d_hi, d_lo),
            ]
        )
        object.__setattr__(self, "M", M)
        # γ with U_prev = 0: the position rows as they stay, the rate rows before U_prev is added
        base = np.empty(4 * lim.m)
        base[0 : 2 * lim.m : 2] = lim.position_max
        base[1 : 2 * lim.m : 2] = -lim.position_min
        base[2 * lim.m :: 2] = d_hi
        base[2 * lim.m + 1 :: 2] = -d_lo
        object.__setattr__(self, "_base", base)

    def gamma(self, u_prev: npt.ArrayLike) -> FloatArray:
        """γ(U_prev), shape (4m,); 0 on the zero rows of absent bounds."""
        return self.gamma_checked(u_prev)[0]

    def gamma_checked(self, u_prev: npt.ArrayLike) -> tuple[FloatArray, bool]:
        """γ(U_prev) and whether every bound was finite before absent ones became 0.

        False means an absent bound or a non-finite U_prev; then the box of
        :meth:`ActuatorLimits.nearest_admissible` is not the same set as M U ≤ γ.
        """
        m = self.limits.m
        u = np.asarray(u_prev, dtype=np.float64).reshape(m)
        g = self._base.copy()
        g[2 * m :: 2] += u  # ΔU_max + U_prev
        g[2 * m + 1 :: 2] -= u  # −ΔU_min − U_prev
        if all(map(math.isfinite, g.tolist())):  # for 4m values, faster than np.isfinite
            return g, True
        return _finite(g), False


@dataclass(frozen=True, eq=False)
class IntegralConstraints:
    """M̄ ΔU ≤ γ̄ for the integral-action MPC over N_c moves (eq. 37, 39).

    ΔU = [ΔU₁; …; ΔU_Nc] (m·N_c). Row blocks, each m·N_c rows: ΔU ≤ ΔU_max; −ΔU ≤ −ΔU_min;
    L ΔU ≤ U_max − U_prev; −L ΔU ≤ U_prev − U_min, where L = tril(1_{Nc×Nc}) ⊗ I_m sums the
    moves, so U_prev + (L ΔU)_j is the position after move j.

    Attributes
    ----------
    limits : ActuatorLimits
        The limits.
    dT : float
        Sampling time in seconds.
    n_c : int
        Control horizon in steps.
    M : FloatArray
        Constraint map M̄, shape (4m·N_c, m·N_c).
    """

    limits: ActuatorLimits
    dT: float
    n_c: int
    M: FloatArray = field(init=False)
    _base: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.n_c < 1:
            raise ValueError(f"n_c must be ≥ 1, got {self.n_c}")
        lim = self.limits
        d_lo, d_hi = lim.rate_per_step(self.dT)
        eye = np.eye(lim.m * self.n_c)
        cumulative = np.kron(np.tril(np.ones((self.n_c, self.n_c))), np.eye(lim.m))
        masks = [
            np.tile(np.isfinite(b), self.n_c).astype(float)[:, None]
            for b in (d_hi, d_lo, lim.position_max, lim.position_min)
        ]
        M = np.vstack(
            [masks[0] * eye, -masks[1] * eye, masks[2] * cumulative, -masks[3] * cumulative]
        )
        object.__setattr__(self, "M", M)
        # γ̄ with U_prev = 0; the position blocks get −U_prev and +U_prev
        blocks = (d_hi, -d_lo, lim.position_max, -lim.position_min)
        object.__setattr__(self, "_base", np.concatenate([np.tile(b, self.n_c) for b in blocks]))

    def gamma(self, u_prev: npt.ArrayLike) -> FloatArray:
        """γ̄(U_prev), shape (4m·N_c,); 0 on the zero rows of absent bounds."""
        lim = self.limits
        u = np.asarray(u_prev, dtype=np.float64).reshape(lim.m)
        g = self._base.copy()
        rows = lim.m * self.n_c
        g[2 * rows : 3 * rows].reshape(self.n_c, lim.m)[:] -= u  # U_max − U_prev
        g[3 * rows :].reshape(self.n_c, lim.m)[:] += u  # U_prev − U_min
        return g if np.isfinite(g).all() else _finite(g)
