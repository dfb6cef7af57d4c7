"""Inverse kinematics for Fetch with failure reasons: unreachable, or reachable but in collision (with what)."""

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import sapien

from pigi_sapien.motion.collision_world import Collision, CollisionWorld
from pigi_sapien.robot.model import FETCH

POSITION_TOLERANCE = 0.005  # metres
# Arm seeds tried after the caller's: reaching straight ahead (side grasps, handles) and reaching ahead with
# the shoulder and wrist bent down (grasps from above). Random restarts follow.
ARM_SEEDS = ((0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), (0.0, 0.4, 0.0, 0.3, 0.0, 1.2, 0.0))
ANGLE_TOLERANCE = 0.03  # radians
# CLIK step and iteration cap. mplib's defaults (dt 0.1, 1000 iterations) converge slowly: on 1398 IK
# queries logged from real refinements they solved 306 in 2.8 ms each; dt 1.0 with 500 iterations
# solved 982 (a superset) in 1.1 ms each.
CLIK_STEP = 1.0
CLIK_ITERATIONS = 500


@dataclass
class IKResult:
    q: np.ndarray | None  # mplib joint order
    reason: str  # "ok", "unreachable" or "collision"
    collisions: list[Collision] = field(default_factory=list)
    error: float = float("inf")

    @property
    def ok(self) -> bool:
        return self.q is not None

    def describe(self) -> str:
        if self.reason == "collision":
            names = sorted({c.obstacle for c in self.collisions})
            return f"collision with {', '.join(names)}"
        if self.reason == "unreachable":
            return f"no IK (closest {self.error * 100:.1f} cm away)"
        return "ok"


def pose_error(a: sapien.Pose, b: sapien.Pose) -> tuple[float, float]:
    """Distance (metres) and rotation angle (radians) between two poses."""
    position = float(np.linalg.norm(np.asarray(a.p) - np.asarray(b.p)))
    dot = abs(float(np.dot(a.q, b.q)))
    return position, 2 * float(np.arccos(min(1.0, dot)))


def solve_ik(
    world: CollisionWorld,
    target: sapien.Pose,
    seed: np.ndarray,
    rng: np.random.Generator,
    free_joints: tuple[str, ...] = FETCH.joints("torso", "arm"),
    tries: int = 10,
    ignore: tuple[str, ...] = (),
    ignore_held: bool = False,
    tolerate: Callable[[Collision], bool] | None = None,
    position_tolerance: float = POSITION_TOLERANCE,
    angle_tolerance: float = ANGLE_TOLERANCE,
) -> IKResult:
    """A collision-free configuration putting the gripper at `target`, moving only `free_joints`.

    The seed is tried first, then the `ARM_SEEDS`, then random configurations of the free joints.
    Collisions with objects whose names start with one of `ignore` (e.g. the food being grasped) do not
    count.
    """
    planner = world.planner
    limits = planner.joint_limits
    lo = np.clip(limits[:, 0], -np.pi, np.pi).astype(np.float64)
    hi = np.clip(limits[:, 1], -np.pi, np.pi).astype(np.float64)
    free = np.array([n in free_joints for n in world.joint_names])
    lo[~free] = seed[~free]
    hi[~free] = seed[~free]
    goal = np.concatenate([target.p, target.q]).astype(np.float64)
    best = IKResult(None, "unreachable")
    arm_index = [world.index(j) for j in FETCH.group("arm")]
    # After the seed itself, the fixed arm seeds it does not already hold, then random arms.
    fixed = [arm for arm in ARM_SEEDS if not np.allclose(seed[arm_index], arm)]
    for attempt in range(tries):
        init = np.asarray(seed, dtype=np.float64).copy()
        if 1 <= attempt <= len(fixed):
            init[arm_index] = fixed[attempt - 1]
        elif attempt > len(fixed):
            arm = np.array([n in FETCH.group("arm") for n in world.joint_names]) & free
            init[arm] = rng.uniform(lo[arm], hi[arm])
        q, _, _ = planner.pinocchio_model.compute_IK_CLIK_JL(
            planner.move_group_link_id, goal, init, lo, hi, max_iter=CLIK_ITERATIONS, dt=CLIK_STEP
        )
        position, angle = pose_error(world.end_effector_pose(q), target)
        if position > position_tolerance or angle > angle_tolerance:
            if best.reason == "unreachable":
                best.error = min(best.error, position)
            continue
        collisions = [c for c in world.collisions(q, ignore, ignore_held) if tolerate is None or not tolerate(c)]
        if not collisions:
            return IKResult(q, "ok", error=position)
        if best.reason == "unreachable" or len(collisions) < len(best.collisions):
            best = IKResult(None, "collision", collisions, position)
    return best
