"""Replaying a timed solution in a fresh SAPIEN scene and rendering it to frames (for the GIF)."""

from collections.abc import Callable, Iterator

import numpy as np
import sapien

from pigi_sapien.world.builder import BuiltScene
from pigi_sapien.world.camera import add_camera, take_picture


def replay_frames(
    built: BuiltScene,
    segments: list[dict[str, object]],
    joint_names: list[str],
    grasps: list[tuple[str, sapien.Pose]],
    gripper_pose: Callable[[np.ndarray], sapien.Pose],
    fps: float = 8.0,
) -> Iterator[np.ndarray]:
    """Frames at `fps` (simulated time) with held food following the gripper and doors swinging.

    `grasps` are the plan's picks in order, each food with its grasp in the food's frame (a food picked twice
    is held by two grasps); `joint_names` is the order of the
    stored positions, mapped here onto SAPIEN's joint order by name; `gripper_pose` is forward
    kinematics for a stored configuration.
    """
    camera = add_camera(built, built.spec.camera)
    robot = built.robot
    order = [joint_names.index(j.name) for j in robot.active_joints]
    holding: str | None = None
    grasp = sapien.Pose()
    picks_left = list(grasps)
    for segment in segments:
        times = np.asarray(segment["times"], dtype=float)
        positions = np.asarray(segment["positions"], dtype=float)
        held = segment["held"]
        door = segment["door"]
        angles = segment.get("door_angles")
        picks = np.arange(0.0, times[-1] + 1e-9, 1.0 / fps) if times[-1] > 0 else np.zeros(1)
        for t in picks:
            i = int(np.searchsorted(times, t).clip(0, len(times) - 1))
            robot.set_qpos(positions[i][order])
            if isinstance(door, list):
                fridge, joint, a0, a1 = door
                art = built.articulations[str(fridge)]
                q = art.get_qpos()
                # The angle the pull's own samples give (older files: linear in time between its ends).
                angle = float(angles[i]) if isinstance(angles, list) else a0 + (a1 - a0) * (i / max(1, len(times) - 1))
                q[[j.name for j in art.active_joints].index(str(joint))] = angle
                art.set_qpos(q)
            if held and held != holding and picks_left:  # a new hold: the next pick's grasp
                grasp = picks_left.pop(0)[1]
            holding = str(held) if held else None
            if holding is not None:
                built.actors[holding].set_pose(gripper_pose(positions[i]) * grasp.inv())
            yield take_picture(built, camera).rgb
