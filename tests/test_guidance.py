"""Algorithm 2 and its references: hand-computed commands, sequencing, trajectories, closed loop.

The closed-loop tests fly a point-mass aircraft (coordinated turns ψ̇ = g·tan φ / V, first-order
bank, flight-path-angle and airspeed responses) with the guidance law at 20 Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from guidance import (
    Algorithm2Guidance,
    GuidanceConfig,
    polyline_distance,
    polyline_length_m,
    semi_helix,
    single_waypoint,
    steady_bank_rad,
    turn_radius_m,
    waypoint_list,
    wrap_angle_rad,
)

V_TRIM_MPS = 152.4
G_MPS2 = 9.80665
SCENARIO_DURATION_S = 195.0
CAPTURE_S = 20.0  # path-error RMS excludes the capture, as the runner's metric does

finite = st.floats(-1e4, 1e4, allow_nan=False)


def _command(error_m, psi_rad=0.0, config=None):
    """Return the command for an aircraft at the origin and one waypoint at ``error_m``.

    The acceptance sphere is shrunk to 1 µm so that a close waypoint stays active.
    """
    config = replace(config or GuidanceConfig(), acceptance_radius_m=1e-6)
    guidance = Algorithm2Guidance([error_m], config)
    return guidance.advance(0.0, (0.0, 0.0, 0.0), psi_rad)


# --- the law -------------------------------------------------------------------------------------

def test_eq117_on_a_hand_computed_case():
    # e = (30, 40, ±50): horizontal 50, range 50√2, so f_θ = acos(1/√2) = π/4.
    wide = GuidanceConfig(delta_theta_limit_rad=1.0)
    up = _command((30.0, 40.0, 50.0), config=wide)
    down = _command((30.0, 40.0, -50.0), config=wide)
    assert_allclose(up.delta_theta_rad, math.pi / 4, rtol=0, atol=1e-15)
    assert_allclose(down.delta_theta_rad, -math.pi / 4, rtol=0, atol=1e-15)
    assert_allclose(up.delta_airspeed_mps, -20.0 * math.pi / 4, rtol=1e-15)
    assert_allclose(up.psi_cmd_rad, math.atan2(40.0, 30.0), rtol=1e-15)
    assert_allclose(up.range_m, 50.0 * math.sqrt(2.0), rtol=1e-15)


def test_level_waypoint_gives_no_pitch_and_beta_is_zero():
    cmd = _command((1000.0, -200.0, 0.0), psi_rad=0.3)
    assert cmd.delta_theta_rad == 0.0
    assert cmd.delta_airspeed_mps == 0.0
    assert cmd.beta_rad == 0.0


def test_small_climb_follows_the_line_of_sight_and_slows():
    # 100 m up over 5 km: f_θ = atan(100/5000) = 0.019997 rad, inside the 0.1 rad limit.
    cmd = _command((3000.0, 4000.0, 100.0))
    assert_allclose(cmd.delta_theta_rad, 0.019997333973150535, rtol=1e-12)
    assert_allclose(cmd.delta_airspeed_mps, -0.3999466794630107, rtol=1e-12)


@given(finite, finite, finite)
def test_pitch_is_sign_ez_times_the_literal_eq117(e_x, e_y, e_z):
    range_m = math.sqrt(e_x**2 + e_y**2 + e_z**2)
    if range_m < 1e-3:
        return
    literal = math.acos(min(1.0, math.sqrt(e_x**2 + e_y**2) / range_m))
    cmd = _command((e_x, e_y, e_z), config=GuidanceConfig(delta_theta_limit_rad=1.5))
    sign = (e_z > 0) - (e_z < 0)
    # The literal acos loses precision near 1: an input error of a few ε gives up to
    # √(2·few ε) ≈ 4e-8 rad; atan2 does not.
    assert_allclose(cmd.los_elevation_rad, sign * literal, rtol=0, atol=5e-8)
    assert_allclose(cmd.delta_theta_rad, np.clip(sign * literal, -1.5, 1.5), rtol=0, atol=5e-8)


def test_limits_clip_pitch_bank_and_speed():
    steep = _command((1000.0, 0.0, 500.0))  # f_θ = atan(0.5) = 0.46 rad
    assert steep.los_elevation_rad == pytest.approx(math.atan(0.5), rel=1e-12)
    assert steep.delta_theta_rad == 0.1
    assert steep.delta_airspeed_mps == pytest.approx(-2.0, rel=1e-12)
    assert _command((1000.0, 0.0, -500.0)).delta_theta_rad == -0.1
    right = _command((0.0, 1000.0, 0.0))  # 90° to the right
    left = _command((0.0, -1000.0, 0.0))
    assert right.heading_error_rad == pytest.approx(math.pi / 2, rel=1e-12)
    assert (right.phi_rad, left.phi_rad) == (0.5, -0.5)
    small = _command((1000.0, 100.0, 0.0))
    assert small.phi_rad == pytest.approx(1.15 * math.atan(0.1), rel=1e-12)


@pytest.mark.parametrize(("psi", "bearing", "expected"), [
    (3.1, -3.1, 2 * math.pi - 6.2),  # target just past south, to the right: +0.083 rad
    (-3.1, 3.1, 6.2 - 2 * math.pi),
    (2 * math.pi + 0.2, 0.3, 0.1),  # ψ in any wrap
    (-4 * math.pi, -0.25, -0.25),
], ids=["right-across-south", "left-across-south", "psi-plus-2pi", "psi-minus-4pi"])
def test_heading_error_is_wrapped(psi, bearing, expected):
    cmd = _command((1000.0 * math.cos(bearing), 1000.0 * math.sin(bearing), 0.0), psi_rad=psi)
    assert_allclose(cmd.psi_cmd_rad, bearing, rtol=0, atol=1e-12)
    assert_allclose(cmd.heading_error_rad, expected, rtol=0, atol=1e-12)
    assert_allclose(cmd.phi_rad, 1.15 * expected, rtol=0, atol=1e-12)


@given(st.floats(-1e3, 1e3, allow_nan=False))
def test_wrap_angle_range_and_equivalence(angle):
    wrapped = wrap_angle_rad(angle)
    assert -math.pi < wrapped <= math.pi
    turns = (angle - wrapped) / (2 * math.pi)
    assert abs(turns - round(turns)) < 1e-9


def test_wrap_angle_edges():
    assert wrap_angle_rad(math.pi) == math.pi
    assert wrap_angle_rad(-math.pi) == math.pi
    assert wrap_angle_rad(0.0) == 0.0
    assert wrap_angle_rad(-1e-9) == pytest.approx(-1e-9, rel=1e-6)
    assert wrap_angle_rad(7 * math.pi) == pytest.approx(math.pi, rel=1e-15)


@pytest.mark.parametrize(("field", "value"), [
    ("k_xy_rad_per_rad", 0.0), ("k_xy_rad_per_rad", -1.15), ("k_z_rad_per_rad", math.nan),
    ("speed_gain_mps_per_rad", math.inf), ("delta_theta_limit_rad", 0.0),
    ("delta_theta_limit_rad", 2.0), ("phi_limit_rad", -0.5), ("acceptance_radius_m", 0.0),
    ("acceptance_radius_m", "300"), ("use_normal_plane", 1), ("phi_limit_rad", True),
])
def test_config_validation_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        GuidanceConfig(**{field: value})


def test_config_defaults_are_the_thesis_values():
    cfg = GuidanceConfig()
    assert (cfg.k_xy_rad_per_rad, cfg.k_z_rad_per_rad, cfg.speed_gain_mps_per_rad) == (
        1.15, 1.0, -20.0)
    assert (cfg.delta_theta_limit_rad, cfg.phi_limit_rad) == (0.1, 0.5)


@pytest.mark.parametrize("bad", [np.zeros((0, 3)), np.zeros((2, 2)), [[0.0, math.nan, 0.0]],
                                 np.zeros(3)], ids=["empty", "2-columns", "nan", "1-d"])
def test_bad_waypoints_are_refused(bad):
    with pytest.raises(ValueError, match="waypoints_m"):
        Algorithm2Guidance(bad)


def test_bad_inputs_are_refused():
    guidance = Algorithm2Guidance([[1000.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="position_m"):
        guidance.advance(0.0, (0.0, math.nan, 0.0), 0.0)
    with pytest.raises(ValueError, match="position_m"):
        guidance.advance(0.0, (0.0, 0.0), 0.0)
    with pytest.raises(ValueError, match="psi_rad"):
        guidance.advance(0.0, (0.0, 0.0, 0.0), math.inf)
    guidance.advance(1.0, (0.0, 0.0, 0.0), 0.0)
    with pytest.raises(ValueError, match="backwards"):
        guidance.advance(0.5, (0.0, 0.0, 0.0), 0.0)


# --- sequencing ----------------------------------------------------------------------------------

LINE = [[1000.0, 0.0, 0.0], [2000.0, 0.0, 0.0], [3000.0, 0.0, 0.0]]


def test_acceptance_radius_advances():
    guidance = Algorithm2Guidance(LINE)  # r = 300 m
    assert guidance.advance(0.0, (0.0, 0.0, 0.0), 0.0).active_index == 0
    assert guidance.advance(1.0, (690.0, 50.0, 0.0), 0.0).active_index == 0  # 314 m
    cmd = guidance.advance(2.0, (710.0, 50.0, 0.0), 0.0)  # 294 m: inside the sphere
    assert cmd.active_index == 1
    assert (cmd.ref_north_m, cmd.ref_east_m, cmd.ref_alt_m) == (2000.0, 0.0, 0.0)
    assert [(e.t_s, e.index, e.reason) for e in guidance.events] == [(2.0, 0, "radius")]


def test_acceptance_sphere_is_three_dimensional():
    guidance = Algorithm2Guidance(LINE, GuidanceConfig(use_normal_plane=False))
    guidance.advance(0.0, (0.0, 0.0, 0.0), 0.0)
    assert guidance.advance(1.0, (1000.0, 0.0, 350.0), 0.0).active_index == 0  # 350 m above
    assert guidance.advance(2.0, (1000.0, 0.0, 250.0), 0.0).active_index == 1


@pytest.mark.parametrize("use_plane", [True, False], ids=["plane", "no-plane"])
def test_normal_plane_crossing_advances(use_plane):
    guidance = Algorithm2Guidance(LINE, GuidanceConfig(use_normal_plane=use_plane))
    guidance.advance(0.0, (0.0, 0.0, 0.0), 0.0)
    assert guidance.advance(1.0, (990.0, 800.0, 0.0), 0.0).active_index == 0  # short of it
    cmd = guidance.advance(2.0, (1010.0, 800.0, 0.0), 0.0)  # 800 m wide, but past the plane
    assert cmd.active_index == (1 if use_plane else 0)
    if use_plane:
        (event,) = guidance.events
        assert (event.index, event.reason) == (0, "plane")
        assert event.distance_m == pytest.approx(math.hypot(10.0, 800.0))


def test_first_leg_starts_where_the_first_advance_was():
    # Start east of the waypoint: the first leg points west, so its plane is east = 0; being
    # far north of the waypoint (past a plane from the origin) does not pass it.
    guidance = Algorithm2Guidance([[1000.0, 0.0, 0.0]])
    guidance.advance(0.0, (1000.0, 2000.0, 0.0), 0.0)
    assert guidance.advance(1.0, (5000.0, 100.0, 0.0), 0.0).active_index == 0
    assert guidance.advance(2.0, (5000.0, -10.0, 0.0), 0.0).finished


def test_several_waypoints_pass_in_one_step_and_then_finished():
    guidance = Algorithm2Guidance(LINE)
    guidance.advance(0.0, (0.0, 0.0, 0.0), 0.0)
    cmd = guidance.advance(1.0, (2500.0, 400.0, 0.0), 0.0)
    assert cmd.active_index == 2
    assert [e.reason for e in guidance.events] == ["plane", "plane"]
    assert not guidance.is_finished()
    cmd = guidance.advance(2.0, (2900.0, 100.0, 0.0), 0.7)
    assert guidance.is_finished() and cmd.finished
    assert cmd.active_index == 3 == guidance.active_index
    assert (cmd.delta_theta_rad, cmd.phi_rad, cmd.beta_rad, cmd.delta_airspeed_mps) == (0, 0, 0, 0)
    assert cmd.psi_cmd_rad == pytest.approx(0.7)
    assert (cmd.ref_north_m, cmd.ref_east_m, cmd.ref_alt_m) == (3000.0, 0.0, 0.0)
    # Stays finished, and reset starts again from waypoint 0.
    assert guidance.advance(3.0, (0.0, 0.0, 0.0), 0.0).finished
    guidance.reset()
    assert (guidance.active_index, guidance.events, guidance.is_finished()) == (0, (), False)
    assert guidance.advance(0.0, (0.0, 0.0, 0.0), 0.0).active_index == 0


def test_reference_row0_at_the_start_is_accepted_at_once():
    guidance = Algorithm2Guidance(single_waypoint())
    cmd = guidance.advance(0.0, (0.0, 0.0, 0.0), 0.0)
    assert cmd.active_index == 1
    assert cmd.psi_cmd_rad == pytest.approx(math.atan2(3600.0, 10000.0))


def test_waypoints_are_read_only_copies():
    source = np.array(LINE)
    guidance = Algorithm2Guidance(source)
    source[0, 0] = -1.0
    assert guidance.waypoints_m[0, 0] == 1000.0
    with pytest.raises(ValueError):
        guidance.waypoints_m[0, 0] = 5.0


# --- trajectories --------------------------------------------------------------------------------

def test_bank_and_radius_helpers():
    # ERRATA: at 152 m/s, R = 5 km needs 0.44 rad; R ≥ 6.5 km keeps it under 0.35 rad.
    assert steady_bank_rad(152.0, 5000.0) == pytest.approx(0.44, abs=0.005)
    assert steady_bank_rad(152.0, 6500.0) < 0.35
    for v, r in [(152.4, 8000.0), (100.0, 1234.0), (250.0, 20000.0)]:
        assert_allclose(turn_radius_m(v, steady_bank_rad(v, r)), r, rtol=1e-12)
    with pytest.raises(ValueError, match="radius_m"):
        steady_bank_rad(152.4, 0.0)
    with pytest.raises(ValueError, match="bank_rad"):
        turn_radius_m(152.4, math.pi / 2)


def test_single_waypoint_needs_a_20_degree_turn():
    ref = single_waypoint()
    assert ref.shape == (2, 3)
    assert_allclose(ref[0], 0.0)
    bearing = math.degrees(math.atan2(ref[1, 1], ref[1, 0]))
    assert 18.0 < bearing < 22.0
    assert 5000.0 < np.linalg.norm(ref[1, :2]) < 15000.0 and ref[1, 2] > 0.0
    assert_allclose(single_waypoint((1.0, 2.0, 3.0), start_m=(10.0, 20.0, 30.0)),
                    [[10.0, 20.0, 30.0], [11.0, 22.0, 33.0]])


def test_helix_geometry():
    ref = semi_helix()
    radius_m, climb_m = 8000.0, 500.0
    # Starts at the origin tangent to north, on a circle of radius R centred R to the east.
    assert_allclose(ref[0], 0.0, atol=0)
    assert_allclose(np.hypot(ref[:, 0], ref[:, 1] - radius_m), radius_m, rtol=1e-12)
    first_leg_heading = math.atan2(ref[1, 1] - ref[0, 1], ref[1, 0] - ref[0, 0])
    assert_allclose(first_leg_heading, math.radians(1.0) / 2, rtol=1e-9)  # chord: half a step
    # Climbs to the halfway waypoint, then descends symmetrically to the start altitude.
    alt = ref[:, 2]
    middle = len(ref) // 2
    assert len(ref) % 2 == 1
    assert alt[middle] == pytest.approx(climb_m, rel=1e-12) and alt.max() == alt[middle]
    assert np.all(np.diff(alt[:middle + 1]) > 0) and np.all(np.diff(alt[middle:]) < 0)
    assert_allclose(alt, alt[::-1], atol=1e-9)
    assert_allclose(alt[-1], 0.0, atol=1e-9)
    # Total turn 220°; waypoints 1° apart.
    heading = np.unwrap(np.arctan2(np.diff(ref[:, 1]), np.diff(ref[:, 0])))
    assert_allclose(heading[-1] - heading[0], math.radians(219.0), rtol=1e-9)
    assert_allclose(np.diff(heading), math.radians(1.0), rtol=1e-9)


def test_helix_bank_and_duration():
    ref = semi_helix()
    assert steady_bank_rad(V_TRIM_MPS, 8000.0) <= 0.35
    assert steady_bank_rad(V_TRIM_MPS + 2.0, 8000.0) <= 0.35  # the fastest ΔV commands
    duration_s = polyline_length_m(ref) / V_TRIM_MPS
    assert duration_s == pytest.approx(201.7, abs=0.1)
    # Longer than the scenarios, so the aircraft does not fly off the end of the reference.
    assert SCENARIO_DURATION_S < duration_s < SCENARIO_DURATION_S + 10.0


def test_helix_options():
    left_east = semi_helix(radius_m=7000.0, turn_angle_rad=math.pi, step_rad=0.1,
                           start_m=(100.0, 200.0, 1000.0), initial_heading_rad=math.pi / 2,
                           turn="left")
    # Heading east, turning left: the centre is R to the north; a half turn ends 2R north.
    assert_allclose(np.hypot(left_east[:, 0] - 7100.0, left_east[:, 1] - 200.0), 7000.0,
                    rtol=1e-12)
    assert_allclose(left_east[-1], [14100.0, 200.0, 1000.0], atol=1e-9)
    assert len(left_east) - 1 == 32  # ⌈π / 0.1⌉ = 32 steps, already even
    assert len(semi_helix(turn_angle_rad=1.0, step_rad=0.3)) - 1 == 4  # 4 rounded up to even


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"radius_m": -1.0}, "radius_m"), ({"turn_angle_rad": 7.0}, "turn_angle_rad"),
    ({"step_rad": 0.0}, "step_rad"), ({"step_rad": 5.0}, "step_rad"),
    ({"climb_m": math.nan}, "climb_m"), ({"turn": "up"}, "turn"),
    ({"start_m": (0.0, 0.0)}, "start_m"),
])
def test_helix_validation_names_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        semi_helix(**kwargs)


def test_waypoint_list():
    ref = waypoint_list([[1000.0, 0.0, 0.0], [2000.0, 500.0, -100.0]], start_m=(5.0, 5.0, 500.0))
    assert_allclose(ref, [[5.0, 5.0, 500.0], [1005.0, 5.0, 500.0], [2005.0, 505.0, 400.0]])
    for bad in ([], [[1.0, 2.0]], [[1.0, math.inf, 0.0]], [[1.0, 2.0, 3.0, 4.0]], "abc"):
        with pytest.raises(ValueError, match="offsets_m"):
            waypoint_list(bad)


# --- polyline distance ---------------------------------------------------------------------------

def test_polyline_distance_hand_cases():
    square = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [100.0, 100.0, 0.0]])
    # Above the middle of the first segment (not the nearest vertex, 70.7 m away).
    assert float(polyline_distance(square, (50.0, 0.0, 30.0))) == pytest.approx(30.0)
    # Beyond the end: the distance to the end vertex.
    assert float(polyline_distance(square, (100.0, 130.0, 40.0))) == pytest.approx(50.0)
    # Inside the corner: nearer the second segment.
    assert float(polyline_distance(square, (90.0, 40.0, 0.0))) == pytest.approx(10.0)
    positions = np.zeros((4, 5, 3))
    assert polyline_distance(square, positions).shape == (4, 5)
    assert polyline_distance(square, (0.0, 0.0, 0.0)).shape == ()
    assert float(polyline_distance([[1.0, 2.0, 3.0]], (1.0, 2.0, 5.0))) == 2.0
    # Zero-length segments are harmless.
    repeated = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [100.0, 0.0, 0.0]])
    assert float(polyline_distance(repeated, (50.0, 20.0, 0.0))) == pytest.approx(20.0)


coordinate = st.floats(-1000.0, 1000.0, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate)


@settings(max_examples=60, deadline=None)
@given(st.lists(point, min_size=1, max_size=6), st.lists(point, min_size=1, max_size=8))
def test_polyline_distance_against_dense_sampling(vertices, positions):
    vertices_a = np.array(vertices)
    positions_a = np.array(positions)
    exact = polyline_distance(vertices_a, positions_a)
    # Sample every segment densely; the sampled minimum bounds the exact distance from above
    # and exceeds it by at most half the sample spacing.
    samples_per_segment = 2000
    t = np.linspace(0.0, 1.0, samples_per_segment + 1)
    if len(vertices_a) == 1:
        samples, spacing = vertices_a, 0.0
    else:
        a, b = vertices_a[:-1], vertices_a[1:]
        samples = (a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]).reshape(-1, 3)
        spacing = float(np.linalg.norm(b - a, axis=1).max()) / samples_per_segment
    dense = np.linalg.norm(positions_a[:, None, :] - samples[None, :, :], axis=2).min(axis=1)
    assert np.all(exact <= dense + 1e-9)
    assert np.all(dense - exact <= 0.5 * spacing + 1e-9)


def test_polyline_distance_chunks_agree():
    rng = np.random.default_rng(5)
    vertices = rng.uniform(-1000, 1000, size=(300, 3))
    positions = rng.uniform(-1000, 1000, size=(3000, 3))  # many chunks of 2¹⁴ // 299 rows
    whole = polyline_distance(vertices, positions)
    one_by_one = np.array([float(polyline_distance(vertices, p)) for p in positions[:50]])
    assert_allclose(whole[:50], one_by_one, rtol=1e-12)
    assert_allclose(polyline_distance(vertices, positions[1000:1100]), whole[1000:1100],
                    rtol=1e-12)


# --- closed loop on a point-mass aircraft --------------------------------------------------------

@dataclass(frozen=True)
class Flight:
    t_s: np.ndarray
    position_m: np.ndarray  # (n, 3) north, east, alt
    phi_cmd_rad: np.ndarray
    guidance: Algorithm2Guidance


def _fly(reference, duration_s, config=None, bank_lag_s=1.0, gamma_lag_s=1.5, dt_s=0.05):
    """Fly a point mass from the reference's start, heading north at trim, for ``duration_s``."""
    guidance = Algorithm2Guidance(reference, config)
    n, e, h = (float(v) for v in reference[0])
    psi = phi = gamma = 0.0
    v = V_TRIM_MPS
    steps = int(round(duration_s / dt_s)) + 1
    t_s = np.arange(steps) * dt_s
    position = np.empty((steps, 3))
    phi_cmd = np.empty(steps)
    for k in range(steps):
        cmd = guidance.advance(t_s[k], (n, e, h), psi)
        position[k] = n, e, h
        phi_cmd[k] = cmd.phi_rad
        phi += dt_s * (cmd.phi_rad - phi) / bank_lag_s
        gamma += dt_s * (cmd.delta_theta_rad - gamma) / gamma_lag_s
        v += dt_s * (V_TRIM_MPS + cmd.delta_airspeed_mps - v) / 5.0
        psi += dt_s * G_MPS2 * math.tan(phi) / v
        n += dt_s * v * math.cos(gamma) * math.cos(psi)
        e += dt_s * v * math.cos(gamma) * math.sin(psi)
        h += dt_s * v * math.sin(gamma)
    return Flight(t_s, position, phi_cmd, guidance)


@pytest.mark.parametrize("radius_m", [300.0, 50.0], ids=["default-300m", "tight-50m"])
def test_closed_loop_reaches_the_single_waypoint(radius_m):
    ref = single_waypoint()
    flight = _fly(ref, 90.0, GuidanceConfig(acceptance_radius_m=radius_m))
    # Measured: passed by the sphere at 68.6 s, 296 m out (r = 300 m) and at 70.25 s, 48 m out
    # (r = 50 m); the 50 m run's closest approach is 18 m, so the law homes on the point.
    last = flight.guidance.events[-1]
    assert flight.guidance.is_finished()
    assert (last.index, last.reason) == (1, "radius")
    assert last.distance_m <= radius_m
    assert 66.0 < last.t_s < 72.0  # 10.63 km at ~152 m/s, plus the turn
    if radius_m == 50.0:
        closest = np.linalg.norm(flight.position_m - ref[1], axis=1).min()
        assert closest < 30.0


@pytest.mark.parametrize(("bank_lag_s", "rms_max_m"), [(1.0, 90.0), (2.0, 95.0)],
                         ids=["bank-lag-1s", "bank-lag-2s"])
def test_closed_loop_follows_the_helix(bank_lag_s, rms_max_m):
    ref = semi_helix()
    flight = _fly(ref, SCENARIO_DURATION_S, bank_lag_s=bank_lag_s, gamma_lag_s=1.5 * bank_lag_s)
    after = flight.t_s >= CAPTURE_S
    error = polyline_distance(ref, flight.position_m)[after]
    rms = float(np.sqrt(np.mean(error**2)))
    # Measured: RMS 81.4 m / max 121 m (1 s lag), 86.0 m / 140 m (2 s); the error is the
    # pursuit law's steady offset outside the turn (see guidance.algorithm2), 80 m on average.
    assert rms < rms_max_m
    assert error.max() < 150.0
    north, east, alt = flight.position_m[after].T
    outside_m = np.hypot(north, east - 8000.0) - 8000.0
    assert 60.0 < outside_m.mean() < 100.0
    # Altitude against the reference's altitude at the aircraft's angle round the circle
    # (measured max 4.0 m and 9.6 m).
    angle = np.mod(np.arctan2(north, 8000.0 - east), 2 * np.pi)
    ref_alt = 500.0 * (1.0 - np.abs(2.0 * angle / math.radians(220.0) - 1.0))
    assert np.abs(alt - ref_alt).max() < 15.0
    # Still on the helix at the end of the scenario, most of the way round.
    assert not flight.guidance.is_finished()
    assert flight.guidance.active_index > 0.9 * len(ref)
    # The bank command stays off its limit almost all the time after capture.
    assert np.mean(np.abs(flight.phi_cmd_rad[after]) >= 0.5) < 0.05
