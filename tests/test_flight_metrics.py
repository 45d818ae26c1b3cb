"""Flight metrics, the run table and the progress bar: known answers on synthetic flights."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from numpy.typing import ArrayLike

from flightsim.results.flight_metrics import (
    compare_runs,
    fault_estimate_error,
    nearest_polyline_points,
    path_errors,
    read_reference_csv,
    write_reference_csv,
)
from flightsim.results.table import MISSING, format_run_table
from flightsim.sim.history import TimeHistory
from guidance.trajectories import polyline_distance, semi_helix


def history(t_s: ArrayLike, **columns: ArrayLike) -> TimeHistory:
    t_s = np.asarray(t_s, dtype=float)
    names = tuple(columns)
    data = np.column_stack([np.broadcast_to(np.asarray(columns[n], dtype=float), t_s.shape)
                            for n in names])
    return TimeHistory(t_s=t_s, names=names, data=data)


def stats(out: dict[str, dict[str, float | None]], key: str) -> list[float]:
    """Return ``[rms, max]`` of one error, failing if either is None."""
    values = [out[key]["rms"], out[key]["max"]]
    assert None not in values
    return [float(v) for v in values if v is not None]


# --- path and altitude error ------------------------------------------------------------------


def test_straight_leg_with_known_offset_and_capture_excluded():
    ref = np.array([[0.0, 0.0, 1000.0], [20_000.0, 0.0, 1000.0]])
    t = np.arange(0.0, 100.0 + 1e-9, 0.5)
    north = 150.0 * t
    # 30 m east and 40 m up after capture (distance 50 m); 500 m east during the first 20 s.
    east = np.where(t < 20.0, 500.0, 30.0)
    alt = 1000.0 + np.where(t < 20.0, 0.0, 40.0)
    out = path_errors(history(t, north_m=north, east_m=east, alt_m=alt), ref, capture_s=20.0)
    assert_allclose(stats(out, "path_error_m"), [50.0, 50.0], rtol=0, atol=1e-9)
    assert_allclose(stats(out, "altitude_error_m"), [40.0, 40.0], rtol=0, atol=1e-9)
    with_capture = path_errors(history(t, north_m=north, east_m=east, alt_m=alt), ref, 0.0)
    assert with_capture["path_error_m"]["max"] == pytest.approx(500.0, abs=1e-9)


def test_altitude_error_is_below_the_path_and_signed():
    ref = np.array([[0.0, 0.0, 1000.0], [10_000.0, 0.0, 1000.0]])
    t = np.arange(0.0, 50.0, 1.0)
    h = history(t, north_m=100.0 * t, east_m=0.0, alt_m=1000.0 - 25.0)
    out = path_errors(h, ref, capture_s=0.0)
    assert out["altitude_error_m"]["max"] == pytest.approx(25.0, abs=1e-9)  # magnitude
    assert out["path_error_m"]["rms"] == pytest.approx(25.0, abs=1e-9)


def helix_reference() -> np.ndarray:
    return semi_helix(radius_m=8000.0, climb_m=500.0, start_m=(0.0, 0.0, 3000.0))


def test_helix_radial_offset_is_exact_and_has_no_altitude_error():
    ref = helix_reference()
    n = len(ref) - 1
    centre = np.array([0.0, 8000.0])  # right turn from heading north
    k = np.arange(1, n)
    outward = ref[k, :2] - centre
    outward /= np.linalg.norm(outward, axis=1, keepdims=True)
    pos = ref[k].copy()
    pos[:, :2] += 75.0 * outward  # outside the arc: the nearest point is the vertex itself
    t = 20.0 + np.arange(k.size, dtype=float)
    out = path_errors(history(t, north_m=pos[:, 0], east_m=pos[:, 1], alt_m=pos[:, 2]), ref)
    assert_allclose(stats(out, "path_error_m"), [75.0, 75.0], rtol=1e-12)
    assert out["altitude_error_m"]["max"] == pytest.approx(0.0, abs=1e-9)


def test_helix_vertical_offset_gives_h_cos_gamma_and_h_cos2_gamma():
    # Directly above a climbing-half vertex the nearest point is on the next (climbing) chord:
    # distance h·cos γ, altitude error h·cos²γ, γ the chord's flight-path angle.
    ref = helix_reference()
    n = len(ref) - 1
    chord = ref[1] - ref[0]
    cos_gamma = math.hypot(chord[0], chord[1]) / np.linalg.norm(chord)
    h = 60.0
    k = np.arange(1, n // 2)
    pos = ref[k] + [0.0, 0.0, h]
    t = np.concatenate([[0.0], 20.0 + np.arange(k.size, dtype=float)])
    pos = np.vstack([[5000.0, -5000.0, 0.0], pos])  # far off at t = 0: excluded by the capture
    out = path_errors(history(t, north_m=pos[:, 0], east_m=pos[:, 1], alt_m=pos[:, 2]), ref)
    assert_allclose(stats(out, "path_error_m"), [h * cos_gamma] * 2, rtol=1e-12)
    assert_allclose(stats(out, "altitude_error_m"), [h * cos_gamma**2] * 2, rtol=1e-12)
    assert cos_gamma < 1.0 - 1e-4  # the two differ from h: the test sees the chord's slope


def test_nearest_points_agree_with_polyline_distance():
    rng = np.random.default_rng(5)
    ref = helix_reference()
    pos = ref[rng.integers(0, len(ref), 300)] + rng.normal(0.0, 400.0, (300, 3))
    nearest = nearest_polyline_points(ref, pos)
    assert_allclose(np.linalg.norm(pos - nearest, axis=1), polyline_distance(ref, pos),
                    rtol=1e-12, atol=1e-9)


def test_path_errors_skip_non_finite_rows_and_empty_windows():
    ref = np.array([[0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]])
    t = np.array([0.0, 1.0, 2.0])
    h = history(t, north_m=[0.0, 10.0, np.nan], east_m=[3.0, 4.0, np.nan], alt_m=0.0)
    out = path_errors(h, ref, capture_s=0.0)
    assert out["path_error_m"]["max"] == pytest.approx(4.0)
    assert path_errors(h, ref, capture_s=10.0) == {"path_error_m": {"rms": None, "max": None},
                                                   "altitude_error_m": {"rms": None,
                                                                        "max": None}}


# --- linear versus JSBSim ---------------------------------------------------------------------


def bump(t: np.ndarray, centre: float, half_width: float) -> np.ndarray:
    """Triangle of height 1: piecewise linear with kinks on the test grids (exact under interp)."""
    return np.maximum(0.0, 1.0 - np.abs(t - centre) / half_width)


def flight_pair(t_lin: np.ndarray, t_jsb: np.ndarray) -> tuple[TimeHistory, TimeHistory]:
    def fly(t: np.ndarray, deviate: bool) -> TimeHistory:
        d = 1.0 if deviate else 0.0
        return history(
            t, north_m=150.0 * t + d * 30.0 * bump(t, 63.0, 10.0),
            east_m=d * 40.0 * bump(t, 63.0, 10.0), alt_m=3000.0 - d * 7.0 * bump(t, 30.0, 5.0),
            airspeed_mps=152.4 + d * 2.0 * bump(t, 45.0, 5.0),
            theta_rad=0.05 + d * 0.01 * bump(t, 71.5, 4.0), phi_rad=0.0 * t,
            psi_rad=np.where(t < 50.0, 3.1, -3.1) if deviate else np.full(t.shape, 3.1))
    return fly(t_lin, False), fly(t_jsb, True)


def test_compare_runs_finds_the_largest_divergence_and_its_time():
    t = np.arange(0.0, 100.0 + 1e-9, 0.5)
    lin, jsb = flight_pair(t, t)
    out = compare_runs(lin, jsb, ["airspeed_mps", "theta_rad", "phi_rad"])
    assert out["grid"] == "shared" and out["window_s"] == [0.0, 100.0]
    assert out["position_m"]["max"] == pytest.approx(50.0, abs=1e-9)
    assert out["position_m"]["t_s"] == pytest.approx(63.0)
    sig = out["signals"]
    assert list(sig) == ["airspeed_mps", "theta_rad", "phi_rad", "alt_m"]
    assert sig["theta_rad"]["max_abs"] == pytest.approx(0.01, abs=1e-12)
    assert sig["theta_rad"]["t_s"] == pytest.approx(71.5)
    assert sig["theta_rad"]["jsbsim"] == pytest.approx(0.06)
    assert sig["airspeed_mps"]["t_s"] == pytest.approx(45.0)
    assert sig["alt_m"]["max_abs"] == pytest.approx(7.0) and sig["alt_m"]["t_s"] == 30.0
    assert sig["phi_rad"]["max_abs"] == 0.0


def test_compare_runs_interpolates_onto_the_coarser_grid_over_the_common_span():
    # JSBSim on a finer grid that stops early (a diverged run): compared on the linear grid
    # up to 80 s; the piecewise-linear signals interpolate exactly.
    lin, jsb = flight_pair(np.arange(0.0, 100.0 + 1e-9, 0.5), np.arange(0.0, 80.0 + 1e-9, 0.125))
    out = compare_runs(lin, jsb, ["theta_rad"])
    assert out["grid"] == "interpolated" and out["window_s"] == [0.0, 80.0]
    assert out["samples"] == 161
    assert out["position_m"]["max"] == pytest.approx(50.0, abs=1e-9)
    assert out["position_m"]["t_s"] == pytest.approx(63.0)
    assert out["signals"]["theta_rad"]["t_s"] == pytest.approx(71.5)


def test_compare_runs_wraps_heading_and_needs_the_cvs():
    t = np.arange(0.0, 100.0 + 1e-9, 0.5)
    lin, jsb = flight_pair(t, t)
    out = compare_runs(lin, jsb, ["psi_rad"])
    # 3.1 against −3.1 is 2π − 6.2 = 0.083 rad apart, not 6.2.
    assert out["signals"]["psi_rad"]["max_abs"] == pytest.approx(2 * math.pi - 6.2, abs=1e-9)
    with pytest.raises(KeyError, match="beta_rad"):
        compare_runs(lin, jsb, ["beta_rad"])
    no_position = history(t, theta_rad=0.0 * t)
    assert compare_runs(no_position, no_position, ["theta_rad"])["position_m"] is None


# --- fault estimate ---------------------------------------------------------------------------


def test_fault_estimate_error_counts_only_settled_samples():
    t = np.arange(0.0, 200.0, 0.5)
    truth = np.where(t >= 100.0, -0.5, 0.0)
    est = truth.copy()
    est[(t >= 100.0) & (t < 120.0)] = 0.0  # 0.5 off while it converges: not counted
    est[t == 150.0] = -0.43  # 0.07 off once settled: counted
    est[t == 10.0] = -0.9  # before the start's settling time: not counted
    h = history(t, loe_true_elevator=truth, loe_est_elevator=est, loe_true_rudder=0.0 * t,
                loe_est_rudder=np.where(t == 50.0, -0.02, 0.0), loe_true_throttle=0.0 * t)
    out = fault_estimate_error(h, settle_s=20.0)
    assert set(out["surfaces"]) == {"elevator", "rudder"}  # throttle has no estimate column
    assert out["surfaces"]["elevator"] == pytest.approx(0.07, abs=1e-12)
    assert out["surfaces"]["rudder"] == pytest.approx(0.02, abs=1e-12)
    assert out["max"] == pytest.approx(0.07, abs=1e-12)  # over the faulted surfaces only
    assert out["faulted"] == ["elevator"]
    healthy = history(t, loe_true_rudder=0.0 * t, loe_est_rudder=np.where(t == 50.0, -0.3, 0.0))
    assert fault_estimate_error(healthy, settle_s=20.0)["max"] is None  # a false alarm instead
    assert fault_estimate_error(history(t, alt_m=0.0 * t)) == {"max": None, "surfaces": {},
                                                               "faulted": []}


# --- reference.csv ----------------------------------------------------------------------------


def test_reference_csv_round_trip_is_atomic(tmp_path: Path):
    ref = helix_reference()
    path = tmp_path / "out" / "reference.csv"
    write_reference_csv(path, ref)
    assert path.read_text(encoding="utf-8").splitlines()[0] == "north_m,east_m,alt_m"
    assert_allclose(read_reference_csv(path), ref, rtol=1e-9, atol=1e-9)
    assert [p.name for p in path.parent.iterdir()] == ["reference.csv"]  # no temporary left
    with pytest.raises(ValueError, match="N×3"):
        write_reference_csv(path, [[1.0, 2.0]])


# --- run table --------------------------------------------------------------------------------


def test_run_table_aligns_and_prints_missing_values():
    rows = [
        {"plant": "jsbsim", "controller": "empc", "status": "completed",
         "path_error_m": {"rms": 81.234, "max": 140.0}, "altitude_error_m": {"max": 12.5},
         "fault_estimate_error": {"max": 0.0432}, "qp": {"solves": 39000, "fallbacks": 0},
         "real_time_factor": 21.47},
        {"plant": "linear", "controller": "impc-noreconf", "status": "diverged",
         "event_time_s": 97.25, "path_error_m": {"rms": None, "max": None},
         "qp": {"longitudinal": {"solves": 10, "fallbacks": 1},
                "lateral": {"solves": 12, "fallbacks": 2}}, "real_time_factor": float("nan")},
        {},
    ]
    lines = format_run_table(rows).splitlines()
    assert len(lines) == 5
    header, rule, first, second, empty = lines
    assert header.split()[:3] == ["plant", "controller", "status"]
    assert set(rule) == {"-", " "}
    assert first.split() == ["jsbsim", "empc", "completed", "81.2", "140.0", "12.5", "0.043",
                             "39000", "0", "21.5"]
    assert second.split() == ["linear", "impc-noreconf", "diverged", "at", "97.2", "s", MISSING,
                              MISSING, MISSING, MISSING, "22", "3", MISSING]
    assert empty.split() == [MISSING] * 10
    # Right-aligned numbers end in the same column as their header.
    end = header.index("RT factor") + len("RT factor")
    assert first[:end].endswith("21.5")
