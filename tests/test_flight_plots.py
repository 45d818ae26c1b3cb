"""Flight plots: every function writes a PNG for a synthetic guided flight, and for a bare one."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flightsim.plots import flight as fp
from flightsim.sim.history import TimeHistory
from flightsim.sim.limits import F16_LIMITS
from guidance.trajectories import semi_helix

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SURFACES = ("throttle", "elevator", "aileron", "rudder")
TRIM = {"throttle": 0.45, "elevator": -0.03, "aileron": 0.0, "rudder": 0.0}


def reference() -> np.ndarray:
    return semi_helix(start_m=(0.0, 0.0, 3000.0))


def synthetic_flight(*, offset_m: float = 80.0, lag_s: float = 0.0, seed: int = 0
                     ) -> TimeHistory:
    """A helix flown 80 m outside the path, with every column the runner will record."""
    rng = np.random.default_rng(seed)
    ref = reference()
    t = np.arange(0.0, 195.0, 0.1)
    v = 152.4
    s = np.clip((t - lag_s) * v / 8000.0, 0.0, None)  # turn angle flown, rad
    r = 8000.0 + offset_m * np.minimum(t / 20.0, 1.0)
    north, east = r * np.sin(s), 8000.0 - r * np.cos(s)
    total = np.radians(220.0)
    alt = 3000.0 + 500.0 * (1.0 - np.abs(2.0 * s / total - 1.0)) - 15.0 * np.sin(t / 9.0)
    k = np.minimum(((t + 2.3) * v / (8000.0 * np.radians(1.0))).astype(int), len(ref) - 1)
    cols: dict[str, Any] = {
        "airspeed_mps": v + np.sin(t / 7.0), "alpha_rad": 0.05 + 0.002 * np.sin(t),
        "beta_rad": 0.002 * rng.standard_normal(t.size), "p_radps": 0.01 * np.sin(t),
        "q_radps": 0.005 * np.cos(t), "r_radps": 0.019 + 0.0 * t,
        "phi_rad": 0.29 * np.minimum(t / 5.0, 1.0) + 0.03 * np.sin(t / 3.0),
        "theta_rad": 0.05 + 0.033 * np.sign(total / 2 - s),
        "psi_rad": np.angle(np.exp(1j * s)), "north_m": north, "east_m": east, "alt_m": alt,
        "sp_airspeed_mps": v + 0.5 * np.sin(t / 7.0), "sp_theta_rad": 0.05 + 0.035 * np.sign(
            total / 2 - s), "sp_beta_rad": 0.0 * t, "sp_phi_rad": np.clip(0.3 + 0.2 * np.sin(
                t / 3.0), -0.5, 0.5),
        "ref_north_m": ref[k, 0], "ref_east_m": ref[k, 1], "ref_alt_m": ref[k, 2],
    }
    fault = t >= 97.5
    for surface in SURFACES:
        wiggle = 0.02 * np.sin(t / (1.0 + SURFACES.index(surface)))
        u = TRIM[surface] + wiggle * (2.0 if fault.any() and surface != "throttle" else 1.0)
        cols[f"u_{surface}"] = u
        cols[f"pos_{surface}"] = np.concatenate([[u[0]], u[:-1]])
        cols[f"du_{surface}"] = np.concatenate([[0.0], np.diff(u)]) * 5.0
        faulty = surface in ("elevator", "aileron")
        truth = np.where(fault, -0.5, 0.0) if faulty else 0.0 * t
        after = np.clip((t - 97.5) / 8.0, 0.0, 1.0)
        est = truth * after + 0.01 * rng.standard_normal(t.size) if faulty else (
            0.01 * rng.standard_normal(t.size))
        held = ((t > 90.0) & (t < 97.5)) | ((t > 140.0) & (t < 150.0))
        cols[f"loe_true_{surface}"] = truth
        cols[f"loe_est_{surface}"] = np.where(held, np.nan_to_num(est[0]), est)
        cols[f"loe_held_{surface}"] = held.astype(float)
    cols["qp_mode_lon"] = 0.0 * t
    cols["qp_iter_lon"] = 3.0 + 0.0 * t
    names = tuple(cols)
    data = np.column_stack([np.broadcast_to(np.asarray(cols[n], dtype=float), t.shape)
                            for n in names])
    return TimeHistory(t_s=t, names=names, data=data)


def bare_flight() -> TimeHistory:
    """A thesis reduced-model run: no positions, no LOE estimate, no increments."""
    t = np.arange(0.0, 10.0, 0.05)
    data = np.column_stack([0.02 * (1 - np.exp(-t)), 0.02 + 0.0 * t, -0.01 + 0.0 * t])
    return TimeHistory(t_s=t, names=("theta_rad", "sp_theta_rad", "u_elevator"), data=data)


PlotCall = Callable[[TimeHistory, Path], Path]

CALLS: dict[str, PlotCall] = {
    "path_3d": lambda h, p: fp.plot_path_3d({"jsbsim": h}, p, reference_points_m=reference()),
    "ground_track": lambda h, p: fp.plot_ground_track(h, p, reference_points_m=reference()),
    "altitude": lambda h, p: fp.plot_altitude(h, p, reference_points_m=reference()),
    "cvs": lambda h, p: fp.plot_cvs(h, p, cv_limits={"phi_rad": (-0.5, 0.5)}),
    "inputs": lambda h, p: fp.plot_inputs(h, p, dt_s=0.01, limits=F16_LIMITS),
    "loe": lambda h, p: fp.plot_loe(h, p),
    "overlay": lambda h, p: fp.plot_overlay(
        {"linear": h, "jsbsim": synthetic_flight(offset_m=120.0, lag_s=1.0, seed=1)},
        ["path_error_m", "alt_m", "airspeed_mps", "phi_rad", "u_elevator", "missing_m"], p,
        reference_points_m=reference()),
}


def assert_png(path: Path, min_bytes: int = 20_000) -> None:
    data = path.read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > min_bytes


@pytest.mark.parametrize("name", list(CALLS))
def test_each_plot_writes_a_png(tmp_path: Path, name: str):
    path = tmp_path / "plots" / f"{name}.png"
    assert CALLS[name](synthetic_flight(), path) == path
    assert_png(path)
    assert sorted(p.name for p in path.parent.iterdir()) == [path.name]  # atomic: no temp left


@pytest.mark.parametrize("name", list(CALLS))
def test_plots_of_a_bare_history_skip_what_is_absent(tmp_path: Path, name: str):
    path = tmp_path / f"{name}.png"
    CALLS[name](bare_flight(), path)
    assert_png(path, min_bytes=2_000)  # a note ("no alt_m column") when nothing is left


def test_cv_and_input_panels_follow_the_columns():
    h = synthetic_flight()
    assert fp.setpoint_cvs(h) == ["airspeed_mps", "theta_rad", "beta_rad", "phi_rad"]
    assert fp.axis_label("du_throttle") == r"$\Delta \delta_t$ [-]"
    assert fp.axis_label("du_elevator") == r"$\Delta \delta_e$ [deg]"
    assert fp.axis_label("q_radps") == "$q$ [deg/s]"
    assert fp.axis_label("loe_est_aileron") == "LOE aileron [-]"


def test_thinning_keeps_the_envelope_and_the_ends():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 195.0, 1.0 / 120.0)
    y = rng.standard_normal(t.size)
    y[12_345] = 9.0  # one spike (an increment touching its limit) must survive
    y[20_000] = np.nan
    tt, yy = fp.thin(t, y, max_points=3000)
    assert yy.size <= 3000 + 2 + 2 * 3000 // 2 and yy.size < t.size / 5
    assert np.nanmax(yy) == 9.0 and np.nanmin(yy) == np.nanmin(y)
    assert tt[0] == t[0] and tt[-1] == t[-1] and np.all(np.diff(tt) > 0)
    short_t, short_y = fp.thin(t[:100], y[:100])
    assert short_y.size == 100


def test_filtered_inputs_figure_is_written_with_and_without_columns(tmp_path):
    from flightsim.plots.flight import plot_filtered_inputs
    from flightsim.sim.history import TimeHistory

    t = np.arange(0.0, 10.0, 0.01)
    u = np.where(t >= 1.0, 0.8, 0.0)
    truth = np.where(t >= 2.0, -0.2, 0.0)
    h = TimeHistory(t_s=t, names=("ma_u_throttle", "ma_uf_throttle", "loe_true_throttle"),
                    data=np.column_stack([u, (1.0 + truth) * u, truth]))
    out = plot_filtered_inputs(h, tmp_path / "f.png", title="t")
    assert out.read_bytes().startswith(b"\x89PNG")
    empty = TimeHistory(t_s=t, names=("alt_m",), data=np.zeros((t.size, 1)))
    assert plot_filtered_inputs(empty, tmp_path / "e.png").exists()
