"""Collision-free joint paths: moves by seeded RRT-Connect (`plan_path`), approaches and retreats by
checked straight lines."""

import logging
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from pigi_sapien.motion.collision_world import Collision, CollisionWorld
from pigi_sapien.motion.fingers import with_fingers
from pigi_sapien.motion.rrt import RRTSettings, densify, rrt_connect, segment_steps
from pigi_sapien.robot.model import FETCH

log = logging.getLogger(__name__)

# Metres any robot point (or held food) may move between collision checks along a joint-space segment:
# thinner than a door plus a finger, so nothing passes through a door between two checks.
SWEEP_STEP = 0.02
WAYPOINT_SPACING = 0.1  # largest joint change between the waypoints a move hands to time parameterisation
BASE_MARGIN = 1.0  # metres around start and goal the base may wander while planning a move
# Trees grown with 25 cm checks, then with 8 cm ones if that path fails the 2 cm check. Coarser trees are
# faster until too many paths fail the final check (`scripts/bench_motion.py` compares 8 to 40 cm).
MOVE = RRTSettings(resolution=SWEEP_STEP, search_resolutions=(0.25, 0.08), local_sigma=0.6)
WHOLE_BODY = FETCH.joints("base", "torso", "arm")
_SWEEP_RADII = dict(FETCH.sweep_radii)


class GroupPlanner:
    """RRT-Connect over some joints of a full configuration, the others held at the start's values."""

    def __init__(self, world: CollisionWorld, joints: tuple[str, ...], rng: np.random.Generator) -> None:
        self.world, self.rng = world, rng
        self.indices = np.array([world.index(j) for j in joints])
        limits = world.planner.joint_limits[self.indices]
        self.lower, self.upper = np.clip(limits[:, 0], -np.pi, np.pi), np.clip(limits[:, 1], -np.pi, np.pi)
        self.base = [i for i, j in enumerate(joints) if j in FETCH.group("base")[:2]]
        self.weights = tuple(_SWEEP_RADII[j] for j in joints)

    def plan(self, start: np.ndarray, goal: np.ndarray, settings: RRTSettings) -> np.ndarray | None:
        full = start.copy()

        def is_free(q: np.ndarray) -> bool:
            full[self.indices] = q
            return self.world.is_free(full)

        a, b = start[self.indices], goal[self.indices]
        lower, upper = self.lower.copy(), self.upper.copy()
        for i in self.base:  # the base explores around its two ends, not the whole 40 m range
            lower[i], upper[i] = min(a[i], b[i]) - BASE_MARGIN, max(a[i], b[i]) + BASE_MARGIN
        found = rrt_connect(is_free, a, b, lower, upper, self.rng, replace(settings, weights=self.weights))
        if found is None:
            return None
        out = np.tile(start, (len(found), 1))
        out[:, self.indices] = found
        return out


def plan_path(
    world: CollisionWorld, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator
) -> np.ndarray | None:
    """A path from start to goal (full configurations, mplib order) avoiding every obstacle, held food
    included, or None: the straight line if it is free, else RRT-Connect over base, torso and arm.

    Only those joints move; the others keep their start values. Planning in stages instead (fold the arm,
    drive, unfold) solved fewer real moves, more slowly (`scripts/bench_motion.py`)."""
    start = np.asarray(start, dtype=np.float64)
    target = start.copy()
    group = np.asarray(world.planner.move_group_joint_indices)
    target[group] = np.asarray(goal, dtype=np.float64)[group]
    path = GroupPlanner(world, WHOLE_BODY, rng).plan(start, target, MOVE)
    log.debug("move: %s", f"{len(path)} waypoints" if path is not None else "no path")
    return densify(path, WAYPOINT_SPACING) if path is not None else None


def open_hand(world: CollisionWorld, q: np.ndarray, opening: float) -> np.ndarray | None:
    """The fingers opening to joint value `opening` at configuration q, checked; None where they hit something."""
    return straight_path(world, q, with_fingers(world.joint_names, q, opening))[0]


def open_and_move(
    world: CollisionWorld, start: np.ndarray, opening: float, goal: np.ndarray, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray] | None:
    """Open the hand to finger joint `opening` where the robot stands, then move to `goal` with it open:
    the two paths, or None. Both start where earlier actions left the robot, so a failure is counted in
    `world.log.failed_moves` (SAMPLE-PLAN then backtracks through those actions)."""
    unfold = open_hand(world, start, opening)
    move = plan_path(world, unfold[-1], goal, rng) if unfold is not None else None
    if unfold is None or move is None:
        world.log.failed_moves += 1
        return None
    return unfold, move


def sweep_weights(world: CollisionWorld) -> tuple[float, ...]:
    """`FETCH.sweep_radii` in the order of full configurations (joints that never move while planning: 0)."""
    return tuple(_SWEEP_RADII.get(name, 0.0) for name in world.joint_names)


def straight_path(
    world: CollisionWorld,
    start: np.ndarray,
    goal: np.ndarray,
    ignore: tuple[str, ...] = (),
    ignore_held: bool = False,
    tolerate: Callable[[Collision], bool] | None = None,
) -> tuple[np.ndarray | None, list[Collision]]:
    """Interpolate start -> goal in joint space; the path, or None and the first collisions met."""
    steps = segment_steps(start, goal, SWEEP_STEP, sweep_weights(world)) + 1
    path = np.linspace(start, goal, max(2, steps))
    for q in path[1:]:
        hits = [c for c in world.collisions(q, ignore, ignore_held) if tolerate is None or not tolerate(c)]
        if hits:
            return None, hits
    return path, []
