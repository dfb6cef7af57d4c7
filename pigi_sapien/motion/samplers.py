"""Where things are, and samplers for base configurations near a target."""

import math
from dataclasses import dataclass

import numpy as np

from pigi_sapien.motion.collision_world import Collision, CollisionWorld
from pigi_sapien.motion.kinematics import ARM_SEEDS, IKResult
from pigi_sapien.motion.results import Failure
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.builder import BuiltScene
from pigi_sapien.world.crops import entity_points
from pigi_sapien.world.sampler import object_geometry


def object_box(built: BuiltScene, name: str) -> tuple[np.ndarray, np.ndarray]:
    """World-frame bounding box of an object's collision shapes, as it is now."""
    points = np.concatenate([entity_points(e) for e in built.segments[name]])
    return points.min(axis=0), points.max(axis=0)


def fridge_front_yaw(built: BuiltScene, fridge: str) -> float:
    """World yaw of the direction a fridge's doors face."""
    obj = built.spec.object(fridge)
    front = object_geometry(obj).front
    assert front is not None
    return obj.pose.yaw + math.atan2(front[1], front[0])


def approach_yaw(built: BuiltScene, region: str, target: np.ndarray, base_xy: np.ndarray) -> float:
    """Yaw to approach a target: into a fridge through its front, else from where the robot stands."""
    if ":" in region:
        return fridge_front_yaw(built, region.split(":")[0]) + math.pi
    d = target[:2] - base_xy
    return math.atan2(d[1], d[0])


# Metres a door's free edge must stand out of the fridge's front for the hand to get in at all: the palm's
# height (any grasp of food inside, and any placement there, puts the palm past the front).
SHUT_GAP = 2 * FETCH.gripper.palm_half[1]


def shut_in(built: BuiltScene, region: str) -> frozenset[str] | None:
    """The doors of a fridge compartment when every door in front of it is shut (its free edge less than
    SHUT_GAP out of the front): nothing goes in or out, whatever the robot does. None for a table, an
    open-fronted compartment, or one with a door open enough to reach past."""
    if ":" not in region:
        return None
    fridge, space_name = region.split(":")
    geometry = object_geometry(built.spec.object(fridge))
    space = next(s for s in geometry.spaces if s.name == space_name)
    if not space.doors:
        return None
    art = built.articulations[fridge]
    qpos, joints = art.get_qpos(), [j.name for j in art.active_joints]
    for door in (d for d in geometry.doors if d.name in space.doors):
        turned = min(abs(float(qpos[joints.index(door.joint)]) - door.closed), math.pi / 2)
        if float(np.linalg.norm(door.handle_lever())) * math.sin(turned) >= SHUT_GAP:
            return None
    return frozenset(f"{fridge}:{name}" for name in space.doors)


def shut_failure(built: BuiltScene, region: str) -> Failure | None:
    """The failure of any pick from or place into `region` when it is shut (`shut_in`), naming its doors as
    blockers; None when it is not."""
    shut = shut_in(built, region)
    if shut is None:
        return None
    reason = f"collision with {min(shut)}"
    return Failure(reason, {reason: 1}, blockers=shut)


@dataclass(frozen=True)
class BaseSample:
    x: float
    y: float
    yaw: float
    torso: float


BASE_AND_TORSO = FETCH.joints("base", "torso")
SEED_ARM = ARM_SEEDS[1]  # the arm half raised and bent, forward: IK's first start for every sampled base
SHOULDER_HEIGHT = 0.726  # shoulder_pan_link above the base at torso 0
TORSO_RANGE = (0.0, 0.386)


def sample_base(
    target: np.ndarray, yaw: float, rng: np.random.Generator, near: float = 0.55, far: float = 0.9
) -> BaseSample:
    """A base pose behind `target` along the approach yaw, facing it, with the shoulder at or above it.

    Fetch's shoulder is ~0.03 m ahead of the base centre and its arm ~1 m long; the gripper works
    best with the target 0.55-0.9 m ahead and the shoulder up to 0.25 m above it.
    """
    distance = float(rng.uniform(near, far))
    lateral = float(rng.uniform(-0.15, 0.15))
    c, s = math.cos(yaw), math.sin(yaw)
    x = target[0] - c * distance - s * lateral
    y = target[1] - s * distance + c * lateral
    heading = math.atan2(target[1] - y, target[0] - x) + float(rng.uniform(-0.25, 0.25))
    torso = float(np.clip(target[2] + rng.uniform(0.0, 0.25) - SHOULDER_HEIGHT, *TORSO_RANGE))
    return BaseSample(x, y, heading, torso)


def seed_at_base(joint_names: list[str], q: np.ndarray, base: BaseSample) -> np.ndarray:
    """The configuration `q` with the base and torso of a sample and the arm at `SEED_ARM` (mplib order).

    The arm does not come from `q`: where an earlier action left the arm then changes no sample, so a
    binder's failure depends on the scene and the draws alone (`refine.py`'s conflict sets)."""
    seed = q.copy()
    for joint, value in zip(BASE_AND_TORSO, (base.x, base.y, base.yaw, base.torso), strict=True):
        seed[joint_names.index(joint)] = value
    for joint, value in zip(FETCH.group("arm"), SEED_ARM, strict=True):
        seed[joint_names.index(joint)] = value
    return seed


BASE_DRAWS = 10  # base samples drawn for one seed before giving up on a body-free one


def free_seed(
    world: CollisionWorld,
    q: np.ndarray,
    target: np.ndarray,
    yaw: float,
    rng: np.random.Generator,
    check_body: bool = True,
    **ranges: float,
) -> np.ndarray | IKResult:
    """An IK seed: q with a sampled base and torso (`sample_base`) where the robot's body touches nothing.

    Returns the seed, or a collision result naming what the rejected bases hit. The body's check needs
    no IK, so a base inside a table costs ~0.1 ms instead of a failed IK. Without `check_body` (plain
    refinement, `Budget.prechecks` off) the first base drawn is the seed, and IK finds out."""
    hits: list[str] = []
    for _ in range(BASE_DRAWS):
        seed = seed_at_base(world.joint_names, q, sample_base(target, yaw, rng, **ranges))
        if not check_body:
            return seed
        blocked = world.body_collisions(seed)
        if not blocked:
            return seed
        hits += blocked
    return IKResult(None, "collision", [Collision("base_link", h) for h in hits])
