"""Time parameterisation: toppra for each path under velocity and acceleration limits, ruckig for
jerk-limited joins between consecutive segments (ruckig's offline, segment-by-segment mode: no
intermediate waypoints, which would need its cloud service)."""

from dataclasses import dataclass

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from ruckig import InputParameter, Result, Ruckig
from ruckig import Trajectory as RuckigTrajectory

DT = 0.05  # seconds between stored samples

# Per joint (mplib order for Fetch): base x, y (m/s), yaw (rad/s), torso (m/s), head 2, arm 7, fingers 2.
VELOCITY = np.array([0.5, 0.5, 1.0, 0.1, 1.0, 1.0, 1.25, 1.45, 1.57, 1.52, 1.57, 2.26, 2.26, 0.05, 0.05])
ACCELERATION = np.array([1.0, 1.0, 1.5, 0.3, 2.0, 2.0, 2.5, 2.5, 2.5, 2.5, 2.5, 3.0, 3.0, 0.5, 0.5])
JERK = ACCELERATION * 5


@dataclass
class TimedPath:
    times: np.ndarray  # (n,)
    positions: np.ndarray  # (n, dof)

    @property
    def duration(self) -> float:
        return float(self.times[-1]) if len(self.times) else 0.0


def parameterise(path: np.ndarray, dt: float = DT) -> TimedPath:
    """Time-optimal timing of a joint path at rest at both ends (toppra)."""
    keep = [0] + [i for i in range(1, len(path)) if np.linalg.norm(path[i] - path[i - 1]) > 1e-6]
    waypoints = path[keep]
    if len(waypoints) < 2:
        return TimedPath(np.zeros(1), path[:1].copy())
    lengths = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))]
    ss = lengths / lengths[-1]
    dof = path.shape[1]
    spline = toppra.SplineInterpolator(ss, waypoints)
    velocity = toppra.constraint.JointVelocityConstraint(np.stack([-VELOCITY[:dof], VELOCITY[:dof]], axis=1))
    acceleration = toppra.constraint.JointAccelerationConstraint(
        np.stack([-ACCELERATION[:dof], ACCELERATION[:dof]], axis=1)
    )
    instance = toppra.algorithm.TOPPRA([velocity, acceleration], spline, parametrizer="ParametrizeConstAccel")
    trajectory = instance.compute_trajectory(0.0, 0.0)
    if trajectory is None:
        raise RuntimeError("toppra found no feasible timing for the path")
    times = np.r_[np.arange(0.0, trajectory.duration, dt), trajectory.duration]
    return TimedPath(times, np.asarray(trajectory(times)))


def join(start: np.ndarray, goal: np.ndarray, dt: float = DT) -> TimedPath:
    """A jerk-limited, rest-to-rest motion between two configurations (ruckig)."""
    dof = len(start)
    generator = Ruckig(dof)
    params = InputParameter(dof)
    params.current_position = list(start)
    params.target_position = list(goal)
    params.max_velocity = list(VELOCITY[:dof])
    params.max_acceleration = list(ACCELERATION[:dof])
    params.max_jerk = list(JERK[:dof])
    trajectory = RuckigTrajectory(dof)
    result = generator.calculate(params, trajectory)
    if result not in (Result.Working, Result.Finished):
        raise RuntimeError(f"ruckig could not join the segments ({result})")
    times = np.r_[np.arange(0.0, trajectory.duration, dt), trajectory.duration]
    positions = np.array([trajectory.at_time(float(t))[0] for t in times])
    return TimedPath(times, positions)
