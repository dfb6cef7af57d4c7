"""Time parameterisation that executes exactly the path collision checking validated.

A planned path is a polyline in joint space: every point on it was checked (no robot point moving more
than 2 cm between two checks). It is timed piece by piece: along each straight piece the configuration
is `a + u * s(t)` with `s(t)` a jerk-limited, rest-to-rest profile from ruckig, its limits the joint
limits divided by the piece's direction (`|u_j|`), so every joint's velocity, acceleration and jerk stay
within their limits at every instant, not only at samples, and the motion never leaves the checked line.
Pieces are merged where the polyline runs straight (a densified straight path is one piece).

Samples are stored on one even clock between stops (so finite differences bound the derivatives) and at
every waypoint where the robot stops, so interpolating between samples stays on the polyline there.
With a `BlendCheck`, corners are blended instead of stopped at, where the blend is checked (`blending`).
(The earlier toppra spline through the waypoints cut corners by up to 12 mm and overshot joint limits
between grid points.)
"""

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig
from ruckig import Trajectory as RuckigTrajectory

from pigi_sapien.motion.blending import Blend, BlendCheck, blend_options, passes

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
    pieces: list["Piece | BlendPiece"]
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


def _profile(length: float, direction: np.ndarray, v0: float = 0.0, v1: float = 0.0) -> RuckigTrajectory | None:
    """Jerk-limited motion over `length` along `direction`, from speed v0 to v1, within every joint's limits;
    None when it cannot stay on the piece (it would have to overshoot its end to change speed)."""
    dof = len(direction)
    moving = np.abs(direction) > 1e-12
    scale = np.abs(direction[moving])
    generator = Ruckig(1)
    params = InputParameter(1)
    params.current_position, params.current_velocity = [0.0], [v0]
    params.target_position, params.target_velocity = [length], [v1]
    params.max_velocity = [float(np.min(VELOCITY[:dof][moving] / scale))]
    params.max_acceleration = [float(np.min(ACCELERATION[:dof][moving] / scale))]
    params.max_jerk = [float(np.min(JERK[:dof][moving] / scale))]
    trajectory = RuckigTrajectory(1)
    result = generator.calculate(params, trajectory)
    if result not in (Result.Working, Result.Finished):
        if v0 == 0.0 and v1 == 0.0:
            raise RuntimeError(f"ruckig found no profile for a path piece ({result})")
        return None
    extrema = trajectory.position_extrema[0]
    if extrema.min < -1e-9 or extrema.max > length + 1e-9:
        return None
    return trajectory


@dataclass
class BlendPiece:
    """A corner blend: a multi-joint ruckig motion that leaves the polyline near a corner (checked)."""

    t0: float
    profile: RuckigTrajectory
    waypoints: tuple[float, float]  # the path's waypoint coordinate where the blend starts and ends

    @property
    def duration(self) -> float:
        return float(self.profile.duration)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        t = float(np.clip(t, 0.0, self.duration))
        q, v, a = (np.asarray(x) for x in self.profile.at_time(t))
        lo, hi = max(0.0, t - 1e-5), min(self.duration, t + 1e-5)
        jerk = (np.asarray(self.profile.at_time(hi)[2]) - np.asarray(self.profile.at_time(lo)[2])) / max(hi - lo, 1e-12)
        return q, v, a, jerk


def _faster_than_stopping(
    options: list[Blend], before: float, after: float, u1: np.ndarray, u2: np.ndarray
) -> list[Blend]:
    """The blends that get through the corner sooner than stopping there, fastest first (counting the two
    adjacent pieces from rest and to rest, and the blend)."""

    def duration(length: float, u: np.ndarray, v0: float, v1: float) -> float:
        profile = _profile(length, u, v0, v1) if length > 0 else None
        return float(profile.duration) if profile is not None else math.inf

    stop = duration(before, u1, 0.0, 0.0) + duration(after, u2, 0.0, 0.0)
    timed = []
    for blend in options:
        total = (
            duration(before - blend.delta, u1, 0.0, blend.speed)
            + float(blend.trajectory.duration)
            + duration(after - blend.delta, u2, blend.speed, 0.0)
        )
        if total < stop - 1e-3:
            timed.append((total, blend))
    return [blend for _, blend in sorted(timed, key=lambda x: x[0])]


def parameterise(path: np.ndarray, dt: float = DT, check: BlendCheck | None = None) -> TimedPath:
    """Time a joint-space polyline exactly along its pieces, at rest at both ends.

    Without `check` the robot stops at every corner. With it, each corner is blended where a blend passes
    the check (`blending.blend_corner`): the robot leaves one piece moving and joins the next moving,
    without stopping; elsewhere it stops there."""
    path = np.asarray(path, dtype=float)
    idx = corners(path)
    if len(idx) < 2:
        return TimedPath(np.zeros(1), path[:1].copy(), [], np.zeros(1))
    cumulative = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]  # arc length per waypoint
    lengths = [float(np.linalg.norm(path[b] - path[a])) for a, b in itertools.pairwise(idx)]
    units = [(path[b] - path[a]) / n for (a, b), n in zip(itertools.pairwise(idx), lengths, strict=True)]

    def coordinate(arc: float) -> float:
        """The waypoint coordinate (index + fraction) of an arc length along the path."""
        i = int(np.clip(np.searchsorted(cumulative, arc, side="right") - 1, 0, len(path) - 2))
        span = cumulative[i + 1] - cumulative[i]
        return i + (float(np.clip((arc - cumulative[i]) / span, 0.0, 1.0)) if span > 0 else 0.0)

    blends: dict[int, Blend] = {}
    if check is not None:
        for k in range(1, len(idx) - 1):  # corner k joins pieces k-1 and k
            arc = cumulative[idx[k]]
            options = blend_options(
                path[idx[k]],
                units[k - 1],
                units[k],
                0.4 * min(lengths[k - 1], lengths[k]),
                (VELOCITY, ACCELERATION, JERK),
            )
            ends = lambda d, arc=arc: (coordinate(arc - d), coordinate(arc + d))  # type: ignore[misc]  # noqa: E731
            for blend in _faster_than_stopping(options, lengths[k - 1], lengths[k], units[k - 1], units[k]):
                if passes(blend, ends, check):
                    blends[k] = blend
                    break
    profiles: list[RuckigTrajectory] = []
    k = 0
    while k < len(lengths):  # each piece from its start (after a blend) to its end (before one)
        start_blend, end_blend = blends.get(k), blends.get(k + 1)
        skip = (start_blend.delta if start_blend else 0.0) + (end_blend.delta if end_blend else 0.0)
        v0, v1 = (start_blend.speed if start_blend else 0.0), (end_blend.speed if end_blend else 0.0)
        profile = _profile(lengths[k] - skip, units[k], v0, v1) if lengths[k] > skip else None
        if profile is None:  # too short to change speed on: stop at a corner instead, and start over
            del blends[k + 1 if end_blend is not None else k]
            profiles, k = [], 0
            continue
        profiles.append(profile)
        k += 1
    pieces: list[Piece | BlendPiece] = []
    samplers: list[Callable[[float], tuple[np.ndarray, float]]] = []  # per piece: local time -> (q, coordinate)
    stops = [0.0]  # times the robot is at rest at a waypoint
    stop_points = [path[0].copy()]
    stop_coordinates = [0.0]
    clock = 0.0
    for k, profile in enumerate(profiles):
        a, b = idx[k], idx[k + 1]
        offset = blends[k].delta if k in blends else 0.0
        line = Piece(clock, path[a] + units[k] * offset, units[k], profile, lengths[k])

        def on_line(t: float, line: Piece = line, a: int = a, offset: float = offset) -> tuple[np.ndarray, float]:
            s = float(line.profile.at_time(t)[0][0])
            return line.start + line.direction * s, coordinate(cumulative[a] + offset + s)

        pieces.append(line)
        samplers.append(on_line)
        clock += line.duration
        if k + 1 not in blends:
            stops.append(clock)
            stop_points.append(path[b].copy())
            stop_coordinates.append(float(b))
            continue
        blend = blends[k + 1]
        span = (coordinate(cumulative[b] - blend.delta), coordinate(cumulative[b] + blend.delta))
        piece = BlendPiece(clock, blend.trajectory, span)

        def on_blend(t: float, piece: BlendPiece = piece) -> tuple[np.ndarray, float]:
            f = t / piece.duration if piece.duration > 0 else 1.0
            w0, w1 = piece.waypoints
            return np.asarray(piece.profile.at_time(t)[0]), w0 + f * (w1 - w0)

        pieces.append(piece)
        samplers.append(on_blend)
        clock += piece.duration
    # Samples on one even clock from each stop to the next (so finite differences bound the derivatives),
    # and every stop exactly (so interpolating between samples never cuts a corner where the robot stops).
    starts = np.array([p.t0 for p in pieces])
    times, positions, waypoint = [], [], []
    for k in range(len(stops) - 1):
        t_a, t_b = stops[k], stops[k + 1]
        times.append(t_a)
        positions.append(stop_points[k])
        waypoint.append(stop_coordinates[k])
        for t in np.arange(t_a + dt, t_b - 1e-9, dt):
            i = int(np.searchsorted(starts, t, side="right") - 1)
            q, w = samplers[i](float(t - starts[i]))
            times.append(float(t))
            positions.append(q)
            waypoint.append(w)
    times.append(stops[-1])
    positions.append(stop_points[-1])
    waypoint.append(stop_coordinates[-1])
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
