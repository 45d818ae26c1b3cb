"""What of Table 2.3 and of the AFTI case (§5.1.3) reproduces, recorded (issue 19, item 4).

These tests pin the *status*: which printed numbers this code reproduces to three significant
figures and which it does not, so that a change that moves either (a model, the MPC, a fix that
makes Table 2.3 reproduce) fails here and is looked at. The searches behind the numbers are
``benchmarks/thesis_table_2_3_search.py`` and ``benchmarks/afti_horizon_orders.py``.

The AFTI closed loops are computed twice: by :class:`controllers.mpc.EfficientMPC` and by an
independent implementation of eqs. (14)-(19) here (φ(τ), Γ(τ) from one block exponential,
ERRATA (14); K = (GᵀQG + R)⁻¹GᵀQ; A − B K F).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.linalg
from numpy.testing import assert_allclose

from controllers.mpc import EfficientMPC, IntegralMPC
from flightsim.plants.library import load_model, to_si

THREE_FIGURES = 5e-4
"""A pole printed to three decimals is reproduced when a computed pole's real and imaginary parts
are each within this of the printed ones (:func:`nearest`)."""

# Table 2.3, closed loop, as printed (both members of each conjugate pair).
TABLE_2_3 = {
    5: (0.911 + 0.15j, 0.911 - 0.15j, 0.966 + 0.14j, 0.966 - 0.14j),
    10: (0.966 + 0.151j, 0.966 - 0.151j, 0.653 + 0.222j, 0.653 - 0.222j),
    30: (0.782 + 0.115j, 0.782 - 0.115j, 0.021 + 0j, 0.889 + 0j),
}
TABLE_2_3_OPEN = (0.971 + 0.147j, 0.971 - 0.147j, 0.881 + 0j, 0.999 + 0j)


def table_2_3_mpc(n_p: int, Q: np.ndarray | None = None, R: np.ndarray | None = None
                  ) -> IntegralMPC:
    """§2.7.2's setting: §4.2.6 reduced lateral model, dT 0.05 s, N_c 1; Q = R = I by default."""
    m = to_si(load_model("reduced_lateral"))
    return IntegralMPC.from_continuous(m.A, m.B, m.C, m.H, n_p=n_p, n_c=1,
                                       Q=np.eye(2) if Q is None else Q,
                                       R=np.eye(2) if R is None else R, dT=0.05)


def nearest(z: np.ndarray, printed: complex) -> float:
    """Distance to the nearest computed pole, max(|Δ re|, |Δ im|): 3 decimals agree at ≤ 5e-4."""
    d = z - printed
    return float(np.min(np.maximum(np.abs(d.real), np.abs(d.imag))))


def test_table_2_3_open_loop_reproduces_to_three_figures() -> None:
    m = to_si(load_model("reduced_lateral"))
    A = scipy.linalg.expm(m.A * 0.05)
    z = np.linalg.eigvals(A)
    assert all(nearest(z, p) < THREE_FIGURES for p in TABLE_2_3_OPEN)


def test_table_2_3_closed_loop_does_not_reproduce_with_identity_weights() -> None:
    """Q = R = I (the thesis names no other weights for §2.7): no printed closed-loop pole."""
    status = {n_p: [nearest(table_2_3_mpc(n_p).closed_loop_eigenvalues, p) < THREE_FIGURES
                    for p in printed] for n_p, printed in TABLE_2_3.items()}
    assert status == {5: [False] * 4, 10: [False] * 4, 30: [False] * 4}


def test_table_2_3_what_identity_weights_give_instead() -> None:
    """N_p 5 is unstable (ρ 1.0003, the thesis: stable); N_p 30 keeps the open-loop Dutch roll."""
    rho = {n: float(np.max(np.abs(table_2_3_mpc(n).closed_loop_eigenvalues))) for n in TABLE_2_3}
    assert rho[5] == pytest.approx(1.0003, abs=5e-5)
    assert rho[10] < 1.0 and rho[30] < 1.0
    z30 = table_2_3_mpc(30).closed_loop_eigenvalues
    assert nearest(z30, 0.970 + 0.148j) < THREE_FIGURES  # printed: 0.782 ± 0.115i
    assert nearest(z30, 0.782 + 0.115j) > 0.1


def test_table_2_3_closest_weights_found_are_still_far() -> None:
    """The search's best common weighting on (β, φ), N_c 1 (benchmarks/thesis_table_2_3_search.py).

    Q = diag(0.01, 215.4), R = diag(1, 100) brings the worst printed pole within 0.164 of a
    computed one over the three horizons, against 0.725 with Q = R = I: closer, not reproduced.
    """
    Q, R = np.diag([0.01, 10.0 ** (7.0 / 3.0)]), np.diag([1.0, 100.0])
    worst = max(nearest(table_2_3_mpc(n, Q, R).closed_loop_eigenvalues, p)
                for n, printed in TABLE_2_3.items() for p in printed)
    identity = max(nearest(table_2_3_mpc(n).closed_loop_eigenvalues, p)
                   for n, printed in TABLE_2_3.items() for p in printed)
    assert worst == pytest.approx(0.1636, abs=1e-4)
    assert identity == pytest.approx(0.725, abs=1e-3)


# --- AFTI F-16 (§5.1.3, Table 5.7) ------------------------------------------------------------

AFTI_HORIZONS = (0.15, 1.15, 6.0, 0.10, 1.0)
"""Table 5.7's N_p1 … N_p5, printed for (θ, u, φ, β, r)."""
AFTI_Q = np.diag([50.0, 538.1955, 50.0, 50.0, 50.0])  # 50 per (ft/s)² on u, in (m/s)²
AFTI_VARIANT = (0.15, 1.0, 1.15, 6.0, 0.10)
"""scenarios/thesis_afti_coupled_best_horizons.yaml's assignment (the printed u … r rotated)."""
AFTI_MOST_STABLE = (1.15, 1.0, 0.10, 0.15, 6.0)


@pytest.fixture(scope="module")
def afti_radii() -> dict[tuple[float, ...], float]:
    """Spectral radius of A − B K F for every assignment, by the independent eqs. (14)-(19)."""
    m = to_si(load_model("afti_f16_coupled"))
    n, k = m.B.shape
    HC = m.H @ m.C

    def transition(tau: float) -> tuple[np.ndarray, np.ndarray]:
        block = np.zeros((n + k, n + k))
        block[:n, :n], block[:n, n:] = m.A, m.B
        e = scipy.linalg.expm(block * tau)
        return e[:n, :n], e[:n, n:]

    rows = {(i, tau): tuple(HC[i] @ x for x in transition(tau))
            for i in range(5) for tau in AFTI_HORIZONS}
    A_d, B_d = transition(0.01)
    radii = {}
    for perm in itertools.permutations(AFTI_HORIZONS):
        F = np.array([rows[(i, tau)][0] for i, tau in enumerate(perm)])
        G = np.array([rows[(i, tau)][1] for i, tau in enumerate(perm)])
        K = np.linalg.solve(G.T @ AFTI_Q @ G + np.eye(k), G.T @ AFTI_Q)
        radii[perm] = float(np.max(np.abs(np.linalg.eigvals(A_d - B_d @ K @ F))))
    return radii


def test_afti_reference_matches_the_controller(afti_radii: dict[tuple[float, ...], float]
                                               ) -> None:
    m = to_si(load_model("afti_f16_coupled"))
    assert m.cvs == ("theta_rad", "u_mps", "phi_rad", "beta_rad", "r_radps")
    for perm in (AFTI_HORIZONS, AFTI_VARIANT, AFTI_MOST_STABLE):
        mpc = EfficientMPC(m.A, m.B, m.C, m.H, horizons_s=list(perm), Q=AFTI_Q, R=np.eye(6),
                           dT=0.01)
        rho = float(np.max(np.abs(mpc.closed_loop_eigenvalues)))
        assert_allclose(rho, afti_radii[perm], rtol=1e-9)


def test_afti_as_printed_is_unstable_and_49_reorderings_are_stable(
        afti_radii: dict[tuple[float, ...], float]) -> None:
    assert afti_radii[AFTI_HORIZONS] == pytest.approx(1.031, abs=5e-4)  # thesis: "stabilized"
    assert sum(rho < 1.0 for rho in afti_radii.values()) == 49
    best = min(afti_radii.values())
    assert best == pytest.approx(0.99718, abs=5e-6)
    # θ 1.15 s and u 1.0 s set the slowest pole; any lateral order but φ at 6 s ties for it
    tied = {p for p, rho in afti_radii.items() if rho - best < 1e-12}
    assert tied == {(1.15, 1.0, *lat) for lat in itertools.permutations((0.10, 0.15, 6.0))
                    if lat[0] != 6.0}
    assert AFTI_MOST_STABLE in tied
    assert afti_radii[AFTI_VARIANT] == pytest.approx(0.99782, abs=5e-6)


def test_the_afti_variant_file_flies_the_recorded_assignment() -> None:
    from flightsim.resources import scenarios_dir
    from flightsim.scenario import load_scenario

    variant = load_scenario(scenarios_dir() / "thesis_afti_coupled_best_horizons.yaml")
    printed = load_scenario(scenarios_dir() / "thesis_afti_coupled.yaml")
    for spec in variant.controllers:
        assert tuple(spec.loops[0].horizons_s) == AFTI_VARIANT
    for spec in printed.controllers:
        assert tuple(spec.loops[0].horizons_s) == AFTI_HORIZONS
