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
from pigi_sapien.motion.grasps import frame, offset
from pigi_sapien.motion.kinematics import IKResult, solve_ik
from pigi_sapien.motion.paths import plan_path, straight_path
from pigi_sapien.motion.results import Binding, Failure, Segment
from pigi_sapien.motion.samplers import free_seed
from pigi_sapien.robot.fetch import ARM_JOINTS
from pigi_sapien.world.builder import TIMESTEP
from pigi_sapien.world.sampler import object_geometry

ARM = ("torso_lift_joint", *ARM_JOINTS)
GRIPPER_LINKS = {"gripper_link", "l_gripper_finger_link", "r_gripper_finger_link", "wrist_roll_link", "wrist_flex_link"}
ARC_STEP = 0.1  # radians of door angle between IK solutions
PREGRASP = 0.1
HOLD_TOLERANCE = 0.03  # radians a released door may drift
HANDLE_TOLERANCE = 0.01  # metres: fingers closing around a bar handle absorb this much
HANDLE_ANGLE_TOLERANCE = 0.12  # radians, likewise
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

    def grasp(self, angle: float) -> sapien.Pose:
        """Fingers around a vertical bar: approach into the door, fingers closing horizontally."""
        n = self.normal(angle)
        return frame(-n, np.array([0.0, 0.0, 1.0]), self.handle(angle) - 0.012 * n)


def _set_door(ctx: Context, door: DoorFrame, angle: float) -> None:
    art = ctx.built.articulations[door.fridge]
    q = art.get_qpos()
    q[door.index] = angle
    ctx.set_articulation(door.fridge, q)
    ctx.world.sync_object(door.fridge)


def _holding(door: DoorFrame):  # type: ignore[no-untyped-def]
    def tolerate(c: Collision) -> bool:
        return c.obstacle == door.name and c.robot_link in GRIPPER_LINKS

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


def _arc(
    ctx: Context, door: DoorFrame, seed: np.ndarray, start: float, goal: float
) -> tuple[np.ndarray | None, IKResult | None]:
    """Joint path following the handle from `start` to `goal` (the door moved along); None and why."""
    steps = max(2, math.ceil(abs(goal - start) / ARC_STEP) + 1)
    path = [seed]
    for angle in np.linspace(start, goal, steps)[1:]:
        _set_door(ctx, door, float(angle))
        blocked = ctx.world.object_collisions(door.name)
        if blocked:
            # The door itself would swing into something: no arm motion can fix that.
            return None, IKResult(None, "collision", [Collision(door.name, b) for b in blocked])
        result = _handle_ik(ctx, door, door.grasp(float(angle)), path[-1], tries=3)
        if result.q is None:
            return None, result
        if np.max(np.abs(result.q - path[-1])) > 0.6:
            return None, IKResult(None, "unreachable", error=0.0)  # a jump: the arm would flip mid-pull
        # Between two solutions the arm moves too: check that motion, with the door at the new angle.
        between, hits = straight_path(ctx.world, path[-1], result.q, tolerate=_holding(door))
        if between is None:
            return None, IKResult(None, "collision", hits)
        path.append(result.q)
    return np.array(path), None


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
    failures: list[IKResult] = []
    causes: dict[str, int] = {}
    for _ in range(samples):
        ctx.samples += 1
        goal = start + float(ctx.rng.uniform(*OPENING)) * swing
        middle = door.handle((start + goal) / 2)
        n = door.normal(start)
        seed = free_seed(ctx.world, ctx.q, middle, math.atan2(-n[1], -n[0]), ctx.rng, near=0.5, far=0.85)
        if isinstance(seed, IKResult):
            failures.append(seed)
            continue
        _set_door(ctx, door, start)
        at = _handle_ik(ctx, door, door.grasp(start), seed, tries=4)
        if at.q is None:
            failures.append(at)
            continue
        pre = solve_ik(ctx.world, offset(door.grasp(start), PREGRASP), at.q, ctx.rng, free_joints=ARM, tries=2)
        if pre.q is None:
            failures.append(pre)
            continue
        arc, why = _arc(ctx, door, at.q, start, goal)
        if arc is None:
            _set_door(ctx, door, start)
            if why is not None:
                failures.append(why)
            continue
        away = solve_ik(
            ctx.world,
            offset(door.grasp(goal), RELEASE),
            arc[-1],
            ctx.rng,
            free_joints=ARM,
            tries=3,
            angle_tolerance=HANDLE_ANGLE_TOLERANCE,
        )
        retreat = straight_path(ctx.world, arc[-1], away.q, tolerate=_holding(door))[0] if away.q is not None else None
        _set_door(ctx, door, start)
        move = plan_path(ctx.world, ctx.q, pre.q, ctx.rng)
        approach = straight_path(ctx.world, pre.q, at.q, tolerate=_holding(door))[0]
        if away.q is None or retreat is None or move is None or approach is None:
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
        return Binding(
            {"q": [float(v) for v in pre.q], "a": [goal]},
            [
                Segment("move", move),
                Segment("approach", approach),
                Segment(
                    "pull",
                    arc,
                    door=(fridge, door.door.joint, start, goal),
                    door_angles=np.linspace(start, goal, len(arc)),  # the angle each arc IK solved at
                ),
                Segment("retreat", retreat),
            ],
            changed=frozenset({door.name}),
        )
    _set_door(ctx, door, start)
    return Failure.summarise(failures, causes)
