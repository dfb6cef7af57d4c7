"""Framing the scene camera: back it off along its line of sight until everything in the kitchen fits.

The task's camera offset suits a row of two tables. A full-size fridge beside them (1.9 m tall, 0.7 m
wide) stands outside that picture, and so outside every crop made from it. Pure geometry, no simulator.
"""

import math

import numpy as np

from pigi_sapien.assets.geometry import Door
from pigi_sapien.assets.urdf import axis_angle_matrix

MARGIN = 0.05  # share of the half field of view kept free at the picture's edges
STEP = 1.05  # factor the distance grows by per try
MAX_SCALE = 4.0  # the farthest the camera backs off, as a multiple of the task's distance


def camera_axes(eye: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Forward, left and up unit vectors of a camera at `eye` looking at `target`, +z up (`camera.look_at`
    places SAPIEN's camera with them)."""
    forward = (target - eye) / np.linalg.norm(target - eye)
    left = np.cross([0.0, 0.0, 1.0], forward)
    left /= np.linalg.norm(left)
    return forward, left, np.cross(forward, left)


def in_view(points: np.ndarray, eye: np.ndarray, target: np.ndarray, fovy_deg: float, aspect: float) -> bool:
    """Whether every point lies in front of the camera and inside its picture, less the margin."""
    forward, left, up = camera_axes(eye, target)
    v = points - eye
    depth = v @ forward
    if np.any(depth <= 0):
        return False
    tan_y = math.tan(math.radians(fovy_deg) / 2) * (1 - MARGIN)
    tan_x = math.tan(math.radians(fovy_deg) / 2) * aspect * (1 - MARGIN)
    return bool(np.all(np.abs(v @ left) <= tan_x * depth) and np.all(np.abs(v @ up) <= tan_y * depth))


def framed_eye(
    points: np.ndarray, offset: np.ndarray, target: np.ndarray, fovy_deg: float, aspect: float
) -> np.ndarray:
    """The eye `target + s * offset` for the least s >= 1 (in steps of STEP, at most MAX_SCALE) at which
    every point is in view; the farthest tried if none is."""
    scale = 1.0
    while scale < MAX_SCALE and not in_view(points, target + scale * offset, target, fovy_deg, aspect):
        scale *= STEP
    return target + min(scale, MAX_SCALE) * offset


def to_world(points: np.ndarray, position: np.ndarray, yaw: float) -> np.ndarray:
    """Model-frame points (n x 3) under a pose that only turns about z."""
    c, s = math.cos(yaw), math.sin(yaw)
    return points @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).T + position


def box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The 8 corners of a box."""
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def door_edge(door: Door, angle: float, lo: np.ndarray, hi: np.ndarray, front: np.ndarray) -> np.ndarray:
    """Model-frame corners an open door's free edge may reach, at the body's bottom and top. Shut, a door
    spans from its hinge across the front, towards its handle, as far as the body's box (`lo`, `hi`), and
    from its hinge forward to the box's front face; open, it swings out of that box."""
    hinge, axis = np.array(door.hinge_point), np.array(door.hinge_axis) / np.linalg.norm(door.hinge_axis)
    front = front / np.linalg.norm(front)
    across = np.array(door.handle) - hinge
    across -= (across @ axis) * axis + (across @ front) * front
    across /= np.linalg.norm(across)
    # Where a ray from the hinge across the front leaves the box (horizontal axes), and how far the box's
    # front face is ahead of the hinge.
    exits = [((hi[i] if across[i] > 0 else lo[i]) - hinge[i]) / across[i] for i in (0, 1) if abs(across[i]) > 1e-9]
    ahead = max(float(((box_corners(lo, hi) - hinge) @ front).max()), 0.0)
    turn = axis_angle_matrix(axis, angle - door.closed)
    edge = max(min(exits), 0.0) * across
    corners = [hinge + turn @ (edge + forward * front) for forward in (0.0, ahead)]
    return np.array([[c[0], c[1], z] for c in corners for z in (lo[2], hi[2])])
