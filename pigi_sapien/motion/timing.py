"""Time parameterisation that executes exactly the path collision checking validated.

A planned path is a polyline in joint space: every point on it was checked (no robot point moving more
than 2 cm between two checks). It is timed piece by piece: along each straight piece the configuration
is `a + u * s(t)` with `s(t)` a jerk-limited, rest-to-rest profile from ruckig, its limits the joint
limits divided by the piece's direction (`|u_j|`), so every joint's velocity, acceleration and jerk stay
within their limits at every instant, not only at samples, and the motion never leaves the checked line.
Pieces are merged where the polyline runs straight (a densified straight path is one piece).

The stored samples include every waypoint, so interpolating between samples stays on the polyline too.
(The earlier toppra spline through the waypoints cut corners by up to 12 mm and overshot joint limits
between grid points.)
"""

import itertools
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig
from ruckig import Trajectory as RuckigTrajectory

DT = 0.05  # seconds between stored samples

# Per joint (mplib order for Fetch): base x, y (m/s), yaw (rad/s), torso (m/s), head 2, arm 7, fingers 2.
VELOCITY = np.array([0.5, 0.5, 1.0, 0.1, 1.0, 1.0, 1.25, 1.45, 1.57, 1.52, 1.57, 2.26, 2.26, 0.05, 0.05])
ACCELERATION = np.array([1.0, 1.0, 1.5, 0.3, 2.0, 2.0, 2.5, 2.5, 2.5, 2.5, 2.5, 3.0, 3.0, 0.5, 0.5])
JERK = ACCELERATION * 5
STRAIGHT = 1e-4  # a waypoint whose neighbours' directions differ by less than this (radians) is no corner


@dataclass
class Piece:
    """One straight piece of a timed path: q(t) = start + direction * s(t - t0), s from `profile`."""

    t0: float
    start: np.ndarray
    direction: np.ndarray  # unit vector in joint space
    profile: RuckigTrajectory
    length: float

    @property
    def duration(self) -> float:
        return float(self.profile.duration)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration and jerk of every joint at time t (seconds from this piece's t0)."""
        s, ds, dds = (float(v[0]) for v in self.profile.at_time(float(np.clip(t, 0.0, self.duration))))
        jerk = self._jerk(t)
        u = self.direction
        return self.start + u * s, u * ds, u * dds, u * jerk

    def _jerk(self, t: float, h: float = 1e-5) -> float:
        lo, hi = max(0.0, t - h), min(self.duration, t + h)
        if hi <= lo:
            return 0.0
        return (float(self.profile.at_time(hi)[2][0]) - float(self.profile.at_time(lo)[2][0])) / (hi - lo)


@dataclass
class TimedPath:
    times: np.ndarray  # (n,) stored samples, every waypoint included
    positions: np.ndarray  # (n, dof)
    pieces: list[Piece]
    # For each stored sample: the index of the path waypoint it lies after and the fraction towards the
    # next one, so values attached to waypoints (a door's angle) can be timed along with the robot.
    waypoint: np.ndarray  # (n,) float: i + fraction

    @property
    def duration(self) -> float:
        return float(self.times[-1]) if len(self.times) else 0.0


def corners(path: np.ndarray) -> list[int]:
    """Indices of the waypoints where the polyline turns (first and last included); repeats dropped."""
    keep = [0] + [i for i in range(1, len(path)) if np.linalg.norm(path[i] - path[i - 1]) > 1e-9]
    out = [keep[0]]
    for k in range(1, len(keep) - 1):
        a = path[keep[k]] - path[out[-1]]
        b = path[keep[k + 1]] - path[keep[k]]
        cos = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
        if np.arccos(np.clip(cos, -1.0, 1.0)) > STRAIGHT:
            out.append(keep[k])
    if len(keep) > 1:
        out.append(keep[-1])
    return out


def _profile(length: float, direction: np.ndarray) -> RuckigTrajectory:
    """Jerk-limited rest-to-rest motion over `length` along `direction` within every joint's limits."""
    dof = len(direction)
    moving = np.abs(direction) > 1e-12
    scale = np.abs(direction[moving])
    generator = Ruckig(1)
    params = InputParameter(1)
    params.current_position = [0.0]
    params.target_position = [length]
    params.max_velocity = [float(np.min(VELOCITY[:dof][moving] / scale))]
    params.max_acceleration = [float(np.min(ACCELERATION[:dof][moving] / scale))]
    params.max_jerk = [float(np.min(JERK[:dof][moving] / scale))]
    trajectory = RuckigTrajectory(1)
    result = generator.calculate(params, trajectory)
    if result not in (Result.Working, Result.Finished):
        raise RuntimeError(f"ruckig found no profile for a path piece ({result})")
    return trajectory


def parameterise(path: np.ndarray, dt: float = DT) -> TimedPath:
    """Time a joint-space polyline, at rest at both ends and at every corner, exactly along its pieces."""
    path = np.asarray(path, dtype=float)
    idx = corners(path)
    if len(idx) < 2:
        return TimedPath(np.zeros(1), path[:1].copy(), [], np.zeros(1))
    cumulative = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]  # arc length per waypoint
    times, positions, waypoint, pieces = [0.0], [path[0]], [0.0], []
    clock = 0.0
    for a, b in itertools.pairwise(idx):
        delta = path[b] - path[a]
        length = float(np.linalg.norm(delta))
        piece = Piece(clock, path[a].copy(), delta / length, _profile(length, delta / length), length)
        pieces.append(piece)
        local = np.r_[np.arange(dt, piece.duration, dt), piece.duration]
        for t in local:
            s = float(piece.profile.at_time(float(t))[0][0])
            times.append(clock + float(t))
            positions.append(path[a] + piece.direction * s if t < piece.duration else path[b].copy())
            # Which original waypoint this arc length falls after (pieces may span merged waypoints).
            arc = cumulative[a] + s
            i = int(np.clip(np.searchsorted(cumulative, arc, side="right") - 1, 0, len(path) - 2))
            span = cumulative[i + 1] - cumulative[i]
            waypoint.append(i + (float(np.clip((arc - cumulative[i]) / span, 0.0, 1.0)) if span > 0 else 0.0))
        clock += piece.duration
    return TimedPath(np.array(times), np.array(positions), pieces, np.array(waypoint))


def peak_derivatives(timed: TimedPath, dt: float = 0.002) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The largest |velocity|, |acceleration| and |jerk| of each joint, evaluated every `dt` seconds."""
    dof = timed.positions.shape[1]
    peaks = [np.zeros(dof), np.zeros(dof), np.zeros(dof)]
    for piece in timed.pieces:
        for t in np.r_[np.arange(0.0, piece.duration, dt), piece.duration]:
            _, v, a, j = piece.state(float(t))
            for k, value in enumerate((v, a, j)):
                peaks[k] = np.maximum(peaks[k], np.abs(value))
    return peaks[0], peaks[1], peaks[2]


def check_limits(timed: TimedPath, lower: np.ndarray, upper: np.ndarray, dt: float = 0.002) -> list[str]:
    """Every limit the timed path breaks at a fine resolution (positions, velocity, acceleration, jerk)."""
    problems = []
    dof = timed.positions.shape[1]
    v, a, j = peak_derivatives(timed, dt)
    for name, peak, limit in (("velocity", v, VELOCITY), ("acceleration", a, ACCELERATION), ("jerk", j, JERK)):
        over = np.nonzero(peak > limit[:dof] * (1 + 1e-6) + 1e-9)[0]
        problems += [f"joint {k} {name} {peak[k]:.4g} > {limit[k]:.4g}" for k in over]
    for piece in timed.pieces:
        for t in np.r_[np.arange(0.0, piece.duration, dt), piece.duration]:
            q = piece.state(float(t))[0]
            bad = np.nonzero((q < lower - 1e-9) | (q > upper + 1e-9))[0]
            problems += [f"joint {k} position {q[k]:.5g} outside [{lower[k]:.5g}, {upper[k]:.5g}]" for k in bad]
    return problems
