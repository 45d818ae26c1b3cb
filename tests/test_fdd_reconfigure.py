"""Reconfiguration (eq. 58) and its alternatives."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from controllers.fdd.reconfigure import (
    reconfigure,
    reconfigured_input,
    reconfigured_input_from_loe,
    scaled_input,
)


def test_eq58_adds_the_undelivered_part_of_the_previous_input():
    out = reconfigured_input([0.1, -0.2], u_prev=[0.3, 0.4], u_f_hat=[0.2, 0.1])
    assert_allclose(out, [0.2, 0.1])


@settings(max_examples=50, deadline=None)
@given(f=st.floats(-0.9, 0.0), u_unc=st.floats(-1.0, 1.0))
def test_eq58_fixed_point_delivers_the_nominal_input(f, u_unc):
    # With an exact effective-input estimate, iterating eq. (58) makes (1 + f) u → u_unc.
    u = 0.0
    for _ in range(400):
        u = float(reconfigured_input([u_unc], [u], [(1.0 + f) * u])[0])
    assert (1.0 + f) * u == pytest.approx(u_unc, abs=1e-9)
    assert float(scaled_input([u_unc], [f])[0]) * (1.0 + f) == pytest.approx(u_unc, abs=1e-12)
    assert_allclose(reconfigured_input_from_loe([u_unc], [u], [f]),
                    reconfigured_input([u_unc], [u], [(1.0 + f) * u]), atol=1e-15)


def test_scaled_input_floors_the_effectiveness_and_dispatch():
    assert_allclose(scaled_input([1.0], [-1.0]), [10.0])
    assert_allclose(scaled_input([1.0], [-1.0], min_effectiveness=0.5), [2.0])
    with pytest.raises(ValueError, match="min_effectiveness"):
        scaled_input([1.0], [0.0], min_effectiveness=0.0)
    args = dict(u_prev=np.array([0.3]), u_f_hat=np.array([0.2]), loe_hat=np.array([-0.5]))
    assert_allclose(reconfigure("off", [0.1], **args), [0.1])
    assert_allclose(reconfigure("eq58", [0.1], **args), [0.2])
    assert_allclose(reconfigure("eq58_loe", [0.1], **args), [0.25])
    assert_allclose(reconfigure("scaled", [0.1], **args), [0.2])
    with pytest.raises(ValueError, match="unknown reconfiguration"):
        reconfigure("later", [0.1], **args)  # type: ignore[arg-type]
