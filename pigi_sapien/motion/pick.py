"""Binding a pick: base configuration, grasp, IK at grasp and pre-grasp, each checked for collisions;
then the move there, the approach, the lift and the retreat with the food attached."""

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import sapien

from pigi_sapien.motion.collision_world import Collision, CollisionWorld
from pigi_sapien.motion.context import Context, Held
from pigi_sapien.motion.fingers import closing_width, finger_joint, hull_surface, open_for, with_fingers
from pigi_sapien.motion.grasps import fits, offset, side_grasps, top_grasps
from pigi_sapien.motion.kinematics import IKResult, solve_ik
from pigi_sapien.motion.paths import open_and_move, straight_path
from pigi_sapien.motion.results import Binding, Failure, Segment
from pigi_sapien.motion.samplers import approach_yaw, free_seed, shut_failure
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.builder import BuiltScene
from pigi_sapien.world.crops import entity_points

PREGRASP = 0.12  # metres back along the approach
APPROACH_CHECKS = (0.0, 0.04, 0.08)  # distances back from the grasp where the hand alone is checked (food allowed)
FLOOR_CLEARANCE = 0.005  # metres the hand should keep above the bottom of the food it holds


@dataclass
class GraspPlan:
    base_q: np.ndarray  # configuration after the move (mplib order), arm at pre-grasp, fingers open
    grasp_q: np.ndarray  # arm at the grasp, fingers open
    grasp_world: sapien.Pose
    grasp_in_object: sapien.Pose
    closed: float  # finger joint value touching the food


def _long_axis_yaw(points: np.ndarray, approach: float, max_turn: float = 1.0) -> float | None:
    """The yaw of the food's long horizontal axis (the sense nearer `approach`), if within `max_turn` of it."""
    xy = points[:, :2] - points[:, :2].mean(axis=0)
    _, _, vt = np.linalg.svd(xy, full_matrices=False)
    yaw = math.atan2(vt[0, 1], vt[0, 0])
    for candidate in (yaw, yaw + math.pi):
        turn = math.remainder(candidate - approach, 2 * math.pi)
        if abs(turn) <= max_turn:
            return approach + turn
    return None


def hand_contacts(world: CollisionWorld, grasp: sapien.Pose, opening: float) -> list[Collision]:
    """What the open hand alone hits at the grasp, along its approach and at the pre-grasp: the food
    too, since open fingers straddle it and the palm stops short of it. Checked before IK: no arm
    configuration avoids these."""
    for distance in (*APPROACH_CHECKS, PREGRASP):
        hits = world.hand_collisions(offset(grasp, distance), held=False, fingers=opening)
        if hits:
            return hits
    return []


GraspCheck = Callable[[sapien.Pose, float], bool]  # (grasp in the food's frame, finger joint holding it) -> usable
_Grasp = tuple[sapien.Pose, float, float]  # a grasp in the world, the finger joint closed on the food, and opened


def _clearing_floor(world: CollisionWorld, level: sapien.Pose, bottom: float) -> list[sapien.Pose]:
    """The level side grasp raised until the whole hand clears the food's bottom, when it does not already.

    Fetch's wrist is 10 cm across: a level grasp low on a small item puts it below the item's bottom, which
    works only where the wrist hangs over an edge (a table's). Raised, the food can be set down on, or
    taken from, any floor (a fridge's), as far as the fingers still hold it (`closing_width` decides)."""
    raised = _above_floor(world, level, bottom)
    return [raised] if raised is not level else []


def _above_floor(world: CollisionWorld, grasp: sapien.Pose, bottom: float) -> sapien.Pose:
    """The grasp raised until its whole hand clears the food's bottom (so the floor under it) by
    FLOOR_CLEARANCE, or the grasp itself where it already does; `closing_width` then decides whether the
    fingers still hold the food."""
    rise = bottom + FLOOR_CLEARANCE - world.hand_lowest(grasp)
    return sapien.Pose(np.asarray(grasp.p) + np.array([0.0, 0.0, rise]), grasp.q) if rise > 0 else grasp


def plan_grasp(
    world: CollisionWorld,
    built: BuiltScene,
    food: str,
    region: str,
    q: np.ndarray,
    rng: np.random.Generator,
    samples: int = 12,
    then: "GraspCheck | None" = None,
    prechecks: bool = True,
) -> GraspPlan | Failure:
    """Sample base configurations and grasps until grasp and pre-grasp are both reachable and free.

    Inside a fridge the robot approaches through the front. On a table it may also walk round to
    either end of the food, so that the fingers close across its narrow side.

    Inside a fridge the grasps do not depend on where the robot stands, so when the hand alone is blocked
    at every one of them the failure names its blockers (`Failure.blockers`). Without `prechecks` neither
    the hand alone nor the body at the sampled base is checked before IK: every grasp the fingers fit
    goes to IK, which finds the collisions (plain refinement).
    """
    points = np.concatenate([entity_points(e) for e in built.segments[food]])
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, extents = (lo + hi) / 2, hi - lo
    base_xy = q[[world.index(j) for j in FETCH.group("base")[:2]]]
    yaw = approach_yaw(built, region, centre, base_xy)
    approaches = [yaw]
    long_axis = _long_axis_yaw(points, 0.0, max_turn=math.pi) or 0.0
    if ":" not in region:
        approaches += [long_axis, long_axis + math.pi]
    food_pose = built.actors[food].pose
    surface = hull_surface(points)
    failures: list[IKResult] = []
    robot_independent = ":" in region  # table approaches depend on where the robot stands
    for i in range(samples):
        approach = approaches[i % len(approaches)]
        grasps = side_grasps(centre, extents, approach, rng, n=3)
        grasps += _clearing_floor(world, grasps[0], float(lo[2]))
        long_yaw = _long_axis_yaw(points, approach)
        if long_yaw is not None:
            # Approach along the food's long side so the fingers close across its narrow one.
            grasps += side_grasps(centre, extents, long_yaw, rng, n=1)
        # From above too, inside a fridge as on a table: flat food on a deep floor (a full-size fridge's,
        # 20 cm behind its front) leaves no room under the wrist for a level or pitched hand. Where the
        # compartment is too low for it the hand check below drops it, before any IK.
        grasps += [
            _above_floor(world, g, float(lo[2]))
            for g in top_grasps(centre, extents, float(hi[2]), rng, n=1, long_yaw=long_axis)
        ]
        graspable = []
        for g in grasps:
            width = closing_width(surface, g) if fits(points, g) else None
            opening = open_for(width[1]) if width is not None else None
            if width is None or opening is None:
                failures.append(IKResult(None, "too wide" if width is not None else "fingers miss the food"))
            else:
                graspable.append((width[0], width[1], opening))
        free = []
        for grasp, closed, opening in graspable:
            blocked = hand_contacts(world, grasp, opening) if prechecks else []
            if blocked:
                failures.append(IKResult(None, "collision", blocked))
            else:
                free.append((grasp, closed, opening))
        if not free:
            continue
        if ":" not in region:
            # Off a table, grasps whose hand stays above the food's bottom first: the food can then be put
            # down on any floor, however deep (a fridge's), not only near an edge the wrist hangs over, as
            # the table's where it lies. Otherwise in random order: a rebinding after a failed place (a
            # lip, a low ceiling) then tries another kind of grasp rather than the same one again. (Inside
            # a fridge the level grasp stays first: the hand check has kept the hand off the floor.)
            order = rng.permutation(len(free))
            free = [
                free[k]
                for k in sorted(
                    order, key=lambda k: world.hand_lowest(free[k][0], free[k][2]) < lo[2] + FLOOR_CLEARANCE
                )
            ]
        # Grasps the next action can use first (the place it carries the food to: `bind_place` can free the
        # hand there and reach it), the others after them; judged lazily, as the loop below reaches them
        # (the judgement solves IK).
        ordered = _usable_first(free, lambda f: then is None or then(food_pose.inv() * f[0], f[1]))
        seed = free_seed(world, q, centre, approach, rng, check_body=prechecks)
        if isinstance(seed, IKResult):
            failures.append(seed)
            continue
        robot_independent = False
        for grasp, closed, opening in ordered:
            # The fingers are open (and checked so) in every configuration up to the grasp.
            at_grasp = solve_ik(world, grasp, with_fingers(world.joint_names, seed, opening), rng, tries=4)
            if at_grasp.q is None:
                failures.append(at_grasp)
                continue
            pre = solve_ik(world, offset(grasp, PREGRASP), at_grasp.q, rng, tries=2)
            if pre.q is None:
                failures.append(pre)
                continue
            return GraspPlan(pre.q, at_grasp.q, grasp, food_pose.inv() * grasp, closed)
    return Failure.summarise(failures, blockers={food} if robot_independent else None)


def _usable_first(grasps: list[_Grasp], usable: Callable[[_Grasp], bool]) -> Iterator[_Grasp]:
    """The grasps `usable` accepts, in order, then the others, each judged only when reached.

    Judged before the grasp's own IK: inside a deep or half-open compartment most grasps then fail their IK
    and their judgement (IK at the next place) was spent for nothing, two thirds of a failing pick's time on
    two_fridge_in_real seed 16. Two other rules were measured (`scripts/bench_tamp.py --problems 20 --timeout
    300 --workers 1`, six tasks) and left out, since both draw other random numbers (other labels) and
    neither made planning faster where it counts:
    - judging only the grasps the arm reaches, by the same rule (commit 4fc87f4): seed 16 87 -> 37 s and
      two_fridge_in_real 496 -> 447 s in all, but its median 3.05 -> 3.83 s (2.5 x the generated fridges'),
      and one_fridge_table_in_real 30 -> 66 s in all (seed 8 1.8 -> 40 s); the generated tasks the same;
    - that, and sampling on for a usable grasp before falling back to an unusable one: fewer skeletons
      refined, but the generated tasks' medians up by a quarter or more (one_fridge_table_in 0.76 -> 1.17 s,
      two_fridge_in 1.51 -> 1.91 s)."""
    later = []
    for grasp in grasps:
        if usable(grasp):
            yield grasp
        else:
            later.append(grasp)
    yield from later


LIFT = 0.025  # metres the food is raised before the retreat


def _pose_list(pose: sapien.Pose) -> list[float]:
    return [float(v) for v in (*pose.p, *pose.q)]


def lifted(pose: sapien.Pose, dz: float = LIFT) -> sapien.Pose:
    return sapien.Pose(np.asarray(pose.p) + np.array([0.0, 0.0, dz]), pose.q)


def _lift_and_retreat(
    ctx: Context, grasp: sapien.Pose, grasp_q: np.ndarray, food: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Raise the held food a little (it may touch its support meanwhile), then back out along the approach."""
    up = solve_ik(ctx.world, lifted(grasp), grasp_q, ctx.rng, tries=2, ignore_held=True)
    if up.q is None:
        return None
    lift_path, _ = straight_path(ctx.world, grasp_q, up.q, ignore_held=True)
    back = solve_ik(ctx.world, offset(lifted(grasp), PREGRASP), up.q, ctx.rng, tries=2)
    if lift_path is None or back.q is None:
        return None
    retreat, _ = straight_path(ctx.world, up.q, back.q)
    return (lift_path, retreat, back.q) if retreat is not None else None


def bind_pick(
    ctx: Context, food: str, region: str, attempts: int = 3, then: "GraspCheck | None" = None
) -> Binding | Failure:
    """Move to a base configuration, reach in, grasp, lift and back out with the food; with `then`, the
    grasps it accepts (those the next action can use) are tried first."""
    shut = shut_failure(ctx.built, region) if ctx.prechecks else None
    if shut is not None:  # no grasp inside a shut compartment, whatever the robot does
        return shut
    causes: dict[str, int] = {}
    last: Failure | None = None
    for _ in range(attempts):
        ctx.samples += 1
        plan = plan_grasp(ctx.world, ctx.built, food, region, ctx.q, ctx.rng, then=then, prechecks=ctx.prechecks)
        if isinstance(plan, Failure):
            if plan.blockers is not None:
                return plan  # more samples come from the same blocked set
            last = plan
            continue
        opening = finger_joint(ctx.world.joint_names, plan.base_q)
        # What happens where the robot stands first, the move there last: the local checks are straight
        # lines, the move a whole-body search, and it is only worth planning for a grasp that works.
        approach, hits = straight_path(ctx.world, plan.base_q, plan.grasp_q)
        if approach is None:
            causes[f"collision with {hits[0].obstacle}"] = causes.get(f"collision with {hits[0].obstacle}", 0) + 1
            continue
        # Close until the pads touch the food (they stop at its hull: contact with it is expected).
        holding_q = with_fingers(ctx.world.joint_names, plan.grasp_q, plan.closed)
        close, hits = straight_path(ctx.world, plan.grasp_q, holding_q, ignore=(food,))
        if close is None:
            causes[f"collision with {hits[0].obstacle}"] = causes.get(f"collision with {hits[0].obstacle}", 0) + 1
            continue
        ctx.world.attach(food, plan.grasp_in_object)
        out = _lift_and_retreat(ctx, plan.grasp_world, holding_q, food)
        ctx.world.detach()
        if out is None:
            causes["no lift or retreat"] = causes.get("no lift or retreat", 0) + 1
            continue
        # Open the hand where the robot stands, then move with it open (the move keeps the fingers as they are).
        moved = open_and_move(ctx.world, ctx.q, opening, plan.base_q, ctx.rng)
        if moved is None:
            causes["no motion plan"] = causes.get("no motion plan", 0) + 1
            continue
        unfold, move = moved
        free = ctx.snapshot()
        ctx.world.attach(food, plan.grasp_in_object)
        lift_path, retreat, back_q = out
        ctx.held = Held(food, plan.grasp_in_object)
        body = ctx.built.actors[food].find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
        body.set_kinematic(True)  # carried: it follows the gripper, not gravity
        ctx.q = back_q
        ctx.set_robot(back_q)
        holding = ctx.snapshot()
        return Binding(
            {"q": [float(v) for v in plan.base_q], "g": _pose_list(plan.grasp_in_object)},
            [
                Segment("open", unfold, state=free),
                Segment("move", move, state=free),
                Segment("approach", approach, state=free),
                Segment("close", close),
                Segment("lift", lift_path, held=food, state=holding, ignore_held=True),
                Segment("retreat", retreat, held=food, state=holding),
            ],
            changed=frozenset({food}),
        )
    if causes:
        return Failure(max(causes, key=lambda k: causes[k]), causes)
    return last or Failure("no samples")
