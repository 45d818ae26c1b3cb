"""stability: open- and closed-loop poles of the MPC loops (thesis §2.7, Tables 2.2 and 2.3)."""

from __future__ import annotations

import cmath
import json
import math

import numpy as np
import pytest

from controllers.mpc import EfficientMPC, IntegralMPC
from flightsim import cli
from flightsim.plants.library import load_model, to_si
from flightsim.plots.poles import plot_poles
from flightsim.tools import stability
from flightsim.tools.stability import LoopStability, Pole, analyse, format_stability, poles

POLE_KEYS = {"re", "im", "magnitude", "settling_s", "overshoot_pct"}


def generic_empc(n_p_s: float) -> EfficientMPC:
    """Table 2.2's setting: the §4.2.5 generic longitudinal model at dT 0.01 s, Q = R = I."""
    m = to_si(load_model("generic_longitudinal"))
    return EfficientMPC(m.A, m.B, m.C, m.H, horizons_s=[n_p_s, n_p_s], Q=np.eye(2), R=np.eye(2),
                        dT=0.01)


def lateral_impc(n_p: int) -> IntegralMPC:
    """Table 2.3's open loop: the §4.2.6 reduced lateral model at dT 0.05 s; N_c = 1."""
    m = to_si(load_model("reduced_lateral"))
    return IntegralMPC.from_continuous(m.A, m.B, m.C, m.H, n_p=n_p, n_c=1, Q=np.eye(2),
                                       R=np.eye(2), dT=0.05)


def test_pole_formulas_on_a_known_continuous_pair():
    a, b, dT = 0.8, 2.5, 0.02
    pole = Pole(cmath.exp(complex(-a, b) * dT), dT)
    zeta = a / math.hypot(a, b)
    assert pole.settling_s == pytest.approx(4.0 / a, rel=1e-12)
    assert pole.overshoot_pct == pytest.approx(
        100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), rel=1e-12)
    real = Pole(math.exp(-3.0 * dT), dT)
    assert real.settling_s == pytest.approx(4.0 / 3.0) and real.overshoot_pct == 0.0
    assert Pole(0j, dT).settling_s == 0.0
    assert Pole(-0.5 + 0j, dT).overshoot_pct > 0.0  # oscillates at the Nyquist frequency
    unstable = Pole(1.01 + 0.1j, dT)
    assert unstable.settling_s is None and unstable.overshoot_pct is None


def test_thesis_open_loop_poles_identify_the_table_models():
    """Table 2.2 open loop: 0.975 ± 0.032i, 1 ± 0.002i, 1.00; Table 2.3: 0.971 ± 0.147i, 0.881."""
    r22 = analyse(generic_empc(1.0), controller="c", loop="loop")
    r23 = analyse(lateral_impc(5), controller="c", loop="loop")
    for z, table in ((0.975 + 0.032j, r22), (1 + 0.002j, r22), (1.0, r22),
                     (0.971 + 0.147j, r23), (0.881, r23), (0.999, r23)):
        assert min(abs(p.z - z) for p in table.open_loop) < 1e-3
    # 9.55 % and 68.30 % overshoot as printed
    assert max(p.overshoot_pct or 0 for p in r22.open_loop if p.magnitude < 0.99) == \
        pytest.approx(9.55, abs=0.01)
    assert max(p.overshoot_pct or 0 for p in r23.open_loop if p.magnitude < 0.99) == \
        pytest.approx(68.30, abs=0.02)


# Table 2.2 closed loop: (z, settling s, overshoot %) as printed.
TABLE_2_2 = {
    1.0: [(0.977 + 0.033j, 1.64, 10.5), (0.985 + 0.014j, 2.626, 3.203), (0.991, 4.01, 0.0)],
    3.0: [(0.975 + 0.032j, 1.64, 9.55), (0.997, 11.60, 0.0), (0.996 + 0.004j, 10.93, 4.89)],
    5.0: [(0.975 + 0.032j, 1.64, 9.55), (0.998, 18.978, 0.0), (0.998 + 0.002j, 19.653, 6.38)],
}


@pytest.mark.parametrize("n_p_s", sorted(TABLE_2_2), ids=lambda v: f"Np{v:g}s")
def test_efficient_mpc_reproduces_table_2_2(n_p_s):
    result = analyse(generic_empc(n_p_s), controller="c", loop="loop")
    assert result.stable
    for z, settling, overshoot in TABLE_2_2[n_p_s]:
        pole = min(result.closed_loop, key=lambda p: abs(p.z - z))
        assert abs(pole.z - z) < 2.5e-3  # printed to 3 decimals (0.977 is 0.9753)
        # the slow poles' settling (0.991: 4.13 s against 4.01 s) and overshoot to a few %
        assert pole.settling_s == pytest.approx(settling, rel=0.04)
        assert pole.overshoot_pct == pytest.approx(overshoot, abs=0.1)


def test_efficient_closed_loop_equals_a_hand_built_scalar_loop():
    """x' = −a x + b u, one CV, horizon τ: A − B K F by hand."""
    a, b, tau, dT, q, r = 0.7, 2.0, 1.2, 0.05, 3.0, 0.5
    mpc = EfficientMPC([[-a]], [[b]], [[1.0]], [[1.0]], horizons_s=[tau], Q=[[q]], R=[[r]], dT=dT)
    phi, gam = math.exp(-a * tau), b * (1 - math.exp(-a * tau)) / a
    K = gam * q / (gam * q * gam + r)
    A_d, B_d = math.exp(-a * dT), b * (1 - math.exp(-a * dT)) / a
    (pole,) = analyse(mpc, controller="c", loop="loop").closed_loop
    assert pole.z.real == pytest.approx(A_d - B_d * K * phi, rel=1e-12)
    assert pole.z.imag == 0.0


def test_an_integrator_the_cvs_do_not_see_is_marginal_and_table_5_2_is_unstable():
    lat = to_si(load_model("f16_lateral"))  # ψ integrates r; the CVs are φ and β
    mpc = EfficientMPC(lat.A, lat.B, lat.C, lat.H, horizons_s=[2.0, 0.15], Q=np.diag([150, 10]),
                       R=np.eye(2), dT=0.01)  # Table 5.5
    assert analyse(mpc, controller="c", loop="loop").verdict == "marginal"
    lon = to_si(load_model("f16_longitudinal"))
    mpc = EfficientMPC(lon.A, lon.B, lon.C, lon.H, horizons_s=[1.5, 2.0], Q=np.diag([1, 49]),
                       R=np.diag([20, 50]), dT=0.01)  # Table 5.2: the height mode stays at z > 1
    result = analyse(mpc, controller="c", loop="loop")
    assert result.verdict == "unstable" and 1.0 < result.spectral_radius < 1.0 + 2e-5
    assert "UNSTABLE" in format_stability([result])


def _decay_rate(norms: np.ndarray) -> float:
    """Per-step decay factor of a geometric sequence, fitted on its tail."""
    k = np.arange(norms.size)
    slope = np.polyfit(k[norms.size // 2:], np.log(norms[norms.size // 2:]), 1)[0]
    return float(np.exp(slope))


def test_efficient_spectral_radius_is_the_simulated_decay():
    mpc = generic_empc(1.0)
    x, u = np.ones(5), np.zeros(2)
    norms = []
    for _ in range(4000):
        u, _ = mpc.step(x, np.zeros(2), u)
        x = mpc.A @ x + mpc.B @ u
        norms.append(np.linalg.norm(x))
    rho = analyse(mpc, controller="c", loop="loop").spectral_radius
    assert _decay_rate(np.array(norms)) == pytest.approx(rho, abs=2e-5)


def test_integral_spectral_radius_is_the_simulated_decay():
    mpc = lateral_impc(30)
    x, u = np.array([0.02, 0.1, 0.0, 0.0]), np.zeros(2)
    norms = []
    for _ in range(3000):
        x_bar = mpc.augmented_state(x)  # [Δx; HC x_{k−1}]: the closed loop's state
        u, _ = mpc.step(x, np.zeros(2), u)
        x = mpc.A @ x + mpc.B @ u
        norms.append(np.linalg.norm(x_bar))
    rho = analyse(mpc, controller="c", loop="loop").spectral_radius
    assert rho < 1.0
    assert _decay_rate(np.array(norms[1:])) == pytest.approx(rho, abs=1e-4)


def test_integral_open_loop_is_the_plain_model_and_closed_loop_the_augmented_one():
    mpc = lateral_impc(10)
    result = analyse(mpc, controller="c", loop="loop")
    assert len(result.open_loop) == 4 and len(result.closed_loop) == 6  # n, n + r
    assert result.kind == "integral" and "N_p = 10" in result.horizon


@pytest.fixture(scope="module")
def results() -> list[LoopStability]:
    out = [analyse(generic_empc(n), controller=f"empc_np{n:g}", loop="loop",
                   model="generic_longitudinal") for n in (1.0, 3.0, 5.0)]
    out += [analyse(lateral_impc(n), controller=f"impc_np{n}", loop="loop",
                    model="reduced_lateral") for n in (5, 10, 30)]
    return out


def test_plot_is_written_and_is_a_png(results, tmp_path):
    path = plot_poles(results, tmp_path / "sub" / "poles.png", title="t")
    data = path.read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 20_000


def test_table_lists_every_controller_and_the_formulas(results):
    text = format_stability(results)
    assert "4/|Re s|" in text
    for r in results:
        assert r.controller in text
    assert text.count("open loop") == 2  # one block per model and dT


def test_stability_json_shape_and_plot(results, monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(stability, "scenario_stability", lambda path: results)
    png = tmp_path / "p.png"
    assert cli.main(["stability", "x.yaml", "--json", "--plot", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["plot"] == str(png) and png.stat().st_size > 0
    assert len(data["loops"]) == len(results)
    for loop in data["loops"]:
        assert {"controller", "loop", "model", "kind", "dT_s", "horizon", "stable",
                "verdict", "spectral_radius", "open_loop", "closed_loop"} <= set(loop)
        for pole in loop["open_loop"] + loop["closed_loop"]:
            assert set(pole) == POLE_KEYS
    first = data["loops"][0]
    assert first["spectral_radius"] == pytest.approx(max(p["magnitude"]
                                                         for p in first["closed_loop"]))


def test_poles_are_sorted_and_complete():
    eig = np.array([0.5, 0.9 + 0.1j, 0.9 - 0.1j, 0.1])
    p = poles(eig, 0.01)
    assert [abs(q.z) for q in p] == sorted((abs(z) for z in eig), reverse=True)
    assert p[0].z.imag > 0 > p[1].z.imag  # conjugates together, positive first


# --- marginal or unstable: integrators at z = 1 against real divergence -----------------------

LATERAL = ("beta_rad", "phi_rad", "p_radps", "r_radps", "psi_rad")


def heading_loop(psi_pole: float) -> np.ndarray:
    """A lateral closed loop with stable modes and the heading ψ (last state) at ``psi_pole``.

    ψ integrates r and feeds weakly back into β (the ~4e-7 a linearisation leaves), as in the
    helix job's lateral loops, whose heading pole sits at 1 + 4.2e-9.
    """
    A = np.diag([0.99, 0.98, 0.95, 0.97, psi_pole])
    A[0, 1], A[1, 2], A[4, 3] = 0.01, 0.01, 0.01
    A[0, 4] = 4e-9
    return A


@pytest.mark.parametrize("excess", [4e-9, 1e-8, 0.0])
def test_an_integrator_pole_just_above_one_on_a_state_that_is_not_a_cv_is_marginal(excess):
    findings = stability.classify(heading_loop(1.0 + excess), 0.01, states=LATERAL,
                                  cvs=("beta_rad", "phi_rad"))
    assert [f.verdict for f in findings] == ["marginal"]
    assert findings[0].state == "psi_rad"
    assert "integrator of psi_rad" in findings[0].reason or "rounding" in findings[0].reason


@pytest.mark.parametrize("pole", [1.0003, 1.000018])
def test_a_genuinely_unstable_pole_is_never_called_marginal(pole):
    # on the same non-CV integrator state: beyond the model's precision, so unstable
    findings = stability.classify(heading_loop(pole), 0.01, states=LATERAL,
                                  cvs=("beta_rad", "phi_rad"))
    assert [f.verdict for f in findings] == ["unstable"]
    sigma = math.log(pole) / 0.01
    assert f"sigma = {sigma:.3g} 1/s" in findings[0].reason
    assert f"doubling in {math.log(2.0) / sigma:.4g} s" in findings[0].reason


def test_an_integrator_of_a_cv_that_the_loop_leaves_above_one_is_unstable():
    # ψ a CV: the controller regulates it, so a pole at 1 + 4e-9 on it is not left alone
    findings = stability.classify(heading_loop(1.0 + 4e-9), 0.01, states=LATERAL,
                                  cvs=("phi_rad", "psi_rad"))
    assert [f.verdict for f in findings] == ["unstable"] and "(a CV)" in findings[0].reason


def test_the_verdict_follows_the_findings_and_the_radius_shows_its_digits():
    lat = to_si(load_model("f16_lateral"))
    mpc = EfficientMPC(lat.A, lat.B, lat.C, lat.H, horizons_s=[2.0, 0.15], Q=np.diag([150, 10]),
                       R=np.eye(2), dT=0.01)
    result = analyse(mpc, controller="c", loop="loop", states=lat.states, cvs=lat.cvs)
    assert result.verdict == "marginal" and not result.stable and result.reasons
    assert result.to_json()["findings"][0]["verdict"] == "marginal"
    assert stability.radius_text(1.000018) == "1.000018"
    assert stability.radius_text(1.0 + 4.2e-9) == "1.0000000042"
    assert stability.radius_text(0.98712) == "0.9871"


def test_stability_plot_writes_the_format_of_its_suffix(results, monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(stability, "scenario_stability", lambda path: results)
    pdf = tmp_path / "z.pdf"  # (SVG goes through the same save_figure: tests/test_figures.py)
    assert cli.main(["stability", "x.yaml", "--plot", str(pdf)]) == 0
    assert pdf.read_bytes().startswith(b"%PDF-")
    capsys.readouterr()
    assert cli.main(["stability", "x.yaml", "--plot", str(tmp_path / "z.gif")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'.gif'" in err[0] and "Traceback" not in err[0]
    assert not (tmp_path / "z.gif").exists()
