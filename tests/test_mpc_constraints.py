"""Constraint maps M U ≤ γ (eq. 36, 38) and M̄ ΔU ≤ γ̄ (eq. 37, 39) against direct checks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from controllers.mpc.constraints import ActuatorLimits, EfficientConstraints, IntegralConstraints

DT_S = 0.01
TRIM = np.array([0.06, -0.039])  # Table 5.2: δ_t0, δ_e0

# Table 5.1 as deviations from trim (throttle 0…1 and elevator ±0.4363 rad absolute).
TABLE_5_1 = ActuatorLimits.from_values(
    ("throttle", "elevator"),
    position_min=np.array([0.0, -0.4363]) - TRIM,
    position_max=np.array([1.0, 0.4363]) - TRIM,
    rate_min_per_s=[-4.0, -1.04],
    rate_max_per_s=[4.0, 1.04],
)


def box_margin(limits, u, u_prev, dt):
    """Smallest slack of the position and rate bounds (negative: violated)."""
    d_lo, d_hi = limits.rate_per_step(dt)
    return min(
        np.min(limits.position_max - u),
        np.min(u - limits.position_min),
        np.min(d_hi - (u - u_prev)),
        np.min((u - u_prev) - d_lo),
    )


def test_rate_limits_are_per_second():
    lo, hi = TABLE_5_1.rate_per_step(DT_S)
    np.testing.assert_allclose(hi, [0.04, 0.0104], rtol=1e-12)
    np.testing.assert_allclose(lo, [-0.04, -0.0104], rtol=1e-12)
    one = ActuatorLimits.from_values(("a",), -1, 1, -0.8, 0.8)
    np.testing.assert_allclose(one.rate_per_step(0.05)[1], [0.04])  # Table 5.10: 0.8/s × 0.05 s


def test_efficient_map_matches_eq_38():
    cons = EfficientConstraints(TABLE_5_1, DT_S)
    expected_M = np.array(
        [[1, 0], [-1, 0], [0, 1], [0, -1], [1, 0], [-1, 0], [0, 1], [0, -1]], dtype=float
    )
    np.testing.assert_array_equal(cons.M, expected_M)
    u_prev = np.array([0.1, -0.2])
    lim = TABLE_5_1
    expected_gamma = [
        lim.position_max[0],
        -lim.position_min[0],
        lim.position_max[1],
        -lim.position_min[1],
        0.04 + 0.1,
        0.04 - 0.1,
        0.0104 - 0.2,
        0.0104 + 0.2,
    ]
    np.testing.assert_allclose(cons.gamma(u_prev), expected_gamma, rtol=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    u=st.lists(st.floats(-1.5, 1.5), min_size=2, max_size=2),
    u_prev=st.lists(st.floats(-0.5, 1.0), min_size=2, max_size=2),
)
def test_efficient_map_is_the_box(u, u_prev):
    cons = EfficientConstraints(TABLE_5_1, DT_S)
    u_, prev = np.array(u), np.array(u_prev)
    margin = box_margin(TABLE_5_1, u_, prev, DT_S)
    assume(abs(margin) > 1e-12)  # rounding decides exact boundary cases either way
    assert bool(np.all(cons.M @ u_ <= cons.gamma(prev))) == (margin > 0)


@settings(max_examples=200, deadline=None)
@given(
    n_c=st.integers(1, 4),
    moves=st.lists(st.floats(-0.06, 0.06), min_size=8, max_size=8),
    u_prev=st.lists(st.floats(-0.1, 0.9), min_size=2, max_size=2),
)
def test_integral_map_is_positions_and_moves(n_c, moves, u_prev):
    cons = IntegralConstraints(TABLE_5_1, DT_S, n_c)
    assert cons.M.shape == (4 * 2 * n_c, 2 * n_c)
    dU = np.array(moves[: 2 * n_c])
    prev = np.array(u_prev)
    margins = []
    u = prev.copy()
    for j in range(n_c):
        step = dU[2 * j : 2 * j + 2]
        margins.append(box_margin(TABLE_5_1, u + step, u, DT_S))
        u = u + step
    assume(min(abs(v) for v in margins) > 1e-12)
    assert bool(np.all(cons.M @ dU <= cons.gamma(prev))) == (min(margins) > 0)


def test_integral_map_is_block_lower_triangular():
    cons = IntegralConstraints(TABLE_5_1, DT_S, 3)
    m_nc = 6
    position_upper = cons.M[2 * m_nc : 3 * m_nc]
    np.testing.assert_array_equal(position_upper, np.kron(np.tril(np.ones((3, 3))), np.eye(2)))
    np.testing.assert_array_equal(cons.M[:m_nc], np.eye(m_nc))
    np.testing.assert_array_equal(cons.M[3 * m_nc :], -position_upper)


def test_zero_bound_is_enforced_not_dropped():
    # absolute throttle 0 ≤ δ_t ≤ 1: the thesis's sgn(0) = 0 would drop the lower bound
    limits = ActuatorLimits.from_values(("throttle",), 0.0, 1.0, -4.0, 4.0)
    cons = EfficientConstraints(limits, DT_S)
    assert np.all(np.any(cons.M != 0, axis=1))
    assert not np.all(cons.M @ np.array([-0.01]) <= cons.gamma([0.0]))


def test_absent_bounds_give_zero_rows_with_zero_gamma():
    limits = ActuatorLimits.from_values(
        ("a", "b"), [-1, -np.inf], [1, np.inf], [-2, -np.inf], [2, np.inf]
    )
    cons = EfficientConstraints(limits, DT_S)
    zero = ~np.any(cons.M != 0, axis=1)
    np.testing.assert_array_equal(np.flatnonzero(zero), [2, 3, 6, 7])
    assert np.all(cons.gamma([0.3, 100.0])[zero] == 0.0)
    bar = IntegralConstraints(limits, DT_S, 2)
    assert np.all(np.isfinite(bar.gamma([0.3, 100.0])))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"position_min": [0.5, -1], "position_max": [0.5, 1]}, "'throttle'.*position_min"),
        ({"position_min": [0, 2], "position_max": [1, 1]}, "'elevator'.*position_min"),
        ({"rate_max_per_s": [4.0, 0.0]}, "'elevator'.*rate"),
        ({"rate_min_per_s": [0.0, -1.0]}, "'throttle'.*rate"),
        ({"position_max": [np.nan, 1]}, "'throttle'.*NaN"),
    ],
)
def test_validation_names_the_input(kwargs, message):
    values = {
        "position_min": [0.0, -0.4],
        "position_max": [1.0, 0.4],
        "rate_min_per_s": [-4.0, -1.0],
        "rate_max_per_s": [4.0, 1.0],
    }
    values.update(kwargs)
    with pytest.raises(ValueError, match=message):
        ActuatorLimits.from_values(("throttle", "elevator"), **values)


def test_rate_too_small_to_move_in_one_step():
    limits = ActuatorLimits.from_values(("elevator",), -0.4, 0.4, -1e-300, 1e-300)
    with pytest.raises(ValueError, match="'elevator'.*cannot move"):
        limits.rate_per_step(1e-30)  # underflows to 0
    with pytest.raises(ValueError, match="dT"):
        TABLE_5_1.rate_per_step(0.0)


def test_nearest_admissible():
    lim = TABLE_5_1
    u, empty = lim.nearest_admissible([5.0, -5.0], [0.5, 0.0], DT_S)
    np.testing.assert_allclose(u, [0.54, -0.0104])
    assert not empty
    # previous throttle 0.3 above its limit 0.94: the box is empty, the rate limit wins
    u, empty = lim.nearest_admissible([0.0, 0.0], [1.24, 0.0], DT_S)
    assert empty
    np.testing.assert_allclose(u, [1.20, 0.0])


def written_out_gamma(limits, u_prev, dt, n_c=None):
    """γ (efficient) or γ̄ (integral, n_c moves) as eq. 38 / 39 spell it, bound by bound."""
    d_lo, d_hi = limits.rate_per_step(dt)
    u = np.asarray(u_prev, dtype=float)
    if n_c is None:
        g = np.empty(4 * limits.m)
        g[0 : 2 * limits.m : 2] = limits.position_max
        g[1 : 2 * limits.m : 2] = -limits.position_min
        g[2 * limits.m :: 2] = d_hi + u
        g[2 * limits.m + 1 :: 2] = -d_lo - u
    else:
        blocks = (d_hi, -d_lo, limits.position_max - u, u - limits.position_min)
        g = np.concatenate([np.tile(b, n_c) for b in blocks])
    return np.where(np.isfinite(g), g, 0.0)


MIXED = ActuatorLimits.from_values(
    ("a", "b", "c"), [-1, -np.inf, 0.0], [1, np.inf, 0.7], [-2, -np.inf, -0.5], [2, 3.0, np.inf]
)


@pytest.mark.parametrize("limits", [TABLE_5_1, MIXED], ids=["table-5.1", "absent-bounds"])
@settings(max_examples=100, deadline=None)
@given(data=st.data())
def test_precomputed_gamma_is_the_written_out_one(limits, data):
    """γ from the offline base equals eq. 38/39 bit for bit, also with a NaN or ∞ U_prev."""
    values = st.one_of(st.floats(-2.0, 2.0), st.sampled_from([np.nan, np.inf, -np.inf]))
    u_prev = np.array(data.draw(st.lists(values, min_size=limits.m, max_size=limits.m)))
    cons = EfficientConstraints(limits, DT_S)
    with np.errstate(invalid="ignore"):  # ∞ − ∞ on absent bounds: those rows become 0
        gamma, is_box = cons.gamma_checked(u_prev)
        np.testing.assert_array_equal(gamma, written_out_gamma(limits, u_prev, DT_S))
        np.testing.assert_array_equal(cons.gamma(u_prev), gamma)
        assert is_box == (bool(np.all(np.isfinite(u_prev))) and limits is TABLE_5_1)
        for n_c in (1, 3):
            bar = IntegralConstraints(limits, DT_S, n_c)
            expected = written_out_gamma(limits, u_prev, DT_S, n_c)
            np.testing.assert_array_equal(bar.gamma(u_prev), expected)


@settings(max_examples=200, deadline=None)
@given(
    u=st.lists(st.floats(-3.0, 3.0), min_size=2, max_size=2),
    u_prev=st.lists(st.floats(-1.5, 1.5), min_size=2, max_size=2),
)
def test_nearest_admissible_is_the_clipped_box(u, u_prev):
    """The fast path (box not empty) is np.clip onto the box, bit for bit."""
    lo, hi = TABLE_5_1.box(u_prev, DT_S)
    out, empty = TABLE_5_1.nearest_admissible(u, u_prev, DT_S)
    assert empty == bool(np.any(lo > hi))
    if not empty:
        np.testing.assert_array_equal(out, np.clip(u, lo, hi))
    else:
        np.testing.assert_array_equal(out[lo <= hi], np.clip(u, lo, hi)[lo <= hi])


def test_limits_clip_count_and_compare_as_the_loop_needs() -> None:
    lim = ActuatorLimits.symmetric(("throttle", "elevator"), [0.0, -0.4363], [1.0, 0.4363],
                                   [0.8, 1.04])
    # position wins over rate when u_prev lies outside the range
    u = lim.clip([2.0, -1.0], [1.2, 0.0], 0.1)
    np.testing.assert_allclose(u, [1.0, -0.104])
    assert lim.position_violations([1.0 + 2e-9, 0.0], tol=1e-9).tolist() == [True, False]
    assert lim.rate_violations([0.5 + 0.08, -0.104 - 1e-6], [0.5, 0.0], 0.1,
                               tol=1e-9).tolist() == [False, True]
    assert lim == ActuatorLimits.symmetric(("throttle", "elevator"), [0.0, -0.4363],
                                           [1.0, 0.4363], [0.8, 1.04])
    assert lim != lim.select(["elevator", "throttle"])
    slow = lim.updated(ActuatorLimits.symmetric(("elevator",), [-0.2], [0.2], [0.5]))
    np.testing.assert_allclose(slow.rate_max_per_s, [0.8, 0.5])
    np.testing.assert_allclose(slow.shifted([0.5, -0.02]).position_min, [-0.5, -0.18])
