"""Collision-free joint paths: moves by a seeded RRT-Connect over base, torso and arm (after trying the
straight line), approaches and retreats by checked straight lines."""

from collections.abc import Callable

import numpy as np

from pigi_sapien.motion.collision_world import Collision, CollisionWorld
from pigi_sapien.motion.rrt import RRTSettings, densify, rrt_connect
from pigi_sapien.robot.fetch import BASE_JOINTS

CHECK_STEP = 0.03  # radians (or metres) between collision checks along a straight segment
WAYPOINT_SPACING = 0.1  # largest joint change between the waypoints a move hands to time parameterisation
BASE_MARGIN = 1.0  # metres around start and goal the base may wander while planning a move
MOVE = RRTSettings(resolution=CHECK_STEP)


def plan_path(
    world: CollisionWorld,
    start: np.ndarray,
    goal: np.ndarray,
    rng: np.random.Generator,
    settings: RRTSettings = MOVE,
) -> np.ndarray | None:
    """A path from start to goal (full configurations, mplib order) avoiding every obstacle, held food
    included, or None. Only the planning group (base, torso, arm) moves; other joints keep their start."""
    start = np.asarray(start, dtype=np.float64)
    group = np.asarray(world.planner.move_group_joint_indices)
    full = start.copy()

    def is_free(q: np.ndarray) -> bool:
        full[group] = q
        return not world.collisions(full)

    limits = world.planner.joint_limits
    lower = np.clip(limits[:, 0], -np.pi, np.pi)[group]
    upper = np.clip(limits[:, 1], -np.pi, np.pi)[group]
    a, b = start[group], np.asarray(goal, dtype=np.float64)[group]
    for joint in BASE_JOINTS[:2]:
        i = int(np.flatnonzero(group == world.index(joint))[0])
        lower[i], upper[i] = min(a[i], b[i]) - BASE_MARGIN, max(a[i], b[i]) + BASE_MARGIN
    found = rrt_connect(is_free, a, b, lower, upper, rng, settings)
    if found is None:
        return None
    waypoints = densify(found, WAYPOINT_SPACING)
    out = np.tile(start, (len(waypoints), 1))
    out[:, group] = waypoints
    return out


def straight_path(
    world: CollisionWorld,
    start: np.ndarray,
    goal: np.ndarray,
    ignore: tuple[str, ...] = (),
    ignore_held: bool = False,
    tolerate: Callable[[Collision], bool] | None = None,
) -> tuple[np.ndarray | None, list[Collision]]:
    """Interpolate start -> goal in joint space; the path, or None and the first collisions met."""
    steps = max(2, int(np.ceil(np.max(np.abs(goal - start)) / CHECK_STEP)) + 1)
    path = np.linspace(start, goal, steps)
    for q in path[1:]:
        hits = [c for c in world.collisions(q, ignore, ignore_held) if tolerate is None or not tolerate(c)]
        if hits:
            return None, hits
    return path, []
