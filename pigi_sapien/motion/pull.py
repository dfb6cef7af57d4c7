"""Binding pull_open: grasp a door's handle and follow its arc to a new angle, base fixed.

At every step of the arc the door is set to that angle (in SAPIEN and in the planning mirror) and the
arm solves IK for the handle there, so the door's sweep is checked against the robot and the scene.
The gripper may touch the door it holds; every other contact counts.
"""

import math

import numpy as np
import sapien

from pigi_sapien.assets.geometry import Door
from pigi_sapien.assets.urdf import axis_angle_matrix
from pigi_sapien.motion.collision_world import Collision
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.fingers import with_fingers
from pigi_sapien.motion.grasps import offset
from pigi_sapien.motion.handle_fit import HandleGrasp, fit_handle
from pigi_sapien.motion.kinematics import IKResult, pose_error, solve_ik
from pigi_sapien.motion.paths import plan_path, straight_path
from pigi_sapien.motion.results import Binding, Failure, HandCheck, Segment
from pigi_sapien.motion.samplers import free_seed
from pigi_sapien.robot.fetch import ARM_JOINTS, HOLDING_LINKS
from pigi_sapien.world.builder import TIMESTEP
from pigi_sapien.world.crops import shape_points
from pigi_sapien.world.sampler import object_geometry

ARM = ("torso_lift_joint", *ARM_JOINTS)
ARC_STEP = 0.05  # radians of door angle between IK solutions (the hand's chord stays within ~0.2 mm of the arc)
PREGRASP = 0.1
HOLD_TOLERANCE = 0.03  # radians a released door may drift
# How far the gripper may be off the handle along the arc (IK tolerances), and the play the closed fingers
# leave each side of it: together they keep the pads within 2 mm of the handle's surface (0.04 rad turns
# a pad tip 0.9 mm).
HANDLE_TOLERANCE = 0.002  # metres
HANDLE_ANGLE_TOLERANCE = 0.03  # radians
FOLLOW_CHECKS = 3  # configurations checked on the hand between two arc solutions (the error is smooth)
FOLLOW_DEPTH = 3  # times the angle between two arc solutions may be halved to keep the hand on the handle
RELEASE = 0.06  # metres the gripper backs off the handle after the pull
MAX_SWING = 1.6  # radians one pull turns a door, base fixed
OPENING = (0.7, 1.0)  # fraction of the available swing a pull opens: wide, a half-open door still blocks the arm


class DoorFrame:
    """A door's handle and outward normal in the world, as functions of its joint angle."""

    def __init__(self, ctx: Context, fridge: str, door_name: str) -> None:
        obj = ctx.built.spec.object(fridge)
        geometry = object_geometry(obj)
        self.door: Door = next(d for d in geometry.doors if d.name == door_name)
        assert geometry.front is not None
        self.front = np.array(geometry.front)
        self.root = sapien.Pose(list(obj.pose.p), list(obj.pose.q)).to_transformation_matrix()
        self.fridge, self.name = fridge, f"{fridge}:{door_name}"
        art = ctx.built.articulations[fridge]
        self.index = [j.name for j in art.active_joints].index(self.door.joint)

    def _rotation(self, angle: float) -> np.ndarray:
        return axis_angle_matrix(np.array(self.door.hinge_axis), angle - self.door.closed)

    def handle(self, angle: float) -> np.ndarray:
        hinge = np.array(self.door.hinge_point)
        local = hinge + self._rotation(angle) @ (np.array(self.door.handle) - hinge)
        return self.root[:3, :3] @ local + self.root[:3, 3]

    def normal(self, angle: float) -> np.ndarray:
        return self.root[:3, :3] @ (self._rotation(angle) @ self.front)

    def motion(self, angle: float) -> np.ndarray:
        """World transform of the door at `angle` (4x4): hinge rotation then the fridge's pose."""
        hinge = np.array(self.door.hinge_point)
        m = np.eye(4)
        m[:3, :3] = self._rotation(angle)
        m[:3, 3] = hinge - m[:3, :3] @ hinge
        return self.root @ m

    def carry(self, pose: sapien.Pose, start: float, angle: float) -> sapien.Pose:
        """A pose fixed to the door at `start`, where the door has turned to `angle`."""
        relative = self.motion(angle) @ np.linalg.inv(self.motion(start))
        return sapien.Pose(relative @ pose.to_transformation_matrix())


def handle_grasp(ctx: Context, door: DoorFrame, angle: float) -> HandleGrasp | str:
    """The open hand fitted to the door's handle at `angle` (`motion/handle_fit.py`), or why not."""
    pieces = [p for e in ctx.built.segments[door.name] for p in shape_points(e)]
    return fit_handle(pieces, door.door, door.front, door.motion(angle))


def _set_door(ctx: Context, door: DoorFrame, angle: float) -> None:
    art = ctx.built.articulations[door.fridge]
    q = art.get_qpos()
    q[door.index] = angle
    ctx.set_articulation(door.fridge, q)
    ctx.world.sync_object(door.fridge)


def _holding(door: DoorFrame):  # type: ignore[no-untyped-def]
    def tolerate(c: Collision) -> bool:
        return c.obstacle == door.name and c.robot_link in HOLDING_LINKS

    return tolerate


def _handle_ik(ctx: Context, door: DoorFrame, target: sapien.Pose, seed: np.ndarray, tries: int) -> IKResult:
    """IK for the gripper on the handle: the fingers may touch the door, and a bar grasp absorbs 1 cm and 0.12 rad."""
    return solve_ik(
        ctx.world,
        target,
        seed,
        ctx.rng,
        free_joints=ARM,
        tries=tries,
        tolerate=_holding(door),
        position_tolerance=HANDLE_TOLERANCE,
        angle_tolerance=HANDLE_ANGLE_TOLERANCE,
    )


def on_handle(ctx: Context, door: DoorFrame, grasp: sapien.Pose, start: float) -> HandCheck:
    """Whether a configuration keeps the gripper on the handle (within the IK tolerances of the grasp carried
    along with the door) at a door angle: between two arc solutions, and along a blend, the hand must not
    leave the handle, since contact with the held door is tolerated and would not catch it."""

    on_door = np.linalg.inv(door.motion(start)) @ grasp.to_transformation_matrix()  # the grasp in the door's frame

    def check(q: np.ndarray, angle: float) -> bool:
        target = sapien.Pose(door.motion(angle) @ on_door)
        position, turn = pose_error(ctx.world.end_effector_pose(q), target)
        return position <= HANDLE_TOLERANCE and turn <= HANDLE_ANGLE_TOLERANCE

    return check


ArcPoint = tuple[float, np.ndarray]  # (door angle, configuration)


def _follow(
    ctx: Context, door: DoorFrame, held: HandleGrasp, start: float, a: ArcPoint, b: ArcPoint
) -> list[ArcPoint] | IKResult:
    """Arc configurations after `a` up to `b` (angle, q) such that the joint interpolation between each
    two keeps the hand on the handle: where it does not (IK solutions that differ in the arm's redundant
    motion swing the hand off the handle between them), IK is solved again halfway, up to FOLLOW_DEPTH
    times. The straight motion between each two is collision-checked with the door at the later angle."""
    check = on_handle(ctx, door, held.grasp, start)
    fractions = np.linspace(0.0, 1.0, FOLLOW_CHECKS + 2)[1:-1]
    out: list[ArcPoint] = []
    pending = [(a, b, 0)]
    while pending:
        (a0, q0), (a1, q1), depth = pending.pop()
        if all(check(q0 + f * (q1 - q0), a0 + f * (a1 - a0)) for f in fractions):
            if depth > 0 or out:
                _set_door(ctx, door, a1)  # a halving moved the door; else `_arc` left it at a1
            between, hits = straight_path(ctx.world, q0, q1, tolerate=_holding(door))
            if between is None:
                return IKResult(None, "collision", hits)
            out.append((a1, q1))
            continue
        if depth == FOLLOW_DEPTH:
            return IKResult(None, "unreachable", error=0.0)  # the arm cannot follow the handle smoothly here
        middle = (a0 + a1) / 2
        _set_door(ctx, door, middle)
        result = _handle_ik(ctx, door, door.carry(held.grasp, start, middle), (q0 + q1) / 2, tries=1)
        if result.q is None:
            return result
        # Depth first, earlier half first: `out` grows in arc order.
        pending += [((middle, result.q), (a1, q1), depth + 1), ((a0, q0), (middle, result.q), depth + 1)]
    return out


def _arc(
    ctx: Context, door: DoorFrame, held: HandleGrasp, seed: np.ndarray, start: float, goal: float
) -> tuple[np.ndarray, np.ndarray] | IKResult:
    """Joint path following the handle from `start` to `goal` (the door moved along) and the door's
    angle at each configuration; or why not."""
    steps = max(2, math.ceil(abs(goal - start) / ARC_STEP) + 1)
    path: list[ArcPoint] = [(start, seed)]
    for angle in np.linspace(start, goal, steps)[1:]:
        _set_door(ctx, door, float(angle))
        blocked = ctx.world.object_collisions(door.name)
        if blocked:
            # The door itself would swing into something: no arm motion can fix that.
            return IKResult(None, "collision", [Collision(door.name, b) for b in blocked])
        last = path[-1][1]
        result = _handle_ik(ctx, door, door.carry(held.grasp, start, float(angle)), last, tries=3)
        if result.q is None:
            return result
        if np.max(np.abs(result.q - last)) > 0.6:
            return IKResult(None, "unreachable", error=0.0)  # a jump: the arm would flip mid-pull
        followed = _follow(ctx, door, held, start, path[-1], (float(angle), result.q))
        if isinstance(followed, IKResult):
            return followed
        path += followed
    return np.array([q for _, q in path]), np.array([angle for angle, _ in path])


def _sweep_blockers(ctx: Context, door: DoorFrame, start: float, goal: float) -> list[str]:
    """Scene objects the door alone would hit swinging from `start` to `goal` (left at `start`)."""
    try:
        for angle in np.linspace(start, goal, max(2, math.ceil(abs(goal - start) / ARC_STEP) + 1))[1:]:
            _set_door(ctx, door, float(angle))
            blocked = ctx.world.object_collisions(door.name)
            if blocked:
                return blocked
        return []
    finally:
        _set_door(ctx, door, start)


def bind_pull(ctx: Context, fridge: str, door_name: str, samples: int = 10) -> Binding | Failure:
    """Open a door by its handle. What the door's own swing hits, or a door already open to its limit,
    fails at once with `Failure.blockers` set: no robot configuration changes that."""
    door = DoorFrame(ctx, fridge, door_name)
    art = ctx.built.articulations[fridge]
    start = float(art.get_qpos()[door.index])
    limit = door.door.open_limit
    if abs(limit - start) < 0.1:
        return Failure("door cannot open further", blockers=frozenset({door.name}))
    swing = math.copysign(min(abs(limit - start), MAX_SWING), limit - start)
    blocked = _sweep_blockers(ctx, door, start, start + OPENING[0] * swing)
    if blocked:
        swept = IKResult(None, "collision", [Collision(door.name, b) for b in blocked])
        return Failure.summarise([swept], blockers={door.name})
    _set_door(ctx, door, start)
    fitted = handle_grasp(ctx, door, start)
    if isinstance(fitted, str):
        return Failure(fitted, blockers=frozenset({door.name}))  # the handle's shape: no robot pose helps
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
        seed = free_seed(ctx.world, ctx.q, middle, math.atan2(-n[1], -n[0]), ctx.rng, near=0.5, far=0.85)
        if isinstance(seed, IKResult):
            failures.append(seed)
            continue
        _set_door(ctx, door, start)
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
        close = straight_path(ctx.world, at.q, gripping, tolerate=_holding(door))[0]
        followed = _arc(ctx, door, fitted, gripping, start, goal) if close is not None else None
        if not isinstance(followed, tuple):
            _set_door(ctx, door, start)
            if followed is not None:
                failures.append(followed)
            causes["no motion plan"] = causes.get("no motion plan", 0) + (close is None)
            continue
        arc, angles = followed
        opened = with_fingers(names, arc[-1], fitted.opening)
        release = straight_path(ctx.world, arc[-1], opened, tolerate=_holding(door))[0]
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
        _set_door(ctx, door, start)
        closed_door = ctx.snapshot()
        unfold = straight_path(ctx.world, ctx.q, with_fingers(names, ctx.q, fitted.opening))[0]
        move = plan_path(ctx.world, unfold[-1], pre.q, ctx.rng) if unfold is not None else None
        approach = straight_path(ctx.world, pre.q, at.q)[0]
        if (
            close is None
            or release is None
            or away.q is None
            or retreat is None
            or unfold is None
            or move is None
            or approach is None
        ):
            causes["no motion plan"] = causes.get("no motion plan", 0) + 1
            continue
        _set_door(ctx, door, goal)
        ctx.set_robot(away.q)
        for _ in range(int(0.25 / TIMESTEP)):
            ctx.built.scene.step()
        if abs(float(art.get_qpos()[door.index]) - goal) > HOLD_TOLERANCE:
            _set_door(ctx, door, start)
            causes["door does not stay open"] = causes.get("door does not stay open", 0) + 1
            continue
        ctx.q = away.q
        opened_door = ctx.snapshot()
        return Binding(
            {"q": [float(v) for v in pre.q], "a": [goal]},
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
            ],
            changed=frozenset({door.name}),
        )
    _set_door(ctx, door, start)
    return Failure.summarise(failures, causes)
