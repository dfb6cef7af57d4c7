"""Pushing a released door further open, base fixed, after `pull.bind_pull` has swung it.

One pull turns a door at most `pull.MAX_SWING` (about square to the fridge's front): past that the arm
cannot follow the handle round the hinge without moving the base. A wide door of a fridge standing on
the floor (a full-size one's, 0.7 m) then fences off the floor in front of its compartments: every base
near the way in touches it, and picks and places there fail. Such a door, if it may swing further, is
pushed on: the open hand presses the leaf's inner face near its free edge with its fingertips and follows
the arc, as a person elbows a door wide open.
"""

import math
from dataclasses import dataclass

import numpy as np
import sapien
from scipy.spatial import ConvexHull

from pigi_sapien.motion.context import Context
from pigi_sapien.motion.door_arc import DoorFrame, follow_arc, handle_ik, holding, on_handle, set_door
from pigi_sapien.motion.fingers import with_fingers
from pigi_sapien.motion.grasps import frame, offset
from pigi_sapien.motion.kinematics import IKResult
from pigi_sapien.motion.paths import plan_path, straight_path
from pigi_sapien.motion.results import Segment
from pigi_sapien.motion.samplers import BaseSample, free_seed, fridge_front_yaw, seed_at_base
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.crops import shape_points, visual_triangles
from pigi_sapien.world.sampler import object_geometry

PREGRASP = 0.1  # metres the hand stands off a handle or a leaf before it reaches in
RELEASE = 0.06  # metres the hand backs off a door it has pulled or pushed
PUSH_TO = (2.1, 2.5)  # radians from shut a push leaves a door at (or short of its limit)
LIMIT_MARGIN = 0.1  # radians a push stays short of the door's limit
PUSH_BASES = 6  # bases tried to push a door from
MIN_PUSH = 0.3  # radians: a shorter push is not worth its motions
PRESS_AT = (0.7, 0.92)  # where the fingertips press the leaf: share of its width out from the hinge
FINGER_WIDTH = 0.015  # metres a finger spans beyond its inner face, along the closing direction
TOUCH = 0.01  # metres of the approach, at its end, on which the fingertips may touch the leaf
TOUCH_TURN = 0.1  # radians any joint may turn on those last TOUCH metres
# Where the robot stands to reach into a compartment (`samplers.sample_base`: 0.55-0.9 m behind the target,
# up to 0.15 m aside): the bases checked against an open door. A door that touches the wheeled base at any of
# them fences off the floor the base sampler draws from; only a door swinging at floor level can (a fridge's
# on a table swings above the table's top).
STANDING = tuple((d, a) for d in (0.55, 0.725, 0.9) for a in (-0.15, 0.0, 0.15))


def blocked_share(ctx: Context, door: DoorFrame, angle: float) -> float:
    """The share of the bases in front of the fridge's compartments (STANDING, facing each compartment's
    centre) where the robot's wheeled base touches the door at `angle`. The door is left at `angle`."""
    geometry = object_geometry(ctx.built.spec.object(door.fridge))
    yaw = fridge_front_yaw(ctx.built, door.fridge) + math.pi  # the direction the robot reaches in
    c, s = math.cos(yaw), math.sin(yaw)
    set_door(ctx, door, angle)
    touched = 0
    for space in geometry.spaces:
        centre = door.root[:3, :3] @ np.array(space.box.center) + door.root[:3, 3]
        for distance, lateral in STANDING:
            base = BaseSample(centre[0] - c * distance - s * lateral, centre[1] - s * distance + c * lateral, yaw, 0.0)
            seed = seed_at_base(ctx.world.joint_names, ctx.q, base)
            touched += door.name in ctx.world.body_collisions(seed, base_only=True)
    return touched / max(1, len(geometry.spaces) * len(STANDING))


def _in_the_way(ctx: Context, door: DoorFrame, angle: float) -> bool:
    """Whether the door at `angle` touches the wheeled base anywhere in front of its fridge (STANDING). The
    fridge's joints end exactly as they were, velocities and drive targets included."""
    art = ctx.built.articulations[door.fridge]
    qpos, qvel = art.get_qpos(), art.get_qvel()
    targets = [joint.get_drive_target() for joint in art.active_joints]
    try:
        return blocked_share(ctx, door, angle) > 0.0
    finally:
        art.set_qpos(qpos)
        art.set_qvel(qvel)
        for joint, target in zip(art.active_joints, targets, strict=True):
            joint.set_drive_target(target)
        ctx.world.sync_object(door.fridge)


def _surface_entry(triangles: np.ndarray, origin: np.ndarray, direction: np.ndarray) -> float | None:
    """How far along `direction` from `origin` the line first meets one of the triangles (n, 3, 3), or None
    (Moller-Trumbore, every triangle at once)."""
    if not len(triangles):
        return None
    a = triangles[:, 0]
    e1, e2 = triangles[:, 1] - a, triangles[:, 2] - a
    p = np.cross(direction, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = origin - a
    u = np.einsum("ij,ij->i", s, p) * inv
    q = np.cross(s, e1)
    v = (q @ direction) * inv
    t = np.einsum("ij,ij->i", e2, q) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0)
    return float(t[hit].min()) if hit.any() else None


def _entries(pieces: list[np.ndarray], origins: np.ndarray, direction: np.ndarray) -> list[float | None]:
    """For each origin (rows), how far along `direction` the line from it first enters one of the convex
    pieces (vertex arrays), or None where it misses them all: each piece is the intersection of its hull's
    half-spaces, computed once for all the lines."""
    first = np.full(len(origins), np.inf)
    for piece in pieces:
        hull = ConvexHull(piece, qhull_options="QJ")
        normals, offsets = hull.equations[:, :3], hull.equations[:, 3]
        rate = normals @ direction
        # (lines, faces); inside: level + t * rate <= 0. A product per line, as for one line, to the last bit.
        level = np.stack([normals @ origin + offsets for origin in origins])
        parallel = np.abs(rate) < 1e-12
        misses = np.any(level[:, parallel] > 0, axis=1)
        moving = ~parallel
        bounds = -level[:, moving] / rate[moving]
        entering, leaving = rate[moving] < 0, rate[moving] > 0
        enter = np.max(np.where(entering, bounds, -np.inf), axis=1, initial=-np.inf)
        leave = np.min(np.where(leaving, bounds, np.inf), axis=1, initial=np.inf)
        hit = ~misses & (enter <= leave)
        first = np.where(hit & (enter < first), enter, first)
    return [None if t == np.inf else float(t) for t in first]  # inf: no piece met


def press_pose(ctx: Context, door: DoorFrame, angle: float, share: float, fingers: float) -> sapien.Pose | None:
    """The open hand (finger joints at `fingers`) with its fingertips on the leaf's inner face,
    `share` of the leaf's width out from the hinge at the handle's height, pointing through the leaf (the
    way its inner face moves as it opens); door at `angle`. Where the face is uneven (door bins) the
    fingertips stop at the first thing in their way; None where there is no leaf there (a cut-out)."""
    hinge, axis = np.array(door.door.hinge_point), np.array(door.door.hinge_axis)
    n = door.front
    out = np.array(door.door.handle) - hinge
    height = float(out @ axis)
    across = door.door.handle_lever() - float(out @ n) * n
    across /= np.linalg.norm(across)  # from the hinge towards the free edge, in the leaf's plane
    to_shut = np.linalg.inv(door.motion(angle))
    entities = ctx.built.segments[door.name]
    pieces = [p @ to_shut[:3, :3].T + to_shut[:3, 3] for e in entities for p in shape_points(e)]
    triangles = np.concatenate([visual_triangles(e) for e in entities]) @ to_shut[:3, :3].T + to_shut[:3, 3]
    width = max(float(np.max((p - hinge) @ across)) for p in pieces)
    centre = hinge + share * width * across + height * axis
    behind = centre - n  # a metre inside the fridge, door shut: the lines run out through the leaf
    reach = (fingers + FINGER_WIDTH) * np.linspace(-1.0, 1.0, 7)
    heights = FETCH.gripper.pad_z * np.linspace(-1.0, 1.0, 5)
    origins = np.array([behind + a * across + h * axis for a in reach for h in heights])
    # The first thing in the fingertips' way: a collision piece, or the visual surface where a piece cuts
    # inside it (a real door's convex pieces miss bin lips by millimetres; the fingers would press into them).
    entries = _entries(pieces, origins, n) + [_surface_entry(triangles, o, n) for o in origins]
    found = [t for t in entries if t is not None]
    if not found:
        return None
    contact = behind + min(found) * n
    shut = frame(n, axis, contact - FETCH.gripper.pad_x[1] * n)  # the fingertips' far end on the face
    return sapien.Pose(door.motion(angle) @ shut.to_transformation_matrix())


def _press_approach(
    ctx: Context, door: DoorFrame, pressed: sapien.Pose, pre: IKResult
) -> tuple[np.ndarray, np.ndarray] | IKResult:
    """The approach from `pre` to the fingertips on the leaf, and the configuration there. Only its last
    TOUCH metres may touch the door (the fingertips meet the face): a joint-space line from a pose 10 cm
    off to one on the face may swing the fingers through the leaf on the way, which contact tolerated
    along the whole approach would not see."""
    if pre.q is None:
        return pre
    short = handle_ik(ctx, door, offset(pressed, TOUCH), pre.q, tries=2)
    on = handle_ik(ctx, door, pressed, short.q, tries=1) if short.q is not None else short
    if short.q is None or on.q is None:
        return on
    if float(np.max(np.abs(on.q - short.q))) > TOUCH_TURN:
        return IKResult(None, "no IK")  # the arm would turn round on the last centimetre: the fingers sweep
    clear, hits = straight_path(ctx.world, pre.q, short.q)
    last, more = straight_path(ctx.world, short.q, on.q, tolerate=holding(door)) if clear is not None else (None, [])
    if clear is None or last is None:
        return IKResult(None, "collision", hits or more)
    return np.concatenate([clear, last[1:]]), on.q


@dataclass
class Push:
    segments: list[Segment]  # move round the leaf, approach its inner face, push, retreat
    angle: float  # where the door is left
    q: np.ndarray  # the configuration the retreat ends at


def calls_for_push(ctx: Context, door: DoorFrame, angle: float) -> bool:
    """Whether `door` at `angle` stands in the robot's way and may swing on at least MIN_PUSH. Draws
    nothing and leaves the fridge's joints exactly as they were."""
    limit = door.door.open_limit
    sign = math.copysign(1.0, limit - door.door.closed)
    return sign * (limit - sign * LIMIT_MARGIN - angle) >= MIN_PUSH and _in_the_way(ctx, door, angle)


def push_further(ctx: Context, door: DoorFrame, start: float, fingers: float) -> Push | IKResult | None:
    """With `door` at `start` and the robot at ctx.q, its hand open (finger joints at `fingers`): the
    motions that push it on to a random angle in PUSH_TO (short of its limit) and back the hand off it;
    None where no push is called for (`calls_for_push`); or why the push failed. The hand stays open
    throughout. The scene is left with the door at `start`."""
    if not calls_for_push(ctx, door, start):
        return None  # touching nothing, drawing nothing: the samples that follow are as without a push
    return push_on(ctx, door, start, fingers)


def push_on(ctx: Context, door: DoorFrame, start: float, fingers: float) -> Push | IKResult:
    """`push_further` where the push is known to be called for (`calls_for_push`)."""
    limit = door.door.open_limit
    sign = math.copysign(1.0, limit - door.door.closed)
    furthest = limit - sign * LIMIT_MARGIN
    set_door(ctx, door, start)
    goal = door.door.closed + sign * float(ctx.rng.uniform(*PUSH_TO))
    goal = furthest if sign * (goal - furthest) > 0 else goal
    pressed = press_pose(ctx, door, start, float(ctx.rng.uniform(*PRESS_AT)), fingers)
    if pressed is None:
        return IKResult(None, "no leaf to press")
    # The pull leaves the robot beside the leaf's outer face, where the door would swing into it: it walks
    # round to stand behind the inner face, in front of the fridge, and pushes with its base fixed there.
    # It faces the hand's pose half-way through the push, so the arm works round the middle of its reach.
    middle = door.carry(pressed, start, (start + goal) / 2)
    m = middle.to_transformation_matrix()
    yaw = math.atan2(m[1, 0], m[0, 0])  # the hand points along the push
    failures: list[IKResult] = []
    for _ in range(PUSH_BASES):
        seed = free_seed(
            ctx.world, ctx.q, np.asarray(middle.p), yaw, ctx.rng, near=0.45, far=0.8, check_body=ctx.prechecks
        )
        if isinstance(seed, IKResult):
            failures.append(seed)
            continue
        pre = handle_ik(ctx, door, offset(pressed, PREGRASP), with_fingers(ctx.world.joint_names, seed, fingers), 3)
        found = _press_approach(ctx, door, pressed, pre)
        if isinstance(found, IKResult):
            failures.append(found)
            continue
        approach, on_q = found
        move = plan_path(ctx.world, ctx.q, approach[0], ctx.rng)
        if move is None:
            failures.append(IKResult(None, "no motion plan"))
            continue
        break
    else:
        return failures[-1]
    state = ctx.snapshot()
    followed = follow_arc(ctx, door, pressed, on_q, start, goal)
    if isinstance(followed, IKResult):
        set_door(ctx, door, start)
        return followed
    arc, angles = followed
    away = handle_ik(ctx, door, offset(door.carry(pressed, start, goal), RELEASE), arc[-1], tries=3)
    retreat = straight_path(ctx.world, arc[-1], away.q, tolerate=holding(door))[0] if away.q is not None else None
    if away.q is None or retreat is None or ctx.world.collisions(away.q):
        set_door(ctx, door, start)
        return IKResult(None, "no retreat from the pushed door")
    pushed = ctx.snapshot()
    set_door(ctx, door, start)
    return Push(
        [
            Segment("move", move, state=state),
            Segment("approach", approach, state=state, tolerate=door.name),
            Segment(
                "push",
                arc,
                door=(door.fridge, door.door.joint, start, goal),
                door_angles=angles,
                state=state,
                tolerate=door.name,
                keep=on_handle(ctx, door, pressed, start),
            ),
            Segment("retreat", retreat, state=pushed, tolerate=door.name),
        ],
        goal,
        away.q,
    )
