"""Following a door's arc with the hand on it: the door's frame as a function of its angle, and the arm's
path that keeps the gripper on a pose fixed to the door while the door turns (a pull holding its handle,
`motion/pull.py`; a push pressing its leaf, `motion/push.py`).

At every step of the arc the door is set to that angle (in SAPIEN and in the planning mirror) and the
arm solves IK for the hand there, so the door's sweep is checked against the robot and the scene.
The hand and wrist may touch the door they work on; every other contact counts.
"""

import math

import numpy as np
import sapien

from pigi_sapien.assets.geometry import Door
from pigi_sapien.assets.urdf import axis_angle_matrix
from pigi_sapien.motion.collision_world import Collision
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.handle_fit import HandleGrasp, fit_handle
from pigi_sapien.motion.kinematics import IKResult, pose_error, solve_ik
from pigi_sapien.motion.paths import straight_path
from pigi_sapien.motion.results import HandCheck
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.crops import shape_points
from pigi_sapien.world.sampler import object_geometry

ARM = FETCH.joints("torso", "arm")
ARC_STEP = 0.05  # radians of door angle between IK solutions (the hand's chord stays within ~0.2 mm of the arc)
# How far the gripper may be off the handle along the arc (IK tolerances), and the play the closed fingers
# leave each side of it: together they keep the pads within 2 mm of the handle's surface (0.04 rad turns
# a pad tip 0.9 mm).
HANDLE_TOLERANCE = 0.002  # metres
HANDLE_ANGLE_TOLERANCE = 0.03  # radians
FOLLOW_CHECKS = 3  # configurations checked on the hand between two arc solutions (the error is smooth)
FOLLOW_DEPTH = 3  # times the angle between two arc solutions may be halved to keep the hand on the handle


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


def set_door(ctx: Context, door: DoorFrame, angle: float) -> None:
    art = ctx.built.articulations[door.fridge]
    q = art.get_qpos()
    q[door.index] = angle
    ctx.set_articulation(door.fridge, q)
    ctx.world.sync_object(door.fridge)


def holding(door: DoorFrame):  # type: ignore[no-untyped-def]
    def tolerate(c: Collision) -> bool:
        return c.obstacle == door.name and c.robot_link in FETCH.holding_links

    return tolerate


def handle_ik(ctx: Context, door: DoorFrame, target: sapien.Pose, seed: np.ndarray, tries: int) -> IKResult:
    """IK for the gripper on the handle: the fingers may touch the door, and a bar grasp absorbs 1 cm and 0.12 rad."""
    return solve_ik(
        ctx.world,
        target,
        seed,
        ctx.rng,
        free_joints=ARM,
        tries=tries,
        tolerate=holding(door),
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


def follow_on(
    ctx: Context, door: DoorFrame, grasp: sapien.Pose, start: float, a: ArcPoint, b: ArcPoint
) -> list[ArcPoint] | IKResult:
    """Arc configurations after `a` up to `b` (angle, q) such that the joint interpolation between each
    two keeps the hand on the handle: where it does not (IK solutions that differ in the arm's redundant
    motion swing the hand off the handle between them), IK is solved again halfway, up to FOLLOW_DEPTH
    times. The straight motion between each two is collision-checked with the door at the later angle."""
    check = on_handle(ctx, door, grasp, start)
    fractions = np.linspace(0.0, 1.0, FOLLOW_CHECKS + 2)[1:-1]
    out: list[ArcPoint] = []
    pending = [(a, b, 0)]
    while pending:
        (a0, q0), (a1, q1), depth = pending.pop()
        if all(check(q0 + f * (q1 - q0), a0 + f * (a1 - a0)) for f in fractions):
            if depth > 0 or out:
                set_door(ctx, door, a1)  # a halving moved the door; else `_arc` left it at a1
            between, hits = straight_path(ctx.world, q0, q1, tolerate=holding(door))
            if between is None:
                return IKResult(None, "collision", hits)
            out.append((a1, q1))
            continue
        if depth == FOLLOW_DEPTH:
            return IKResult(None, "unreachable", error=0.0)  # the arm cannot follow the handle smoothly here
        middle = (a0 + a1) / 2
        set_door(ctx, door, middle)
        result = handle_ik(ctx, door, door.carry(grasp, start, middle), (q0 + q1) / 2, tries=1)
        if result.q is None:
            return result
        # Depth first, earlier half first: `out` grows in arc order.
        pending += [((middle, result.q), (a1, q1), depth + 1), ((a0, q0), (middle, result.q), depth + 1)]
    return out


def follow_arc(
    ctx: Context, door: DoorFrame, grasp: sapien.Pose, seed: np.ndarray, start: float, goal: float
) -> tuple[np.ndarray, np.ndarray] | IKResult:
    """Joint path following the handle from `start` to `goal` (the door moved along) and the door's
    angle at each configuration; or why not."""
    steps = max(2, math.ceil(abs(goal - start) / ARC_STEP) + 1)
    path: list[ArcPoint] = [(start, seed)]
    for angle in np.linspace(start, goal, steps)[1:]:
        set_door(ctx, door, float(angle))
        blocked = ctx.world.object_collisions(door.name)
        if blocked:
            # The door itself would swing into something: no arm motion can fix that.
            return IKResult(None, "collision", [Collision(door.name, b) for b in blocked])
        last = path[-1][1]
        result = handle_ik(ctx, door, door.carry(grasp, start, float(angle)), last, tries=3)
        if result.q is None:
            return result
        if np.max(np.abs(result.q - last)) > 0.6:
            return IKResult(None, "unreachable", error=0.0)  # a jump: the arm would flip mid-pull
        followed = follow_on(ctx, door, grasp, start, path[-1], (float(angle), result.q))
        if isinstance(followed, IKResult):
            return followed
        path += followed
    return np.array([q for _, q in path]), np.array([angle for angle, _ in path])
