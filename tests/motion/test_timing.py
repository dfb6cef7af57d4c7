"""Timing follows the checked polyline exactly, and holds every limit at every instant.

Limits are checked independently of ruckig's own derivatives: positions are sampled every millisecond
and differentiated numerically."""

import itertools

import numpy as np
import pytest

from pigi_sapien.motion.blending import BlendCheck
from pigi_sapien.motion.timing import ACCELERATION, JERK, VELOCITY, BlendPiece, check_limits, corners, parameterise

DOF = 15


def _polyline(rng: np.random.Generator, n: int = 6) -> np.ndarray:
    points = np.cumsum(rng.normal(0.0, 0.3, size=(n, DOF)), axis=0)
    points[:, 13:] = 0.02  # fingers held
    return points


def _distance_to_polyline(q: np.ndarray, path: np.ndarray) -> float:
    best = np.inf
    for a, b in itertools.pairwise(path):
        d = b - a
        t = np.clip(np.dot(q - a, d) / np.dot(d, d), 0.0, 1.0) if np.dot(d, d) > 0 else 0.0
        best = min(best, float(np.linalg.norm(q - (a + t * d))))
    return best


def _fine_positions(timed, dt: float = 1e-3) -> np.ndarray:  # type: ignore[no-untyped-def]
    out = []
    for piece in timed.pieces:
        out += [piece.state(float(t))[0] for t in np.arange(0.0, piece.duration, dt)]
    return np.array(out)


@pytest.mark.parametrize("seed", range(4))
def test_every_sample_lies_on_the_checked_polyline_and_waypoints_are_kept(seed: int) -> None:
    path = _polyline(np.random.default_rng(seed))
    timed = parameterise(path)
    assert max(_distance_to_polyline(q, path) for q in timed.positions) < 1e-9
    assert max(_distance_to_polyline(q, path) for q in _fine_positions(timed, 5e-3)) < 1e-9
    for waypoint in path:  # the stored samples include every corner, so interpolation stays on the path
        assert np.min(np.linalg.norm(timed.positions - waypoint, axis=1)) < 1e-9
    assert np.allclose(timed.positions[0], path[0]) and np.allclose(timed.positions[-1], path[-1])
    assert np.all(np.diff(timed.times) > 0)


@pytest.mark.parametrize("seed", range(4))
def test_limits_hold_between_samples(seed: int) -> None:
    path = _polyline(np.random.default_rng(10 + seed))
    timed = parameterise(path)
    dt = 1e-3
    q = _fine_positions(timed, dt)
    velocity = np.diff(q, axis=0) / dt
    acceleration = np.diff(velocity, axis=0) / dt
    assert np.all(np.abs(velocity).max(axis=0) <= VELOCITY * 1.001 + 1e-9)
    assert np.all(np.abs(acceleration).max(axis=0) <= ACCELERATION * 1.02 + 1e-6)
    lower, upper = path.min(axis=0), path.max(axis=0)
    assert check_limits(timed, lower, upper) == []


def test_jerk_is_limited_and_the_motion_starts_and_stops_at_rest() -> None:
    path = _polyline(np.random.default_rng(3), n=3)
    timed = parameterise(path)
    for piece in timed.pieces:
        for t in np.linspace(0.0, piece.duration, 200):
            _, _v, _a, j = piece.state(float(t))
            assert np.all(np.abs(j) <= JERK * (1 + 1e-3) + 1e-6)
        assert np.allclose(piece.state(0.0)[1], 0.0) and np.allclose(piece.state(piece.duration)[1], 0.0)


def test_joint_limits_at_waypoints_are_never_overshot() -> None:
    upper = np.full(DOF, 0.38615)
    path = np.zeros((4, DOF))
    path[1, 3] = path[2, 3] = upper[3]  # the torso at its limit, as IK leaves it
    path[2, 7] = 0.5
    timed = parameterise(path)
    assert check_limits(timed, np.full(DOF, -1.0), np.where(np.arange(DOF) == 3, upper, 1.0)) == []


def test_a_densified_straight_line_is_one_piece() -> None:
    line = np.linspace(np.zeros(DOF), np.ones(DOF) * 0.2, 40)
    assert corners(line) == [0, 39]
    timed = parameterise(line)
    assert len(timed.pieces) == 1
    assert np.all(np.diff(timed.waypoint) >= 0) and timed.waypoint[-1] == pytest.approx(38.0 + 1.0)


def test_waypoint_values_follow_the_robot() -> None:
    """A pull's door angle per waypoint is timed with the arm: samples map back onto path fractions."""
    path = np.zeros((5, DOF))
    path[:, 7] = [0.0, 0.1, 0.25, 0.3, 0.5]
    path[:, 8] = [0.0, 0.2, 0.1, 0.3, 0.2]
    timed = parameterise(path)
    angles = np.interp(timed.waypoint, np.arange(5), [0.0, 0.2, 0.4, 0.6, 0.8])
    assert angles[0] == 0.0 and angles[-1] == pytest.approx(0.8)
    assert np.all(np.diff(angles) >= -1e-12)


def _check(is_free, dof: int = DOF) -> BlendCheck:  # type: ignore[no-untyped-def]
    return BlendCheck(is_free, np.ones(dof), 0.02, np.full(dof, -100.0), np.full(dof, 100.0))


def _gentle_arc(n: int = 12) -> np.ndarray:
    """Like a door pull: many short pieces turning a little at each corner."""
    angles = np.linspace(0.0, 1.2, n)
    path = np.zeros((n, DOF))
    path[:, 7], path[:, 8], path[:, 9] = 0.4 * np.cos(angles), 0.4 * np.sin(angles), 0.2 * angles
    return path


def test_blends_pass_corners_without_stopping_within_every_limit() -> None:
    path = _gentle_arc()
    rest = parameterise(path)
    blended = parameterise(path, check=_check(lambda q, w: True))
    assert any(isinstance(p, BlendPiece) for p in blended.pieces)
    assert blended.duration < 0.9 * rest.duration
    assert check_limits(blended, np.full(DOF, -100.0), np.full(DOF, 100.0)) == []
    dt = 1e-3
    q = _fine_positions(blended, dt)
    velocity = np.diff(q, axis=0) / dt
    assert np.all(np.abs(velocity).max(axis=0) <= VELOCITY * 1.001 + 1e-9)
    assert np.allclose(blended.positions[0], path[0]) and np.allclose(blended.positions[-1], path[-1])
    assert np.all(np.diff(blended.waypoint) >= -1e-9)  # a door following the path moves one way


def test_a_blend_that_fails_the_check_is_not_taken() -> None:
    path = _gentle_arc()
    assert parameterise(path, check=_check(lambda q, w: False)).duration == pytest.approx(parameterise(path).duration)


def test_every_blend_sample_passes_the_check() -> None:
    """Re-check the blends of the final trajectory densely with the predicate they were accepted under:
    here, staying within 3 mm (joint space) of the checked polyline."""
    path = _gentle_arc()

    def near(q: np.ndarray, w: float) -> bool:
        return _distance_to_polyline(q, path) <= 0.003

    blended = parameterise(path, check=_check(near))
    blends = [p for p in blended.pieces if isinstance(p, BlendPiece)]
    assert blends
    for piece in blends:
        for t in np.linspace(0.0, piece.duration, 300):
            assert _distance_to_polyline(piece.state(float(t))[0], path) <= 0.003 + 1e-6
