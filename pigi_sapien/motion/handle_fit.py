"""Fitting Fetch's open hand to a door's handle, from the door's collision pieces alone (no scene needed:
`pigi assets check` uses it on a model's pieces, `motion/pull.py` on the scene's).

The handle is what `assets/handles.py` found: a box across the door and the height it stands out of the
door's surface around it. The collision pieces inside that box make it up; the pads go either side of
them with the fingertips DOOR_CLEARANCE short of that surface, closing across the handle's narrower side
(a vertical bar from the sides, a horizontal one from above and below). Where the handle is too wide
there for the open hand (a bar on a mounting plate, a grip that flares towards the door), the fingertips
are held farther out, DEPTH_STEP at a time, as long as the pads still hold MIN_HOLD of it: the hand grips
the narrower part further from the door.
"""

from dataclasses import dataclass

import numpy as np
import sapien

from pigi_sapien.assets.geometry import Door
from pigi_sapien.motion import fingers
from pigi_sapien.motion.fingers import closing_width, held_width, hull_surface, open_for
from pigi_sapien.motion.grasps import frame
from pigi_sapien.robot.model import FETCH

DOOR_CLEARANCE = 0.005  # metres between the fingertips and the door's surface around the handle
# How far the gripper may be off the handle along the arc is bounded by the IK tolerances (`pull.py`); the
# closed fingers leave this much play each side of it.
HANDLE_PLAY = 0.0015  # metres
# Metres around the handle's box within which collision pieces count as the handle: the relief grids of
# the handle finder (3 mm) and of the collision pieces (5 mm) each round its extent.
HANDLE_MARGIN = 0.009
DEPTH_STEP = 0.002  # metres the fingertips move out from the door at a time when the handle is too wide


@dataclass
class HandleGrasp:
    grasp: sapien.Pose  # gripper pose on the handle, door at the pull's start angle
    closed: float  # finger joint value touching the handle
    opening: float  # finger joint value clearing it


def fit_handle(pieces: list[np.ndarray], door: Door, front: np.ndarray, motion: np.ndarray) -> HandleGrasp | str:
    """Fit the hand to the handle of `door` (its geometry in the model frame, `front` the model's outward
    direction) whose collision pieces (vertex arrays) are given in a frame where the door's placement is
    `motion` (4x4, model frame with the door shut -> that frame); or say why no parallel gripper can."""
    if not door.handle_part or door.handle_box is None:
        return door.handle_note or "no handle"
    n = motion[:3, :3] @ front
    to_closed = np.linalg.inv(motion)
    across = np.abs(front) < 0.5  # the door's two axes across its face, model frame
    lo, hi = np.array(door.handle_box.lo) - HANDLE_MARGIN, np.array(door.handle_box.hi) + HANDLE_MARGIN
    point = motion[:3, :3] @ np.array(door.handle) + motion[:3, 3]
    proud = float(np.ptp(np.array([door.handle_box.lo, door.handle_box.hi])[:, ~across]))
    surface = float(point @ n) - proud  # the door's surface around the handle

    def part_of_handle(points: np.ndarray) -> bool:
        local = points @ to_closed[:3, :3].T + to_closed[:3, 3]
        inside = np.all((local[:, across] >= lo[across]) & (local[:, across] <= hi[across]))
        return bool(inside) and float(np.max(points @ n)) > surface + DOOR_CLEARANCE

    handle = [p for p in pieces if part_of_handle(p)]
    if not handle:
        return "no collision piece makes up the handle"
    points = np.concatenate([hull_surface(p, 400) for p in handle])
    narrowest = None  # the finger joint closing on the handle where it is narrowest, if never narrow enough
    for out in np.arange(0.0, proud, DEPTH_STEP):
        origin = point + (surface + FETCH.gripper.pad_x[1] + DOOR_CLEARANCE + out - float(point @ n)) * n
        fits = []
        for up in (np.array([0.0, 0.0, 1.0]), np.cross(np.array([0.0, 0.0, 1.0]), n)):
            fitted = closing_width(points, frame(-n, up, origin))
            if fitted is not None:
                fits.append(fitted)
        if not fits:
            break  # the pads would hold too little of it from here out
        pose, closed = min(fits, key=lambda f: f[1])  # close across the handle's narrower side
        opening = open_for(closed)
        if opening is not None:
            return HandleGrasp(pose, closed + HANDLE_PLAY, opening)
        narrowest = closed if narrowest is None else min(narrowest, closed)
    if narrowest is None:
        return f"handle too shallow for the fingers ({proud * 1000:.0f} mm proud)"
    width, most = held_width(narrowest), held_width(FETCH.gripper.opening - fingers.CLEARANCE)  # `open_for`'s bound
    return f"handle too wide for the fingers ({width * 1000:.0f} mm at its narrowest, the hand takes {most * 1000:.0f})"
