"""Binding a pick: base configuration, grasp, IK at grasp and pre-grasp, each checked for collisions."""

from dataclasses import dataclass

import numpy as np
import sapien

from pigi_sapien.motion.collision_world import CollisionWorld
from pigi_sapien.motion.grasps import offset, side_grasps, top_grasps
from pigi_sapien.motion.kinematics import IKResult, solve_ik
from pigi_sapien.motion.samplers import approach_yaw, object_box, sample_base
from pigi_sapien.robot.fetch import BASE_JOINTS
from pigi_sapien.world.builder import BuiltScene

PREGRASP = 0.12  # metres back along the approach


@dataclass
class GraspPlan:
    base_q: np.ndarray  # configuration after the move (mplib order), arm at pre-grasp
    grasp_q: np.ndarray  # arm at the grasp
    grasp_world: sapien.Pose
    grasp_in_object: sapien.Pose


@dataclass
class Failure:
    reason: str  # "no IK", "collision with <object>", "no motion plan", "unstable placement", "budget"
    counts: dict[str, int]  # how often each obstacle (or "no IK") stopped a sample

    @staticmethod
    def summarise(results: list[IKResult]) -> "Failure":
        """The most common cause: the obstacle hit by most samples, else unreachability."""
        counts: dict[str, int] = {}
        for r in results:
            for key in sorted({c.obstacle for c in r.collisions}) if r.reason == "collision" else ["no IK"]:
                counts[key] = counts.get(key, 0) + 1
        collided = {k: v for k, v in counts.items() if k != "no IK"}
        if collided:
            return Failure(f"collision with {max(collided, key=lambda k: collided[k])}", counts)
        return Failure("no IK" if counts else "no samples", counts)


def plan_grasp(
    world: CollisionWorld,
    built: BuiltScene,
    food: str,
    region: str,
    q: np.ndarray,
    rng: np.random.Generator,
    samples: int = 12,
) -> GraspPlan | Failure:
    """Sample base configurations and grasps until grasp and pre-grasp are both reachable and free."""
    lo, hi = object_box(built, food)
    centre, extents = (lo + hi) / 2, hi - lo
    base_xy = q[[world.index("root_x_axis_joint"), world.index("root_y_axis_joint")]]
    yaw = approach_yaw(built, region, centre, base_xy)
    food_pose = built.actors[food].pose
    failures: list[IKResult] = []
    for _ in range(samples):
        base = sample_base(centre, yaw, rng)
        seed = q.copy()
        for joint, value in zip(
            (*BASE_JOINTS, "torso_lift_joint"), (base.x, base.y, base.yaw, base.torso), strict=True
        ):
            seed[world.index(joint)] = value
        if world.collisions(seed):
            continue  # the base itself stands in something
        grasps = side_grasps(centre, extents, yaw, rng, n=2)
        if ":" not in region:
            grasps += top_grasps(centre, extents, float(hi[2]), rng, n=1)
        for grasp in grasps:
            at_grasp = solve_ik(world, grasp, seed, rng, tries=4, ignore=(food,))
            if not at_grasp.ok:
                failures.append(at_grasp)
                continue
            assert at_grasp.q is not None
            pre = solve_ik(world, offset(grasp, PREGRASP), at_grasp.q, rng, tries=2)
            if not pre.ok:
                failures.append(pre)
                continue
            assert pre.q is not None
            return GraspPlan(pre.q, at_grasp.q, grasp, food_pose.inv() * grasp)
    return Failure.summarise(failures)
