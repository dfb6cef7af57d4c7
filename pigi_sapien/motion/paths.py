"""Collision-free joint paths: moves by seeded RRT-Connect (`plan_path`), approaches and retreats by
checked straight lines."""

import logging
from collections.abc import Callable

import numpy as np

from pigi_sapien.motion.collision_world import Collision, CollisionWorld
from pigi_sapien.motion.rrt import RRTSettings, densify, rrt_connect
from pigi_sapien.robot.fetch import ARM_JOINTS, BASE_JOINTS, TUCKED_ARM

log = logging.getLogger(__name__)

CHECK_STEP = 0.03  # radians (or metres) between collision checks along a straight segment
WAYPOINT_SPACING = 0.1  # largest joint change between the waypoints a move hands to time parameterisation
BASE_MARGIN = 1.0  # metres around start and goal the base may wander while planning a move
MOVE = RRTSettings(resolution=CHECK_STEP, max_iterations=300)  # whole body
STRAIGHT = RRTSettings(resolution=CHECK_STEP, max_iterations=0)  # the straight line only
STAGE = RRTSettings(resolution=CHECK_STEP, max_iterations=200)  # one stage of a folded move
WHOLE_BODY = (*BASE_JOINTS, "torso_lift_joint", *ARM_JOINTS)
DRIVE = (*BASE_JOINTS, "torso_lift_joint")


class _Group:
    """RRT-Connect over some joints of a full configuration, the others held at the start's values."""

    def __init__(self, world: CollisionWorld, joints: tuple[str, ...], rng: np.random.Generator) -> None:
        self.world, self.rng = world, rng
        self.indices = np.array([world.index(j) for j in joints])
        limits = world.planner.joint_limits[self.indices]
        self.lower, self.upper = np.clip(limits[:, 0], -np.pi, np.pi), np.clip(limits[:, 1], -np.pi, np.pi)
        self.base = [i for i, j in enumerate(joints) if j in BASE_JOINTS[:2]]

    def plan(self, start: np.ndarray, goal: np.ndarray, settings: RRTSettings) -> np.ndarray | None:
        full = start.copy()

        def is_free(q: np.ndarray) -> bool:
            full[self.indices] = q
            return not self.world.collisions(full)

        a, b = start[self.indices], goal[self.indices]
        lower, upper = self.lower.copy(), self.upper.copy()
        for i in self.base:  # the base explores around its two ends, not the whole 40 m range
            lower[i], upper[i] = min(a[i], b[i]) - BASE_MARGIN, max(a[i], b[i]) + BASE_MARGIN
        found = rrt_connect(is_free, a, b, lower, upper, self.rng, settings)
        if found is None:
            return None
        out = np.tile(start, (len(found), 1))
        out[:, self.indices] = found
        return out


def plan_path(
    world: CollisionWorld, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator
) -> np.ndarray | None:
    """A path from start to goal (full configurations, mplib order) avoiding every obstacle, held food
    included, or None. Only base, torso and arm move; other joints keep their start values.

    First the straight line; then, as a mobile manipulator is usually driven, fold the arm (base fixed),
    drive with it folded, unfold (each a small RRT over the joints it moves); last, one RRT over base,
    torso and arm together. Whole-body RRT alone spent most of its time on long drives with the arm
    out over the tables."""
    start = np.asarray(start, dtype=np.float64)
    target = start.copy()
    group = np.asarray(world.planner.move_group_joint_indices)
    target[group] = np.asarray(goal, dtype=np.float64)[group]
    whole = _Group(world, WHOLE_BODY, rng)
    path = whole.plan(start, target, STRAIGHT)
    if path is None:
        path = _staged(world, start, target, rng)
    if path is None:
        path = whole.plan(start, target, MOVE)
        log.debug("whole-body move: %s", "found" if path is not None else "failed")
    return densify(path, WAYPOINT_SPACING) if path is not None else None


def _staged(world: CollisionWorld, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> np.ndarray | None:
    arm = np.array([world.index(j) for j in ARM_JOINTS])
    folded_here, folded_there = start.copy(), goal.copy()
    folded_here[arm] = folded_there[arm] = TUCKED_ARM
    if world.collisions(folded_here) or world.collisions(folded_there):
        log.debug("folded move: folded arm in collision")
        return None  # e.g. the held food would fold into the robot
    legs: list[np.ndarray] = []
    for joints, a, b in (
        (ARM_JOINTS, start, folded_here),
        (DRIVE, folded_here, folded_there),
        (ARM_JOINTS, folded_there, goal),
    ):
        leg = _Group(world, joints, rng).plan(a, b, STAGE)
        if leg is None:
            log.debug("folded move: stage %d of 3 failed", len(legs) + 1)
            return None
        legs.append(leg if not legs else leg[1:])
    return np.concatenate(legs)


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
