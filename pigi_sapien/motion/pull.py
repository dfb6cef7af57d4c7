"""Binding pull_open: grasp a door's handle and follow its arc to a new angle, base fixed
(`motion/door_arc.py`); then, where the door would stand in the robot's way, push it further
(`motion/push.py`). The gripper may touch the door it holds; every other contact counts.
"""

import math

import numpy as np

from pigi_sapien.motion.collision_world import Collision
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.door_arc import (
    ARC_STEP,
    ARM,
    HANDLE_ANGLE_TOLERANCE,
    HANDLE_TOLERANCE,
    DoorFrame,
    follow_arc,
    handle_grasp,
    holding,
    on_handle,
    set_door,
)
from pigi_sapien.motion.fingers import with_fingers
from pigi_sapien.motion.grasps import offset
from pigi_sapien.motion.kinematics import IKResult, solve_ik
from pigi_sapien.motion.paths import open_and_move, open_hand, straight_path
from pigi_sapien.motion.push import PREGRASP, PUSH_TO, RELEASE, Push, calls_for_push, push_further, push_on
from pigi_sapien.motion.results import Binding, Failure, Segment
from pigi_sapien.motion.samplers import free_seed
from pigi_sapien.world.builder import TIMESTEP

HOLD_TOLERANCE = 0.03  # radians a released door may drift
MAX_SWING = 1.6  # radians one pull turns a door, base fixed
OPENING = (0.7, 1.0)  # fraction of the available swing a pull opens: wide, a half-open door still blocks the arm
# Radians from shut past which a door is not opened further: a pull and a push leave doors at most about
# there (push.PUSH_TO). Pulling one already open wider means standing behind its leaf, whose handle now
# faces the back of the fridge: searched for in vain (a 37 s false positive on two_fridge_in_real seed 8).
WIDE_OPEN = PUSH_TO[0]


def _sweep_blockers(ctx: Context, door: DoorFrame, start: float, goal: float) -> list[str]:
    """Scene objects the door alone would hit swinging from `start` to `goal` (left at `start`)."""
    try:
        for angle in np.linspace(start, goal, max(2, math.ceil(abs(goal - start) / ARC_STEP) + 1))[1:]:
            set_door(ctx, door, float(angle))
            blocked = ctx.world.object_collisions(door.name)
            if blocked:
                return blocked
        return []
    finally:
        set_door(ctx, door, start)


def _stays_open(ctx: Context, door: DoorFrame, angle: float, q: np.ndarray) -> bool:
    """Whether the door, released at `angle` with the robot at q, stays there (HOLD_TOLERANCE) for 0.25 s."""
    set_door(ctx, door, angle)
    ctx.set_robot(q)
    for _ in range(int(0.25 / TIMESTEP)):
        ctx.built.scene.step()
    return abs(float(ctx.built.articulations[door.fridge].get_qpos()[door.index]) - angle) <= HOLD_TOLERANCE


def _push_on(ctx: Context, door: DoorFrame, start: float, fingers: float) -> Binding | None:
    """A door already open so far that it stands in the robot's way, pushed on from its inner face
    without a pull first (pulled from there, a wide door's leaf meets the arm reaching round to its
    handle); None where that fails. The hand opens to finger joint `fingers` where the robot stands."""
    before = ctx.snapshot()
    unfold = open_hand(ctx.world, ctx.q, fingers)
    pushed: Push | IKResult | None = None
    if unfold is not None:
        ctx.q = unfold[-1]
        pushed = push_on(ctx, door, start, fingers)  # bind_pull has found it called for
    if unfold is not None and isinstance(pushed, Push) and _stays_open(ctx, door, pushed.angle, pushed.q):
        ctx.q = pushed.q
        return Binding(
            {"q": [float(v) for v in pushed.segments[0].path[-1]], "a": [pushed.angle]},
            [Segment("open", unfold, state=before), *pushed.segments],
            changed=frozenset({door.name}),
        )
    ctx.restore(before)
    ctx.world.log.failed_moves += 1  # it starts where the robot stood: the past counts (refine.py)
    return None


def bind_pull(ctx: Context, fridge: str, door_name: str, samples: int = 10) -> Binding | Failure:
    """Open a door by its handle, or push it on where it already stands in the robot's way. What the
    door's own swing hits, or a door already open to its limit, fails at once with `Failure.blockers`
    set: no robot configuration changes that."""
    door = DoorFrame(ctx, fridge, door_name)
    art = ctx.built.articulations[fridge]
    start = float(art.get_qpos()[door.index])
    limit = door.door.open_limit
    if abs(limit - start) < 0.1:
        return Failure("door cannot open further", blockers=frozenset({door.name}))
    if abs(start - door.door.closed) >= WIDE_OPEN:
        return Failure("door already open wider than a pull leaves it", blockers=frozenset({door.name}))
    swing = math.copysign(min(abs(limit - start), MAX_SWING), limit - start)
    blocked = _sweep_blockers(ctx, door, start, start + OPENING[0] * swing)
    if blocked:
        swept = IKResult(None, "collision", [Collision(door.name, b) for b in blocked])
        return Failure.summarise([swept], blockers={door.name})
    set_door(ctx, door, start)
    fitted = handle_grasp(ctx, door, start)
    if isinstance(fitted, str):
        return Failure(fitted, blockers=frozenset({door.name}))  # the handle's shape: no robot pose helps
    if calls_for_push(ctx, door, start):
        ctx.samples += 1
        pushed_on = _push_on(ctx, door, start, fitted.opening)
        if pushed_on is not None:
            return pushed_on
    names = ctx.world.joint_names
    failures: list[IKResult] = []
    causes: dict[str, int] = {}
    for _ in range(samples):
        ctx.samples += 1
        goal = start + float(ctx.rng.uniform(*OPENING)) * swing
        middle = door.handle((start + goal) / 2)
        # The robot faces the door as it stands somewhere in the first half of the swing: facing it as it
        # starts, the arm ends up in the sweep of a wide door (a full-size fridge's, 0.7 m) and the leaf
        # meets the elbow; facing it further round keeps the arm on the side the door turns away from.
        n = door.normal(start + float(ctx.rng.uniform(0.0, 0.5)) * (goal - start))
        seed = free_seed(
            ctx.world, ctx.q, middle, math.atan2(-n[1], -n[0]), ctx.rng, near=0.5, far=0.85, check_body=ctx.prechecks
        )
        if isinstance(seed, IKResult):
            failures.append(seed)
            continue
        set_door(ctx, door, start)
        # Up to the handle the hand is open around it and touches nothing, the door included.
        at = solve_ik(
            ctx.world,
            fitted.grasp,
            with_fingers(names, seed, fitted.opening),
            ctx.rng,
            free_joints=ARM,
            tries=4,
            position_tolerance=HANDLE_TOLERANCE,
            angle_tolerance=HANDLE_ANGLE_TOLERANCE,
        )
        if at.q is None:
            failures.append(at)
            continue
        pre = solve_ik(ctx.world, offset(fitted.grasp, PREGRASP), at.q, ctx.rng, free_joints=ARM, tries=2)
        if pre.q is None:
            failures.append(pre)
            continue
        gripping = with_fingers(names, at.q, fitted.closed)
        close = straight_path(ctx.world, at.q, gripping, tolerate=holding(door))[0]
        followed = follow_arc(ctx, door, fitted.grasp, gripping, start, goal) if close is not None else None
        if not isinstance(followed, tuple):
            set_door(ctx, door, start)
            if followed is not None:
                failures.append(followed)
            causes["no motion plan"] = causes.get("no motion plan", 0) + (close is None)
            continue
        arc, angles = followed
        opened = with_fingers(names, arc[-1], fitted.opening)
        release = straight_path(ctx.world, arc[-1], opened, tolerate=holding(door))[0]
        away = solve_ik(
            ctx.world,
            offset(door.carry(fitted.grasp, start, goal), RELEASE),
            opened,
            ctx.rng,
            free_joints=ARM,
            tries=3,
            angle_tolerance=HANDLE_ANGLE_TOLERANCE,
        )
        retreat = straight_path(ctx.world, opened, away.q)[0] if away.q is not None and release is not None else None
        set_door(ctx, door, start)
        closed_door = ctx.snapshot()
        approach = straight_path(ctx.world, pre.q, at.q)[0]
        if close is None or release is None or away.q is None or retreat is None or approach is None:
            causes["no motion plan"] = causes.get("no motion plan", 0) + 1
            continue
        moved = open_and_move(ctx.world, ctx.q, fitted.opening, pre.q, ctx.rng)
        if moved is None:
            causes["no motion plan"] = causes.get("no motion plan", 0) + 1
            continue
        unfold, move = moved
        if not _stays_open(ctx, door, goal, away.q):
            set_door(ctx, door, start)
            causes["door does not stay open"] = causes.get("door does not stay open", 0) + 1
            continue
        ctx.q = away.q
        opened_door = ctx.snapshot()
        pushed = push_further(ctx, door, goal, fitted.opening)
        if isinstance(pushed, Push) and _stays_open(ctx, door, pushed.angle, pushed.q):
            ctx.q = pushed.q
        else:
            if pushed is not None:
                ctx.restore(opened_door)  # no push found: the door stays where the pull left it
            pushed = None
        return Binding(
            {"q": [float(v) for v in pre.q], "a": [pushed.angle if pushed is not None else goal]},
            [
                Segment("open", unfold, state=closed_door),
                Segment("move", move, state=closed_door),
                Segment("approach", approach, state=closed_door),
                Segment("close", close),
                Segment(
                    "pull",
                    arc,
                    door=(fridge, door.door.joint, start, goal),
                    door_angles=angles,  # the angle each arc IK solved at
                    state=closed_door,
                    tolerate=door.name,
                    keep=on_handle(ctx, door, fitted.grasp, start),
                ),
                Segment("release", release),
                Segment("retreat", retreat, state=opened_door),
                *(pushed.segments if pushed is not None else []),
            ],
            changed=frozenset({door.name}),
        )
    set_door(ctx, door, start)
    return Failure.summarise(failures, causes)
