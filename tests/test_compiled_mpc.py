"""The compiled efficient-MPC step against the numpy reference (controllers.mpc.compiled).

A closed loop on the thesis's F-16 longitudinal model (§4.2.2) is flown twice, by an
EfficientMPC and by its compiled twin, with setpoint steps that drive both surfaces onto their
position and rate limits, a reconfiguration shift on some steps, a NaN state on one (the hold)
and a reset: every input and every StepInfo field must agree (inputs to 1e-12), for each solver
with a compiled kernel, with a box whose bounds are all finite and with one that is not.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_mpc_controllers import A_C, B_C, LIMITS, R_STABLE, TRIM_U, efficient

from controllers.mpc import ActuatorLimits, EfficientMPC, StepMode
from controllers.mpc.compiled import CompiledEfficientMPC, compile_efficient
from controllers.mpc.model import discretize

OPEN_LIMITS = ActuatorLimits.from_values(  # no upper throttle stop, no elevator rate bound
    ("throttle", "elevator"), position_min=np.array([0.0, -0.4363]) - TRIM_U,
    position_max=[np.inf, 0.4363 - TRIM_U[1]], rate_min_per_s=[-4.0, -np.inf],
    rate_max_per_s=[4.0, np.inf])


def fly(mpc: EfficientMPC, steps: int, seed: int) -> list[tuple[np.ndarray, object]]:
    """Close the loop on the discrete model; return (u, info) per step."""
    A, B = discretize(A_C, B_C, mpc.dT)
    rng = np.random.default_rng(seed)
    x = np.zeros(A.shape[0])
    u = np.zeros(2)
    out = []
    for k in range(steps):
        level = 0.0 if k < 60 else 300.0 if k < steps // 2 else -200.0
        setpoint = np.array([level, 0.0 if k < 60 else 20.0 * np.sin(0.02 * k)])
        x_hat = x + 1e-3 * rng.standard_normal(x.size)
        if k == 37:
            x_hat[2] = np.nan  # a NaN estimate: hold, no QP
        shift = 0.05 * rng.standard_normal(2) if k % 3 == 0 else None
        u, info = mpc.step(x_hat, setpoint, u, shift)
        out.append((u.copy(), info))
        x = A @ x + B @ u
    return out


@pytest.mark.parametrize("limits", [LIMITS, OPEN_LIMITS], ids=["box", "open"])
@pytest.mark.parametrize("solver", ["hildreth", "pqp", "active_set"])
def test_the_compiled_step_equals_the_reference(solver: str, limits: ActuatorLimits) -> None:
    ref = efficient(R=R_STABLE, limits=limits, solver=solver)
    twin = efficient(R=R_STABLE, limits=limits, solver=solver)
    assert compile_efficient(twin) and isinstance(twin, CompiledEfficientMPC)
    modes = set()
    for run in range(2):
        a, b = fly(ref, 300, run), fly(twin, 300, run)
        for k, ((u_a, i_a), (u_b, i_b)) in enumerate(zip(a, b, strict=True)):
            where = f"{solver} run {run} step {k}"
            np.testing.assert_allclose(u_b, u_a, rtol=0, atol=1e-12, err_msg=where)
            assert (i_b.mode, i_b.status, i_b.iterations, i_b.box_empty) == (
                i_a.mode, i_a.status, i_a.iterations, i_a.box_empty), where
            np.testing.assert_allclose(i_b.u_unconstrained, i_a.u_unconstrained, rtol=0,
                                       atol=1e-12, err_msg=where)
            modes.add(i_a.mode)
        assert twin.fallback_count == ref.fallback_count
        ref.reset()
        twin.reset()
    # the limits bound (PQP stalls on this model: capped, contained by the fallback), the hold ran
    expected = {StepMode.FALLBACK} if solver == "pqp" else {StepMode.SOLVED_QP, StepMode.FALLBACK}
    assert expected <= modes, modes


def test_an_unconstrained_mpc_stays_the_reference() -> None:
    mpc = efficient(R=R_STABLE)
    assert not compile_efficient(mpc) and type(mpc) is EfficientMPC
