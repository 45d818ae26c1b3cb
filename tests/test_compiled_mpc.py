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
from test_mpc_controllers import A_C, B_C, LIMITS, R_I, R_STABLE, TRIM_U, efficient, integral

from controllers.mpc import ActuatorLimits, EfficientMPC, IntegralMPC, StepMode
from controllers.mpc.compiled import CompiledEfficientMPC, CompiledIntegralMPC, compile_mpc
from controllers.mpc.model import discretize

OPEN_LIMITS = ActuatorLimits.from_values(  # no upper throttle stop, no elevator rate bound
    ("throttle", "elevator"), position_min=np.array([0.0, -0.4363]) - TRIM_U,
    position_max=[np.inf, 0.4363 - TRIM_U[1]], rate_min_per_s=[-4.0, -np.inf],
    rate_max_per_s=[4.0, np.inf])


def fly(mpc: EfficientMPC | IntegralMPC, steps: int, seed: int
        ) -> list[tuple[np.ndarray, object]]:
    """Close the loop on the discrete model; return (u, info) per step.

    The integral-action MPC gets no reconfiguration shift, and a setpoint trajectory over its
    horizon on some steps (its other calling convention).
    """
    A, B = discretize(A_C, B_C, mpc.dT)
    integral_action = isinstance(mpc, IntegralMPC)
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
        if integral_action:
            if k % 5 == 0:  # a trajectory over the horizon instead of a held setpoint
                setpoint = setpoint + np.outer(np.arange(mpc.n_p), [1.0, 0.1])
            u, info = mpc.step(x_hat, setpoint, u)
        else:
            shift = 0.05 * rng.standard_normal(2) if k % 3 == 0 else None
            u, info = mpc.step(x_hat, setpoint, u, shift)
        out.append((u.copy(), info))
        x = A @ x + B @ u
    return out


def build(kind: str, solver: str, limits: ActuatorLimits) -> EfficientMPC | IntegralMPC:
    if kind == "efficient":
        return efficient(R=R_STABLE, limits=limits, solver=solver,
                         solver_options={"max_iter": 2000})
    return integral(R=R_I, limits=limits, solver=solver, solver_options={"max_iter": 3000})


@pytest.mark.parametrize("limits", [LIMITS, OPEN_LIMITS], ids=["box", "open"])
@pytest.mark.parametrize("solver", ["hildreth", "pqp", "active_set"])
@pytest.mark.parametrize("kind", ["efficient", "integral"])
def test_the_compiled_step_equals_the_reference(kind: str, solver: str,
                                                limits: ActuatorLimits) -> None:
    ref, twin = build(kind, solver, limits), build(kind, solver, limits)
    assert compile_mpc(twin)
    assert isinstance(twin, CompiledEfficientMPC if kind == "efficient" else CompiledIntegralMPC)
    modes = set()
    steps = 300 if kind == "efficient" else 120
    for run in range(2):
        a, b = fly(ref, steps, run), fly(twin, steps, run)
        for k, ((u_a, i_a), (u_b, i_b)) in enumerate(zip(a, b, strict=True)):
            where = f"{kind} {solver} run {run} step {k}"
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


def test_an_integral_mpc_remembers_its_last_finite_state() -> None:
    # a NaN estimate must not poison the next Δx: the twin keeps the reference's x̂_{k−1}
    ref, twin = build("integral", "hildreth", LIMITS), build("integral", "hildreth", LIMITS)
    assert compile_mpc(twin)
    x = np.linspace(0.0, 1.0, 7)
    for mpc in (ref, twin):
        mpc.step(x, [10.0, 0.0], np.zeros(2))
        mpc.step(np.full(7, np.nan), [10.0, 0.0], np.zeros(2))
    u_ref, _ = ref.step(x + 0.5, [10.0, 0.0], np.zeros(2))
    u_twin, _ = twin.step(x + 0.5, [10.0, 0.0], np.zeros(2))
    np.testing.assert_allclose(u_twin, u_ref, rtol=0, atol=1e-12)


def test_an_unconstrained_mpc_stays_the_reference() -> None:
    mpc = efficient(R=R_STABLE)
    assert not compile_mpc(mpc) and type(mpc) is EfficientMPC
