"""Collision-free joint paths: RRT-Connect (mplib/OMPL) for moves, checked straight lines for approaches."""

from collections.abc import Callable

import numpy as np

from pigi_sapien.motion.collision_world import Collision, CollisionWorld

CHECK_STEP = 0.03  # radians (or metres) between collision checks along a straight segment


def plan_path(world: CollisionWorld, start: np.ndarray, goal: np.ndarray, time_limit: float = 1.5) -> np.ndarray | None:
    """A path from start to goal (full configurations, mplib order) avoiding every obstacle, or None."""
    planner = world.planner
    group = np.asarray(planner.move_group_joint_indices)
    planner.robot.set_qpos(np.asarray(start, dtype=np.float64), True)
    world.world.set_use_attach(world.held is not None)
    status, path = planner.planner.plan(
        np.asarray(start, dtype=np.float64)[group],
        [np.asarray(goal, dtype=np.float64)[group]],
        time=time_limit,
        range=0.15,
    )
    if not status.startswith("Exact solution") or len(path) == 0:
        return None
    full = np.tile(np.asarray(start, dtype=np.float64), (len(path), 1))
    full[:, group] = path
    full[-1] = goal
    return full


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
