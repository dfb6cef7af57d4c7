"""Grasp samplers: side and top grasps for food from its geometry; handle grasps for doors.

Fetch's `gripper_link` sits between the fingertips with +x the approach direction and the fingers
closing along y, so a grasp is a gripper pose whose origin is at the part to hold.
"""

import math

import numpy as np
import sapien

MAX_OPENING = 0.095  # metres between Fetch's fingers, with a margin


def frame(approach: np.ndarray, up: np.ndarray, origin: np.ndarray) -> sapien.Pose:
    """Gripper pose with x along `approach` and z as close to `up` as possible."""
    x = approach / np.linalg.norm(approach)
    y = np.cross(up, x)
    if np.linalg.norm(y) < 1e-6:
        y = np.cross(np.array([1.0, 0.0, 0.0]), x)
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    m = np.eye(4)
    m[:3, :3] = np.stack([x, y, z], axis=1)
    m[:3, 3] = origin
    return sapien.Pose(m)


def side_grasps(
    centre: np.ndarray,
    extents: np.ndarray,
    approach_yaw: float,
    rng: np.random.Generator,
    n: int = 4,
    spread: float = 0.35,
) -> list[sapien.Pose]:
    """Grasps from the side around `approach_yaw` (world yaw), pitched down by up to 0.6 rad.

    Whether the fingers open wide enough is checked by `fits`, on the object's own points.

    The gripper closes a little above the object's centre: Fetch's palm is ~6 cm tall, so a grasp at
    the centre of food lying on a fridge floor would put the palm into the floor.
    """
    out = []
    origin = centre + np.array([0.0, 0.0, 0.25 * extents[2]])
    for i in range(n):
        yaw = approach_yaw + (0.0 if i == 0 else float(rng.uniform(-spread, spread)))
        pitch = 0.0 if i == 0 else float(rng.uniform(0.0, 0.6))  # steep enough to reach a low shelf over a table
        approach = np.array([math.cos(yaw) * math.cos(pitch), math.sin(yaw) * math.cos(pitch), -math.sin(pitch)])
        out.append(frame(approach, np.array([0.0, 0.0, 1.0]), origin))
    return out


def top_grasps(
    centre: np.ndarray, extents: np.ndarray, top_z: float, rng: np.random.Generator, n: int = 2, long_yaw: float = 0.0
) -> list[sapien.Pose]:
    """Grasps from above, gripper origin 1.2 cm below the top; the first closes the fingers across the
    object's narrow side (its long axis at `long_yaw`), the others at random yaws."""
    out = []
    for i in range(n):
        yaw = float(rng.uniform(-math.pi, math.pi)) if i else long_yaw
        origin = np.array([centre[0], centre[1], max(centre[2], top_z - 0.012)])  # fingertips clear of the table
        out.append(frame(np.array([0.0, 0.0, -1.0]), np.array([math.cos(yaw), math.sin(yaw), 0.0]), origin))
    return out


def fits(points: np.ndarray, grasp: sapien.Pose) -> bool:
    """Whether the object (its collision points, world frame) fits between the open fingers of `grasp`."""
    fingers = grasp.to_transformation_matrix()[:3, 1]
    across = points @ fingers
    return float(across.max() - across.min()) <= MAX_OPENING


def offset(pose: sapien.Pose, distance: float) -> sapien.Pose:
    """The same orientation, moved `distance` back along the approach axis (pre-grasp)."""
    m = pose.to_transformation_matrix()
    return sapien.Pose(m[:3, 3] - distance * m[:3, 0], pose.q)
