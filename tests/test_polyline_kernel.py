"""The compiled nearest-point pass equals the numpy one and polyline_distance bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from flightsim.results import flight_metrics as fm
from flightsim.results.polyline_kernel import AVAILABLE
from guidance.trajectories import polyline_distance, semi_helix


def _numpy(points: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The numpy path of nearest_on_polyline (what runs without numba)."""
    step = np.diff(points, axis=0)
    bx, by, bz = step.T
    length2 = bx * bx + by * by + bz * bz
    inverse = np.divide(1.0, length2, out=np.zeros_like(length2), where=length2 > 0.0)
    distance, out = np.full(len(q), np.nan), np.full(q.shape, np.nan)
    good = np.flatnonzero(np.all(np.isfinite(q), axis=1))
    fm._nearest_numpy(points[:-1], step, inverse, q, good, distance, out)
    return distance, out


def _cases() -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(7)
    helix = semi_helix(start_m=(0.0, 0.0, 3000.0))
    around = helix[rng.integers(0, len(helix), 3000)] + rng.normal(0.0, 300.0, (3000, 3))
    repeated = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [100.0, 0.0, 0.0],
                         [100.0, 0.0, 0.0], [100.0, 50.0, 0.0]])  # zero-length segments
    square = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0], [0.0, 10.0, 0.0],
                       [0.0, 0.0, 0.0]])
    ties = np.array([[5.0, 5.0, 0.0], [5.0, 5.0, 3.0], [0.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    ragged = rng.normal(0.0, 50.0, (400, 3))
    ragged[::37] = np.nan  # non-finite rows
    ragged[5, 1] = np.inf
    return [(helix, around), (repeated, rng.normal(50.0, 80.0, (500, 3))), (square, ties),
            (rng.normal(0.0, 30.0, (9, 3)), ragged)]


@pytest.mark.skipif(not AVAILABLE, reason="numba not available: the numpy path is the one run")
@pytest.mark.parametrize("case", range(4))
def test_the_compiled_pass_is_the_numpy_one_bit_for_bit(case):
    points, q = _cases()[case]
    distance, nearest = fm.nearest_on_polyline(points, q)
    ref_distance, ref_nearest = _numpy(points, q)
    np.testing.assert_array_equal(distance, ref_distance)
    np.testing.assert_array_equal(nearest, ref_nearest)
    finite = np.all(np.isfinite(q), axis=1)
    np.testing.assert_array_equal(distance[finite], polyline_distance(points, q[finite]))
    assert np.all(np.isnan(distance[~finite])) and np.all(np.isnan(nearest[~finite]))


def test_the_nearest_point_is_on_the_polyline_and_no_vertex_is_nearer():
    points, q = _cases()[0]
    distance, nearest = fm.nearest_on_polyline(points, q)
    np.testing.assert_allclose(np.linalg.norm(q - nearest, axis=1), distance, rtol=1e-12)
    assert np.all(polyline_distance(points, nearest) < 1e-6)  # on the path
    to_vertices = np.linalg.norm(q[:, None, :] - points[None, :, :], axis=2).min(axis=1)
    assert np.all(distance <= to_vertices + 1e-9)


def test_a_tie_goes_to_the_earliest_segment():
    points = np.array([[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, -1.0, 0.0], [-1.0, -1.0, 0.0]])
    distance, nearest = fm.nearest_on_polyline(points, np.zeros((1, 3)))
    assert distance[0] == 1.0
    np.testing.assert_array_equal(nearest[0], [0.0, 1.0, 0.0])  # segment 0, not 2


def test_one_vertex_is_that_point():
    distance, nearest = fm.nearest_on_polyline(np.array([[1.0, 2.0, 2.0]]),
                                               np.array([[1.0, 2.0, 5.0], [np.nan, 0, 0]]))
    assert distance[0] == 3.0 and np.isnan(distance[1])
    np.testing.assert_array_equal(nearest[0], [1.0, 2.0, 2.0])
