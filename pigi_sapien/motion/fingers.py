"""Fetch's parallel gripper: how far the fingers open, where their pads are, and what a grasp needs.

The hand's geometry (pads, palm, the finger joint's offset to the pad's face) is measured from Fetch's
collision hulls and kept with the robot (`FETCH.gripper`, `robot.model.Gripper`); the gap between the
pads is 2 j - 2 face_inset at finger joint j.

A grasp stops with the palm PALM_CLEARANCE short of the object. It opens the fingers to the object's
width plus CLEARANCE on each side before the approach, closes them until they touch (the object's width
along the finger axis, inside the pads), carries at that width, and opens by CLEARANCE again to let go.
"""

from collections import OrderedDict

import numpy as np
import sapien
import trimesh

from pigi_sapien.robot.model import FETCH

_HAND = FETCH.gripper  # the measured geometry (`robot.model.Gripper`)
PALM_CLEARANCE = 0.005  # metres kept between the palm and the object
MIN_HOLD = 0.015  # metres of the object the pads must overlap along the approach
CLEARANCE = 0.008  # metres free on each side of the object while the hand is open around it
TOUCH = 0.0005  # closed, the pads stop this far outside the object's collision hull (no penetration)


def with_fingers(world_joint_names: list[str], q: np.ndarray, joint: float) -> np.ndarray:
    """A copy of configuration q with both finger joints at `joint`."""
    out = np.array(q, dtype=float)
    for name in FETCH.group("gripper"):
        out[world_joint_names.index(name)] = joint
    return out


def finger_joint(world_joint_names: list[str], q: np.ndarray) -> float:
    return float(q[world_joint_names.index(FETCH.group("gripper")[0])])


_SURFACES: "OrderedDict[tuple[bytes, tuple[int, ...], str, int], np.ndarray]" = OrderedDict()
_SURFACES_KEPT = 256  # ~36 kB each: a problem's foods at their poses and doors' handles at their angles


def hull_surface(points: np.ndarray, count: int = 1500) -> np.ndarray:
    """The vertices plus evenly spread points on their convex hull's surface (seeded, so deterministic):
    a box's eight corners never lie between the pads, its faces do. Read-only.

    Remembered by the points' exact bytes: every skeleton of a problem grasps its food where it starts and
    every pull of a door takes its handle at the door's start angle, and the hull (~2.5 ms) is the same."""
    key = (points.tobytes(), points.shape, points.dtype.str, count)
    found = _SURFACES.get(key)
    if found is not None:
        _SURFACES.move_to_end(key)
        return found
    hull = trimesh.Trimesh(points).convex_hull
    samples, _ = trimesh.sample.sample_surface(hull, count, seed=0)
    surface = np.concatenate([points, np.asarray(samples)])
    surface.setflags(write=False)
    _SURFACES[key] = surface
    if len(_SURFACES) > _SURFACES_KEPT:
        _SURFACES.popitem(last=False)
    return surface


def closing_width(points: np.ndarray, grasp: sapien.Pose) -> tuple[sapien.Pose, float] | None:
    """Fit `grasp` to the object (points in the world frame): back it off along the approach until the
    palm clears the object, centre it between the pads, and return it with the finger joint value at
    which the pads touch; None when the pads would then hold too little of it."""
    m = grasp.to_transformation_matrix()
    local = (points - m[:3, 3]) @ m[:3, :3]
    palm = (np.abs(local[:, 1]) <= _HAND.palm_half[0]) & (np.abs(local[:, 2]) <= _HAND.palm_half[1])
    back = max(0.0, _HAND.palm_x + PALM_CLEARANCE - float(local[palm, 0].min())) if palm.any() else 0.0
    local[:, 0] += back
    between = (local[:, 0] >= _HAND.pad_x[0]) & (local[:, 0] <= _HAND.pad_x[1]) & (np.abs(local[:, 2]) <= _HAND.pad_z)
    if not between.any() or float(local[between, 0].max()) - _HAND.pad_x[0] < MIN_HOLD:
        return None
    lo, hi = float(local[between, 1].min()), float(local[between, 1].max())
    shift = (lo + hi) / 2
    fitted = sapien.Pose(m[:3, 3] - back * m[:3, 0] + shift * m[:3, 1], grasp.q)
    return fitted, (hi - lo) / 2 + _HAND.face_inset + TOUCH


def held_width(closed: float) -> float:
    """The width of an object the pads touch at finger joint `closed` (the inverse of `closing_width`'s joint)."""
    return 2 * (closed - _HAND.face_inset - TOUCH)


def open_for(closed: float) -> float | None:
    """The finger joint value that clears an object the pads close to at `closed`, if the hand opens that far."""
    wide = closed + CLEARANCE
    return wide if wide <= _HAND.opening else None
