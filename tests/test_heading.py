"""The cascaded heading-to-roll loop of thesis §5.1.2 (controllers/heading.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from controllers.heading import THESIS_PHI_MAX_RAD, THESIS_PRECOMPENSATOR, HeadingLoop, wrap_angle

G_MPS2 = 9.81
V_MPS = 152.4


@given(st.floats(-50.0, 50.0))
def test_wrap_angle_is_in_range_and_equivalent(angle: float) -> None:
    w = wrap_angle(angle)
    assert -math.pi < w <= math.pi
    assert math.isclose(math.cos(w), math.cos(angle), abs_tol=1e-9)
    assert math.isclose(math.sin(w), math.sin(angle), abs_tol=1e-9)


def test_wrap_angle_edges() -> None:
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(2 * math.pi - 0.01) == pytest.approx(-0.01)


def test_proportional_law_with_precompensator_and_clip() -> None:
    loop = HeadingLoop(k_p=0.8, dt_s=0.01, precompensator=7.5, phi_max_rad=0.3)
    # small error: phi_sp = N * K_p * e, linear
    assert loop.step(0.02, 0.0) == pytest.approx(7.5 * 0.8 * 0.02)
    # large errors saturate at +-phi_max, with the sign of the error
    assert loop.step(0.5, 0.0) == pytest.approx(0.3)
    assert loop.step(-0.5, 0.0) == pytest.approx(-0.3)
    # N and K_p enter only as their product
    other = HeadingLoop(k_p=7.5 * 0.8, dt_s=0.01, precompensator=1.0, phi_max_rad=0.3)
    assert other.step(0.02, 0.0) == pytest.approx(HeadingLoop(
        k_p=0.8, dt_s=0.01, precompensator=7.5).step(0.02, 0.0))


def test_heading_error_is_wrapped() -> None:
    loop = HeadingLoop(k_p=1.0, dt_s=0.01, precompensator=1.0, phi_max_rad=1.0)
    # psi_ref just left of +pi, psi just right of -pi: the short way is -0.2 rad, not +2pi-0.2
    assert loop.step(math.pi - 0.1, -math.pi + 0.1) == pytest.approx(-0.2)


def test_derivative_acts_on_the_measurement() -> None:
    loop = HeadingLoop(k_p=1.0, k_d=2.0, dt_s=0.1, precompensator=1.0, phi_max_rad=10.0)
    assert loop.step(0.0, 0.0) == 0.0
    # a reference step gives no derivative kick: only K_p e
    assert loop.step(0.5, 0.0) == pytest.approx(0.5)
    # a heading change of 0.01 rad in 0.1 s gives -K_d * 0.1 rad/s
    assert loop.step(0.5, 0.01) == pytest.approx(0.49 - 2.0 * 0.1)


def test_integrator_does_not_wind_up_while_saturated() -> None:
    loop = HeadingLoop(k_p=1.0, k_i=0.5, dt_s=0.1, precompensator=1.0, phi_max_rad=0.3)
    for _ in range(100):
        assert loop.step(1.0, 0.0) == pytest.approx(0.3)
    assert loop.integral_rad_s == 0.0
    loop.reset()
    loop.step(0.1, 0.0)  # unsaturated: integrates
    assert loop.integral_rad_s == pytest.approx(0.01)


@pytest.mark.parametrize(("k_p", "k_i"), [(1.0, 0.0), (1.0, 0.005)], ids=["P", "PI"])
def test_closed_loop_turn_reaches_the_heading_within_the_bank_limit(k_p: float,
                                                                     k_i: float) -> None:
    """The outer loop on a coordinated turn psi' = g tan(phi) / V with a 1 s roll lag."""
    dt = 0.01
    loop = HeadingLoop(k_p=k_p, k_i=k_i, dt_s=dt)
    psi, phi = 0.0, 0.0
    target = math.radians(30.0)
    bank = []
    for _ in range(int(60.0 / dt)):
        phi_sp = loop.step(target, psi)
        bank.append(phi_sp)
        phi += dt * (phi_sp - phi) / 1.0
        psi += dt * G_MPS2 * math.tan(phi) / V_MPS
    assert max(np.abs(bank)) <= THESIS_PHI_MAX_RAD + 1e-15
    assert max(bank) == pytest.approx(THESIS_PHI_MAX_RAD)  # it saturates on a 30 deg change
    assert_allclose(psi, target, atol=2e-3)


def test_thesis_values() -> None:
    assert THESIS_PRECOMPENSATOR == 7.5 and THESIS_PHI_MAX_RAD == 0.3
    loop = HeadingLoop(k_p=1.0, dt_s=0.01)
    # with K_p = 1 the loop leaves saturation at 0.3 / 7.5 = 0.04 rad of heading error
    assert loop.step(0.04, 0.0) == pytest.approx(0.3)
    assert loop.step(0.02, 0.0) == pytest.approx(0.15)


@pytest.mark.parametrize(("kwargs", "text"), [
    ({"k_p": -1.0}, "k_p"), ({"k_p": 1.0, "dt_s": 0.0}, "dt_s"),
    ({"k_p": 1.0, "precompensator": 0.0}, "precompensator"),
    ({"k_p": 1.0, "phi_max_rad": -0.1}, "phi_max_rad"), ({"k_p": 1.0, "k_i": math.nan}, "k_i"),
])
def test_invalid_settings_are_refused(kwargs: dict[str, float], text: str) -> None:
    settings = {"dt_s": 0.01, **kwargs}
    with pytest.raises(ValueError, match=text):
        HeadingLoop(**settings)
