"""Binding a place: a pose on a table top or inside a fridge space, IK there with the food held, the
approach from above-and-behind, release, retreat, and a physics check that the food settles."""

import math

import numpy as np
import sapien

from pigi_sapien.assets.geometry import PLACE_MARGIN
from pigi_sapien.motion import fingers
from pigi_sapien.motion.collision_world import Collision
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.fingers import finger_joint, with_fingers
from pigi_sapien.motion.grasps import offset
from pigi_sapien.motion.kinematics import IKResult, solve_ik
from pigi_sapien.motion.paths import plan_path, straight_path
from pigi_sapien.motion.pick import APPROACH_CHECKS, LIFT, PREGRASP, GraspCheck, lifted
from pigi_sapien.motion.results import Binding, Failure, Segment
from pigi_sapien.motion.samplers import approach_yaw, free_seed, object_box, shut_failure
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.builder import TIMESTEP
from pigi_sapien.world.sampler import object_geometry

SETTLE_SECONDS = 0.5
SETTLE_DRIFT = 0.015  # metres
CLEARANCE = 0.004  # metres between the food's bottom and the surface when released
ARM = FETCH.joints("torso", "arm")


def release_opening(holding: float) -> float:
    """Letting go: the pads back off by CLEARANCE each side (as far as the hand opens)."""
    return min(FETCH.gripper.opening, holding + fingers.CLEARANCE)


def region_surface(ctx: Context, region: str) -> tuple[np.ndarray, np.ndarray, float, sapien.Pose]:
    """(lo, hi, z, frame): a support rectangle in the frame of its object (table or fridge), and that frame."""
    owner = region.split(":")[0]
    obj = ctx.built.spec.object(owner)
    geometry = object_geometry(obj)
    if ":" in region:
        space = region.split(":")[1]
        surface = next(s for s in geometry.surfaces if s.space == space)
    else:
        surface = geometry.surfaces[0]
    frame = sapien.Pose(list(obj.pose.p), list(obj.pose.q))
    return np.array(surface.lo), np.array(surface.hi), surface.z, frame


def _yaw_of(pose: sapien.Pose) -> float:
    x = pose.to_transformation_matrix()[:3, 0]
    return math.atan2(x[1], x[0])


def _rotz(yaw: float) -> sapien.Pose:
    return sapien.Pose([0, 0, 0], [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def sample_placement(
    ctx: Context, food: str, region: str, grasp_in_object: sapien.Pose | None = None
) -> sapien.Pose | None:
    """A food pose resting on the region's surface, oriented so the grasp (the held one by default)
    approaches sensibly."""
    if grasp_in_object is None:
        assert ctx.held is not None
        grasp_in_object = ctx.held.grasp_in_object
    lo, hi, z, frame = region_surface(ctx, region)
    food_pose = ctx.built.actors[food].pose
    blo, bhi = object_box(ctx.built, food)
    radius = float(np.hypot(*(bhi - blo)[:2])) / 2
    a, b = lo + radius + PLACE_MARGIN, hi - radius - PLACE_MARGIN
    if np.any(a >= b):
        return None
    if ":" in region:
        owner, name = region.split(":")
        space = next(s for s in object_geometry(ctx.built.spec.object(owner)).spaces if s.name == name)
        if not space.holds(bhi - blo):  # food goes in no higher than the space allows
            return None
    local = ctx.rng.uniform(a, b)
    world = frame * sapien.Pose([local[0], local[1], z])
    base_xy = ctx.q[[ctx.world.index(j) for j in FETCH.group("base")[:2]]]
    want = approach_yaw(ctx.built, region, np.asarray(world.p), base_xy) + float(ctx.rng.uniform(-0.3, 0.3))
    gripper_now = food_pose * grasp_in_object
    turn = _rotz(want - _yaw_of(gripper_now))
    rotated = turn * sapien.Pose([0, 0, 0], food_pose.q)
    bottom = float(food_pose.p[2] - blo[2])  # the lowest point's depth below the origin: yaw-invariant
    return sapien.Pose([world.p[0], world.p[1], world.p[2] + bottom + CLEARANCE], rotated.q)


def _settles(ctx: Context, food: str, pose: sapien.Pose, away_q: np.ndarray) -> bool:
    """Release the food at `pose` with the gripper withdrawn, simulate, and see that it stays."""
    ctx.set_robot(away_q)
    actor = ctx.built.actors[food]
    body = actor.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
    body.set_kinematic(False)
    ctx.set_actor_pose(food, pose)
    for _ in range(int(SETTLE_SECONDS / TIMESTEP)):
        ctx.built.scene.step()
    return float(np.linalg.norm(np.asarray(actor.pose.p) - np.asarray(pose.p))) < SETTLE_DRIFT


def _reach(ctx: Context, region: str, gripper: sapien.Pose, failures: list[IKResult]) -> np.ndarray | None:
    """IK for the gripper at a placement from a few sampled base configurations."""
    base_xy = ctx.q[[ctx.world.index(j) for j in FETCH.group("base")[:2]]]
    yaw = approach_yaw(ctx.built, region, np.asarray(gripper.p), base_xy)
    for _ in range(3):
        seed = free_seed(ctx.world, ctx.q, np.asarray(gripper.p), yaw, ctx.rng, check_body=ctx.prechecks)
        if isinstance(seed, IKResult):
            failures.append(seed)
            continue
        at = solve_ik(ctx.world, gripper, seed, ctx.rng, free_joints=ARM, tries=3)
        if at.q is not None:
            return at.q
        failures.append(at)
    return None


def _arm_ik(
    ctx: Context, target: sapien.Pose, seed: np.ndarray, failures: list[IKResult], **kw: object
) -> np.ndarray | None:
    result = solve_ik(ctx.world, target, seed, ctx.rng, free_joints=ARM, tries=2, **kw)  # type: ignore[arg-type]
    if result.q is None:
        failures.append(result)
    return result.q


# Heights (metres) the held food comes in at over its placement, lowest first: higher ones carry it over a
# lip at a compartment's front (MiniFridge/11231's is 55 mm tall) and let it down inside. The hand goes
# back out the same way, open.
LIFTS = (LIFT, 0.06, 0.1)


def _way_in(gripper: sapien.Pose, lift: float) -> list[sapien.Pose]:
    """Gripper poses from the placement up to `lift` (every LIFT) and back out to the pre-placement pose."""
    rise = [lifted(gripper, h) for h in (*np.arange(LIFT, lift - 1e-6, LIFT), lift)]
    return [gripper, *rise, *(offset(rise[-1], d) for d in (*APPROACH_CHECKS[1:], PREGRASP))]


def hand_contacts(
    ctx: Context, gripper: sapien.Pose, holding: float, release: float, lift: float = LIFT
) -> list[Collision]:
    """What the hand alone hits: closed on the food (`holding`), coming in from behind, `lift` above the
    release pose, and down to it; then opened (`release`) there and going out the same way, without the
    food. Checked before IK: no arm configuration avoids these. (The released food itself is checked
    against the open hand once it is an obstacle again, on the real retreat.)"""
    way = _way_in(gripper, lift)
    for pose in way:
        hits = ctx.world.hand_collisions(pose, fingers=holding)
        if hits:
            return hits
    for pose in way:
        hits = ctx.world.hand_collisions(pose, held=False, fingers=release)
        if hits:
            return hits
    return []


PLACEMENT_DRAWS = 10  # placements drawn per sample until the hand alone is free there
LOOKAHEAD_DRAWS = 4  # placements drawn to see whether a grasp can put the food down in a region at all
LOOKAHEAD_REACHES = 2  # of those the hand is free at, how many the arm is asked to reach (IK) at most


def placeable(ctx: Context, food: str, region: str) -> GraspCheck:
    """For a pick whose food goes to `region` next: whether a grasp (in the food's frame, and the finger
    joint holding it) frees the hand alone at some of a few sampled placements there, and the arm then
    reaches one of them from a sampled base. A grasp that does not is no use to that place (a low
    compartment wants a level hand, a lip in front a pitched one; a small real compartment's opening
    leaves no room for the wrist behind a level hand, which only IK finds)."""

    def check(grasp_in_object: sapien.Pose, holding: float) -> bool:
        unreached = 0  # placements the hand was free at and IK did not reach
        for _ in range(LOOKAHEAD_DRAWS):
            placement = sample_placement(ctx, food, region, grasp_in_object)
            if placement is None:
                return False
            gripper = placement * grasp_in_object
            if any(not hand_contacts(ctx, gripper, holding, release_opening(holding), lift) for lift in LIFTS):
                if _reach(ctx, region, gripper, []) is not None:
                    return True
                unreached += 1
                if unreached == LOOKAHEAD_REACHES:
                    return False
        return False

    return check


def _free_placement(
    ctx: Context,
    food: str,
    region: str,
    fixed: sapien.Pose | None,
    failures: list[IKResult],
    causes: dict[str, int],
) -> tuple[sapien.Pose, sapien.Pose, float] | None:
    """A placement, the gripper pose there and the lift it comes in at, with the hand check passed (draws
    are cheap: no IK). Without `ctx.prechecks` the first placement drawn, at a lift drawn from LIFTS: the
    straight paths in and out find the collisions (plain refinement)."""
    assert ctx.held is not None
    for _ in range(1 if fixed is not None else PLACEMENT_DRAWS):
        placement = fixed if fixed is not None else sample_placement(ctx, food, region)
        if placement is None:
            causes["no room"] = causes.get("no room", 0) + 1
            continue
        gripper = placement * ctx.held.grasp_in_object
        if not ctx.prechecks:
            return placement, gripper, LIFTS[int(ctx.rng.integers(len(LIFTS)))]
        holding = finger_joint(ctx.world.joint_names, ctx.q)
        blocked: list[Collision] = []
        for lift in LIFTS:
            blocked = hand_contacts(ctx, gripper, holding, release_opening(holding), lift)
            if not blocked:
                return placement, gripper, lift
        failures.append(IKResult(None, "collision", blocked))
    return None


def bind_place(
    ctx: Context, food: str, region: str, fixed: sapien.Pose | None = None, samples: int = 8
) -> Binding | Failure:
    """Put the held food down in `region` (at `fixed` when placing back at a known pose).

    Inside a fridge placements do not depend on where the robot stands, so when every sample fails for
    lack of room or on the hand alone the failure names its blockers (`Failure.blockers`), with the food:
    its grasp came from the pick."""
    assert ctx.held is not None and ctx.held.food == food
    shut = shut_failure(ctx.built, region) if ctx.prechecks else None
    if shut is not None:  # nothing goes into a shut compartment, however the food is held
        return shut
    grasp_in_object = ctx.held.grasp_in_object
    failures: list[IKResult] = []
    causes: dict[str, int] = {}
    robot_independent = ":" in region  # on a table the placement's yaw follows where the robot stands
    for _ in range(samples if fixed is None else max(2, samples // 2)):
        ctx.samples += 1
        drawn = _free_placement(ctx, food, region, fixed, failures, causes)
        if drawn is None:
            continue
        placement, gripper, lift = drawn
        robot_independent = False
        at_q = _reach(ctx, region, gripper, failures)
        if at_q is None:
            continue
        above_q = _arm_ik(ctx, lifted(gripper, lift), at_q, failures)
        before_q = (
            _arm_ik(ctx, offset(lifted(gripper, lift), PREGRASP), above_q, failures) if above_q is not None else None
        )
        if above_q is None or before_q is None:
            continue
        # What happens at the placement first, the move there last (a whole-body search, only worth
        # planning for a placement the hand can come in to, let go at and leave).
        approach = straight_path(ctx.world, before_q, above_q)[0]
        lower = straight_path(ctx.world, above_q, at_q)[0] if approach is not None else None
        if approach is None or lower is None:
            causes["no motion plan"] = causes.get("no motion plan", 0) + 1
            continue
        ctx.world.detach()  # the food is an obstacle again: the opening and the retreat must clear it
        opening = release_opening(finger_joint(ctx.world.joint_names, at_q))
        # Out the way it came in, the hand open: up, then back (the arm as on the way in).
        open_q, risen_q, away_q = (with_fingers(ctx.world.joint_names, q, opening) for q in (at_q, above_q, before_q))
        release = straight_path(ctx.world, at_q, open_q)[0]
        rise = straight_path(ctx.world, open_q, risen_q)[0] if release is not None else None
        retreat = straight_path(ctx.world, risen_q, away_q)[0] if rise is not None else None
        ctx.world.attach(food, grasp_in_object)
        if release is None or rise is None or retreat is None:
            causes["no retreat"] = causes.get("no retreat", 0) + 1
            continue
        move = plan_path(ctx.world, ctx.q, before_q, ctx.rng)
        if move is None:
            ctx.world.log.failed_moves += 1  # from where the pick left the robot (refine.py's conflict sets)
            causes["no motion plan"] = causes.get("no motion plan", 0) + 1
            continue
        carrying = ctx.snapshot()
        ctx.world.detach()
        settled = _settles(ctx, food, placement, away_q)
        # Let go, the food drops its few millimetres and settles long before the hand is back out: the
        # rise and the retreat must clear it where it came to rest (a round food rolls a few millimetres,
        # into the path of the open fingers going back).
        ctx.world.sync([food])
        if settled and (
            straight_path(ctx.world, open_q, risen_q)[0] is None or straight_path(ctx.world, risen_q, away_q)[0] is None
        ):
            settled, why = False, "retreat hits the settled food"
        else:
            why = "unstable placement"
        if not settled:
            ctx.set_robot(ctx.q)
            body = ctx.built.actors[food].find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
            body.set_kinematic(True)
            ctx.set_actor_pose(food, placement)
            ctx.world.attach(food, grasp_in_object)
            causes[why] = causes.get(why, 0) + 1
            continue
        ctx.held = None
        ctx.q = away_q
        released = ctx.snapshot()
        pose = ctx.built.actors[food].pose
        return Binding(
            {"q": [float(v) for v in before_q], "p": [float(v) for v in (*pose.p, *pose.q)]},
            [
                Segment("move", move, held=food, state=carrying),
                Segment("approach", approach, held=food, state=carrying),
                Segment("lower", lower, held=food, state=carrying),
                Segment("release", release),
                Segment("rise", rise, state=released),
                Segment("retreat", retreat, state=released),
            ],
            changed=frozenset({food}),
        )
    if robot_independent and not failures and set(causes) == {"no room"}:
        # The food is too wide or too tall for the space whatever its grasp: no earlier action can help.
        return Failure("no room", causes, blockers=frozenset())
    return Failure.summarise(failures, causes, blockers={food} if robot_independent else None)
