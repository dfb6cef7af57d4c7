"""Corner blends: passing a corner of a checked polyline without stopping, where the blend is checked.

At a corner w between pieces with directions u1 and u2, the robot leaves the first piece at distance
`delta` before w moving at speed c along u1 and joins the second at `delta` after w moving at c along
u2; between the two, ruckig finds a jerk-limited motion within every joint's limits. The blend leaves
the polyline, so it is accepted only when every configuration along it (no robot point moving more than
half the checker's resolution between two checks) passes the caller's collision check and lies within
the joint limits; of the blends that pass, the one that gets through the corner soonest is taken, when it is
sooner than stopping there.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig
from ruckig import Trajectory as RuckigTrajectory

BLEND_REACH = 0.12  # joint-space distance from a corner within which a blend may leave the path
SPEED_FRACTIONS = (0.8, 0.4, 0.15)  # corner speeds tried, as fractions of the slower adjacent piece's top speed


@dataclass(frozen=True)
class BlendCheck:
    """What a blend must satisfy: `is_free(q, w)` (w: the path's waypoint coordinate, e.g. for a door that
    moves along a pull) for configurations at most `resolution` of sweep apart (`weights`: metres of robot
    sweep per unit joint change), and the joint limits."""

    is_free: Callable[[np.ndarray, float], bool]
    weights: np.ndarray
    resolution: float
    lower: np.ndarray
    upper: np.ndarray


@dataclass
class Blend:
    delta: float  # distance before and after the corner where the blend starts and ends
    speed: float  # along-path speed at both ends
    trajectory: RuckigTrajectory


def piece_speed(direction: np.ndarray, velocity: np.ndarray) -> float:
    """The top along-path speed on a piece with unit `direction` (every joint within its velocity limit)."""
    moving = np.abs(direction) > 1e-12
    return float(np.min(velocity[moving] / np.abs(direction[moving])))


def blend_options(
    corner: np.ndarray,
    before: np.ndarray,
    after: np.ndarray,
    room: float,
    limits: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> list[Blend]:
    """Candidate blends through `corner` between unit directions `before` and `after` (two reaches, a few
    corner speeds), not yet checked: the caller checks them fastest first (`passes`) and stops at the
    corner when none that passes is faster. `room` bounds how far from the corner they may start and end."""
    velocity, acceleration, jerk = limits
    # Corner speeds as fractions of what the pieces allow: the top speed, and what the acceleration limit
    # reaches over the room left on them (a short piece never gets to top speed).
    reachable = math.sqrt(min(piece_speed(before, acceleration), piece_speed(after, acceleration)) * room / 0.4)
    top = min(piece_speed(before, velocity), piece_speed(after, velocity), reachable)
    options = []
    for reach in (min(BLEND_REACH, room), min(BLEND_REACH, room) / 3):
        if reach <= 1e-4:
            continue
        entry, exit_ = corner - reach * before, corner + reach * after
        for fraction in SPEED_FRACTIONS:
            c = fraction * top
            trajectory = _ruckig(entry, c * before, exit_, c * after, velocity, acceleration, jerk)
            if trajectory is not None:
                options.append(Blend(reach, c, trajectory))
    return options


def passes(blend: Blend, coordinates: Callable[[float], tuple[float, float]], check: BlendCheck) -> bool:
    """Whether a blend stays within the joint limits and passes the collision check all along."""
    return _checked(blend.trajectory, coordinates(blend.delta), check)


def _ruckig(
    start: np.ndarray,
    v0: np.ndarray,
    goal: np.ndarray,
    v1: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    jerk: np.ndarray,
) -> RuckigTrajectory | None:
    dof = len(start)
    params = InputParameter(dof)
    params.current_position, params.current_velocity = list(start), list(v0)
    params.target_position, params.target_velocity = list(goal), list(v1)
    params.max_velocity = list(velocity[:dof])
    params.max_acceleration = list(acceleration[:dof])
    params.max_jerk = list(jerk[:dof])
    trajectory = RuckigTrajectory(dof)
    if Ruckig(dof).calculate(params, trajectory) not in (Result.Working, Result.Finished):
        return None
    return trajectory


def _checked(trajectory: RuckigTrajectory, ends: tuple[float, float], check: BlendCheck, dt: float = 0.002) -> bool:
    """Joint limits every 2 ms, and the collision check at least every half `resolution` of sweep."""
    last: np.ndarray | None = None
    duration = float(trajectory.duration)
    times = np.r_[np.arange(0.0, duration, dt), duration]
    for t in times:
        q = np.asarray(trajectory.at_time(float(t))[0])
        if np.any(q < check.lower - 1e-9) or np.any(q > check.upper + 1e-9):
            return False
        if last is None or float(np.dot(check.weights, np.abs(q - last))) >= check.resolution / 2 or t == times[-1]:
            w = ends[0] + (t / duration if duration > 0 else 1.0) * (ends[1] - ends[0])
            if not check.is_free(q, w):
                return False
            last = q
    return True
