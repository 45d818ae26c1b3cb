"""Path geometry (guidance.paths) and the path-following law on a point-mass aircraft.

The aircraft of these tests is kinematic: it turns at ``g tan φ / V`` with a first-order bank
lag, climbs at ``V sin γ`` with γ following the pitch command with a first-order lag, and flies
at a constant airspeed; its α and β are 0, so θ = γ. Real flights are in test_mission_metrics.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from guidance.path_following import PathFollowingConfig, PathFollowingGuidance, air_velocity_ned
from guidance.paths import (
    Arc,
    Line,
    Path,
    PathTracker,
    fillet_path,
    helix_path,
)
from guidance.trajectories import polyline_distance, semi_helix

G = 9.80665


def test_line_projection_signs() -> None:
    line = Line((0.0, 0.0, 100.0), (1000.0, 0.0, 200.0))  # northwards, climbing 0.1
    p = line.project(400.0, 30.0, 150.0)  # 30 m east = right of a northward line
    assert_allclose([p.s_m, p.lateral_m, p.vertical_m, p.course_rad, p.gradient],
                    [400.0, 30.0, 10.0, 0.0, 0.1], atol=1e-12)
    assert line.project(400.0, -30.0, 140.0).lateral_m == pytest.approx(-30.0)


@pytest.mark.parametrize("turn", ["right", "left"])
def test_arc_projection(turn: str) -> None:
    # a quarter circle of radius 1000 about the origin, starting due west of it heading north
    # (right turn) or due east heading north (left)
    start = math.pi if turn == "right" else 0.0
    arc = Arc((0.0, 0.0), 1000.0, start, 0.5 * math.pi, turn, 0.0, 0.0)  # type: ignore[arg-type]
    begin = arc.point_at(0.0)
    assert_allclose(begin[:2], [-1000.0, 0.0] if turn == "right" else [1000.0, 0.0], atol=1e-9)
    inside = arc.project(0.5 * begin[0], 0.0, 0.0)  # halfway to the centre
    side = 1.0 if turn == "right" else -1.0
    assert inside.lateral_m == pytest.approx(side * 500.0)  # the centre is right of a right turn
    assert inside.curvature_per_m == pytest.approx(side / 1000.0)
    # moving along it: a right turn from west of the centre heads north first... then east
    mid = arc.point_at(0.25 * math.pi * 1000.0)
    q = arc.project(*mid)
    assert q.lateral_m == pytest.approx(0.0, abs=1e-9)
    assert q.s_m == pytest.approx(0.25 * math.pi * 1000.0)


def test_helix_path_is_the_semi_helix() -> None:
    args = dict(radius_m=8000.0, turn_angle_rad=math.radians(220.0), climb_m=500.0)
    start, psi0 = np.array([100.0, -50.0, 3048.0]), 0.7
    polyline = semi_helix(**args, start_m=start, initial_heading_rad=psi0, turn="left")
    path = helix_path(**args, start_m=start, initial_heading_rad=psi0, turn="left")
    assert path.length_m == pytest.approx(8000.0 * math.radians(220.0))
    samples = path.sample(50.0)
    assert_allclose(samples[0], start, atol=1e-9)
    assert_allclose(samples[-1], polyline[-1], atol=1e-6)
    # the 1° chords are within R(1 − cos 0.5°) = 0.3 m of the arcs
    assert float(polyline_distance(polyline, samples).max()) < 0.35
    assert max(abs(p.gradient) for p in (s.project(*s.point_at(1.0)) for s in path.segments)) \
        == pytest.approx(500.0 / (0.5 * path.length_m))


def test_fillet_path_geometry() -> None:
    wp = np.array([[0.0, 0.0, 0.0], [5000.0, 0.0, 200.0], [5000.0, 6000.0, -100.0],
                   [0.0, 6000.0, 0.0]])
    radius = 1500.0
    path = fillet_path(wp, radius)
    segs = path.segments
    # joined end to end, tangent at every joint (course continuous)
    for a, b in zip(segs[:-1], segs[1:], strict=True):
        end, begin = a.point_at(a.length_m), b.point_at(0.0)
        assert_allclose(end, begin, atol=1e-6)
        ca = a.project(*a.point_at(a.length_m - 1e-3)).course_rad
        cb = b.project(*b.point_at(1e-3)).course_rad
        assert abs(math.remainder(ca - cb, 2.0 * math.pi)) < 1e-5
    # two 90° corners each cut by 2R − πR/2
    legs = 5000.0 + 6000.0 + 5000.0
    assert path.length_m == pytest.approx(legs - 2 * (2.0 - 0.5 * math.pi) * radius)
    # the fillet's midpoint is R(√2 − 1) from the corner and carries the corner's altitude
    mid = np.array([s.point_at(s.length_m) for s in segs])
    corner = np.linalg.norm(mid[:, :2] - wp[1, :2], axis=1)
    k = int(np.argmin(corner))
    assert corner[k] == pytest.approx(radius * (math.sqrt(2.0) - 1.0))
    assert mid[k, 2] == pytest.approx(200.0)
    assert_allclose(path.sample()[-1], wp[-1], atol=1e-9)


def test_fillet_that_does_not_fit() -> None:
    wp = [[0.0, 0.0, 0.0], [3000.0, 0.0, 0.0], [3000.0, 3000.0, 0.0], [0.0, 3000.0, 0.0]]
    fillet_path(wp, 1500.0)  # 1500 + 1500 on the middle leg: just fits
    with pytest.raises(ValueError, match="waypoint 1 to 2"):
        fillet_path(wp, 1600.0)


def test_tracker_walks_and_completes() -> None:
    path = Path([Line((0.0, 0.0, 0.0), (1000.0, 0.0, 0.0)),
                 Line((1000.0, 0.0, 0.0), (1000.0, 1000.0, 0.0))])
    tracker = PathTracker(path)
    tracker.update(500.0, 10.0, 0.0)
    assert (tracker.index, tracker.flown_m) == (0, 500.0)
    p = tracker.update(1010.0, 300.0, 0.0)  # past the first leg's end: on the second
    assert tracker.index == 1 and p.lateral_m == pytest.approx(-10.0)
    assert not tracker.complete
    tracker.update(1000.0, 1000.5, 0.0)
    assert tracker.complete and tracker.flown_m == path.length_m


def test_air_velocity_is_along_the_heading_wings_level() -> None:
    vn, ve, vd = air_velocity_ned(150.0, 0.05, 0.0, 0.0, 0.05, 0.3)  # θ = α: level flight
    assert_allclose([vn, ve, vd], [150.0 * math.cos(0.3), 150.0 * math.sin(0.3), 0.0],
                    atol=1e-9)


def fly_point_mass(law: PathFollowingGuidance, start: np.ndarray, psi0: float,
                   duration_s: float, speed: float = 152.4, tau_phi: float = 1.0,
                   tau_gamma: float = 1.5, dt: float = 0.02
                   ) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """Fly the kinematic aircraft; return positions (T, 3), banks and the tracker's laterals."""
    pos, psi, phi, gamma = start.astype(float).copy(), psi0, 0.0, 0.0
    out, banks, laterals = [], [], []
    tracker = PathTracker(law.path)
    for k in range(int(duration_s / dt)):
        if k % 5 == 0:  # guidance at 0.1 s
            cmd = law.advance(k * dt, pos, psi, (speed, 0.0, 0.0, phi, gamma))
        phi += dt / tau_phi * (cmd.phi_rad - phi)
        gamma += dt / tau_gamma * (cmd.delta_theta_rad - gamma)
        psi += dt * G * math.tan(phi) / speed
        pos += dt * speed * np.array([math.cos(gamma) * math.cos(psi),
                                      math.cos(gamma) * math.sin(psi), math.sin(gamma)])
        out.append(pos.copy())
        banks.append(phi)
        laterals.append(tracker.update(*pos).lateral_m)
        if tracker.complete:
            break
    return np.array(out), np.array(banks), laterals


@pytest.mark.parametrize("feed_forward", [True, False], ids=["feed-forward", "none"])
def test_no_standing_offset_on_the_helix(feed_forward: bool) -> None:
    """The turn's bank fed forward holds the helix without a cross-track offset.

    Without the feed-forward (and without the cross-track integral, off in both cases) the
    proportional law needs a standing error to bank: ~φ_ss/(k_χ χ_∞ 2/π k_e) on the vector
    field's linear part, more where it saturates.
    """
    path = helix_path(8000.0, math.radians(220.0), 500.0)
    config = PathFollowingConfig(cross_track_integral_gain_rad_per_m_s=0.0,
                                 curvature_feed_forward=feed_forward)
    law = PathFollowingGuidance(path, config)
    positions, banks, laterals = fly_point_mass(law, np.zeros(3), 0.0, 190.0)
    steady = np.abs(np.array(laterals)[int(40 / 0.02):])
    vertical = polyline_distance(semi_helix(), positions[int(20 / 0.02):])
    if feed_forward:
        assert steady.max() < 3.0
        assert float(vertical.max()) < 15.0
        assert float(np.abs(banks).max()) < 0.5
    else:
        assert steady.max() > 100.0


def test_fillets_are_flown_without_overshoot() -> None:
    wp = np.array([[0.0, 0.0, 0.0], [9000.0, 0.0, 400.0], [9000.0, 14000.0, 0.0],
                   [-5000.0, 14000.0, 400.0], [-5000.0, 22000.0, 0.0]])
    radius = 6490.0  # waypoints_climbs_path.yaml's (auto's 7657 m does not fit the 14 km legs)
    law = PathFollowingGuidance(fillet_path(wp, radius))
    positions, banks, laterals = fly_point_mass(law, np.zeros(3), 0.0, 400.0)
    assert len(positions) < int(400.0 / 0.02)  # it reached the path's end
    # measured 2.3 m across and 20.0 m up (at the gradient changes of ±0.08 at the fillets'
    # midpoints); the mission bounds are 150 m and 50 m
    assert float(np.abs(laterals).max()) < 10.0
    # vertical: the altitude above the filleted path after the 20 s capture (the path climbs
    # 0.045 from the start, the aircraft starts level)
    tracker = PathTracker(law.path)
    errors = [abs(tracker.update(*p).vertical_m) for p in positions]
    assert max(errors[int(20.0 / 0.02):]) < 25.0
    assert float(np.abs(banks).max()) <= 0.5


def test_passed_end_agrees_with_update() -> None:
    """The loop's per-step check and the metrics' projection advance on the same samples."""
    path = fillet_path([[0.0, 0.0, 0.0], [5000.0, 0.0, 0.0], [5000.0, 5000.0, 0.0],
                        [9000.0, 9000.0, 0.0]], 1500.0)
    rng = np.random.default_rng(3)
    track = path.sample(20.0)[:, :2] + rng.normal(0.0, 30.0, (len(path.sample(20.0)), 2))
    track = np.vstack([track, track[-1] + [[50.0 * k, 50.0 * k] for k in range(1, 5)]])
    slow, fast = PathTracker(path), PathTracker(path)
    done = []
    for n, e in track:
        slow.update(n, e, 0.0)
        assert fast.passed_end(n, e) == slow.complete and fast.index == slow.index
        done.append(slow.complete)
    assert done[-1] and not done[0]


def test_the_law_needs_air_data() -> None:
    law = PathFollowingGuidance(helix_path(8000.0, 1.0, 0.0))
    with pytest.raises(ValueError, match="air_data"):
        law.advance(0.0, (0.0, 0.0, 0.0), 0.0)
