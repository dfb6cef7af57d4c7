"""The robot as one object: joint groups, the end-effector, limits, keyframes, the gripper's geometry and the
link sets the planner checks, as ManiSkill3's `BaseAgent` describes a robot. `FETCH` is mani-skill's Fetch
(`mani_skill.agents.robots.fetch.Fetch`: tests/robot/test_model.py checks its groups, end-effector and limits
against that agent's); the planner (`motion`), the scene builder (`world`) and the ManiSkill environments
(`envs`) all read it instead of naming joints and links themselves.

Pure data: importing this loads neither SAPIEN nor mani_skill (workers start without them); the limits are
read from the shipped URDF when asked for.
"""

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache

from pigi_sapien.robot.fetch import shipped_dir

GROUPS = ("base", "torso", "arm", "gripper", "head")


@dataclass(frozen=True)
class Keyframe:
    """A named configuration: the joints it sets (the others at 0)."""

    name: str
    qpos: tuple[tuple[str, float], ...]

    def value(self, joint: str) -> float:
        return dict(self.qpos).get(joint, 0.0)

    def values(self, joints: tuple[str, ...]) -> tuple[float, ...]:
        return tuple(self.value(j) for j in joints)


@dataclass(frozen=True)
class Gripper:
    """A parallel gripper (its joints: the "gripper" group), measured from its collision hulls in the
    end-effector frame (x: the approach, y: the fingers' axis). Each finger joint j in [0, opening] puts that
    finger's inner face at |y| = j - face_inset; the pads span x in pad_x and |z| <= pad_z; the palm starts
    behind palm_x and is palm_half across (y) and up (z)."""

    finger_links: tuple[str, str]  # the links the finger joints move (what touches what is held)
    opening: float  # metres: each finger joint's upper limit (the URDF's)
    face_inset: float
    pad_x: tuple[float, float]
    pad_z: float
    palm_x: float
    palm_half: tuple[float, float]


@dataclass(frozen=True)
class RobotModel:
    uid: str  # the robot's name in mani-skill's agent registry
    urdf: str  # file name in the shipped folder
    groups: tuple[tuple[str, tuple[str, ...]], ...]  # GROUPS, in that order
    end_effector: str
    gripper: Gripper
    # Links rigidly attached to the end-effector (the fingers do not move while planning): the "hand" that can
    # be checked at a gripper pose without any IK.
    hand_links: tuple[str, ...]
    # Links that may touch a door while the hand holds its handle: the hand and the wrist behind it.
    holding_links: frozenset[str]
    # The wheeled base, below the torso: what of the robot stands in the way of things on the floor.
    mobile_base_links: tuple[str, ...]
    # Links placed by the base and torso alone (not the arm): the body that must fit where a base is sampled.
    body_links: tuple[str, ...]
    keyframes: tuple[Keyframe, ...]
    # The least height of a compartment in which the hand can set food down and take it again (metres).
    hand_room: float
    # How far (metres) any point of the robot, or of food held beyond the fingers, can move per unit change
    # of each joint: a bound on the sweep of a joint-space step (tests/robot checks it).
    sweep_radii: tuple[tuple[str, float], ...]

    def group(self, name: str) -> tuple[str, ...]:
        for group, joints in self.groups:
            if group == name:
                return joints
        raise KeyError(f"no joint group {name!r} (the groups: {', '.join(g for g, _ in self.groups)})")

    def joints(self, *groups: str) -> tuple[str, ...]:
        """The joints of `groups` in the order given (every group's, in GROUPS order, when none is)."""
        return tuple(j for g in (groups or tuple(g for g, _ in self.groups)) for j in self.group(g))

    def keyframe(self, name: str) -> Keyframe:
        for frame in self.keyframes:
            if frame.name == name:
                return frame
        raise KeyError(f"no keyframe {name!r} (the keyframes: {', '.join(k.name for k in self.keyframes)})")

    def limits(self) -> dict[str, tuple[float, float]]:
        """Each joint's position limits from the shipped URDF; a continuous joint's are (-inf, inf)."""
        return dict(_urdf_limits(self.urdf))


@cache
def _urdf_limits(urdf: str) -> tuple[tuple[str, tuple[float, float]], ...]:
    out = []
    for joint in ET.parse(shipped_dir() / urdf).getroot().iter("joint"):
        kind = joint.get("type", "")
        if kind == "fixed":
            continue
        limit = joint.find("limit")
        if kind == "continuous" or limit is None:
            out.append((joint.get("name", ""), (-math.inf, math.inf)))
        else:
            out.append((joint.get("name", ""), (float(limit.get("lower", "0")), float(limit.get("upper", "0")))))
    return tuple(out)


_HAND = ("wrist_roll_link", "gripper_link", "l_gripper_finger_link", "r_gripper_finger_link")
_MOBILE_BASE = ("base_link", "estop_link", "l_wheel_link", "laser_link", "r_wheel_link")

FETCH = RobotModel(
    uid="fetch",
    urdf="fetch.urdf",
    groups=(
        ("base", ("root_x_axis_joint", "root_y_axis_joint", "root_z_rotation_joint")),
        ("torso", ("torso_lift_joint",)),
        (
            "arm",
            (
                "shoulder_pan_joint",
                "shoulder_lift_joint",
                "upperarm_roll_joint",
                "elbow_flex_joint",
                "forearm_roll_joint",
                "wrist_flex_joint",
                "wrist_roll_joint",
            ),
        ),
        ("gripper", ("l_gripper_finger_joint", "r_gripper_finger_joint")),
        ("head", ("head_pan_joint", "head_tilt_joint")),
    ),
    end_effector="gripper_link",
    gripper=Gripper(
        finger_links=("l_gripper_finger_link", "r_gripper_finger_link"),
        opening=0.05,
        face_inset=0.0003,
        pad_x=(-0.029, 0.031),
        pad_z=0.0132,
        palm_x=-0.032,
        palm_half=(0.063, 0.040),
    ),
    hand_links=_HAND,
    holding_links=frozenset({*_HAND, "wrist_flex_link"}),
    mobile_base_links=_MOBILE_BASE,
    body_links=(
        *_MOBILE_BASE,
        "torso_fixed_link",
        "torso_lift_link",
        "bellows_link2",
        "head_pan_link",
        "head_tilt_link",
    ),
    keyframes=(
        # The planner's start: the arm folded beside the torso, fingers shut. The classic Fetch tuck (1.32, 1.4,
        # -0.2, 1.72, 0, 1.66, 0) touches the torso's convex hull in mplib, so this folds the arm the other way.
        Keyframe(
            "tucked",
            (
                ("shoulder_pan_joint", 1.32),
                ("shoulder_lift_joint", 0.7),
                ("upperarm_roll_joint", 0.0),
                ("elbow_flex_joint", -2.0),
                ("forearm_roll_joint", 0.0),
                ("wrist_flex_joint", -0.57),
                ("wrist_roll_joint", 0.0),
            ),
        ),
    ),
    # The hand held level (its wrist, 10.4 cm across, is its tallest part), 5 mm under it and the 25 mm lift
    # above; measured on the collision hulls (tests/motion/test_pick.py checks it against
    # `collision_world.hand_height`).
    hand_room=0.134,
    # Measured by finite differences over 300 random arm configurations on the collision hulls (yaw 1.13,
    # shoulder pan 1.13, lift 1.01, upper-arm roll 0.66, elbow 0.66, forearm roll 0.34, wrist flex 0.34, wrist
    # roll 0.07), plus 0.15 for the food; a finger joint moves its finger 1 m per m. The head never moves.
    sweep_radii=(
        ("root_x_axis_joint", 1.0),
        ("root_y_axis_joint", 1.0),
        ("root_z_rotation_joint", 1.3),
        ("torso_lift_joint", 1.0),
        ("shoulder_pan_joint", 1.3),
        ("shoulder_lift_joint", 1.2),
        ("upperarm_roll_joint", 0.85),
        ("elbow_flex_joint", 0.85),
        ("forearm_roll_joint", 0.5),
        ("wrist_flex_joint", 0.5),
        ("wrist_roll_joint", 0.25),
        ("l_gripper_finger_joint", 1.0),
        ("r_gripper_finger_joint", 1.0),
    ),
)
