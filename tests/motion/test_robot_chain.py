"""The compiled chain against mplib's own model: every link frame (Pinocchio) and every collision shape's pose
(FCL, as mplib places it) on random configurations within the joint limits."""

import numpy as np
import pytest

from pigi_sapien.motion.collision_world import _planner, robot_shapes
from pigi_sapien.motion.robot_chain import load_chain
from pigi_sapien.robot.fetch import fetch_files


def _configurations(n: int) -> list[np.ndarray]:
    limits = _planner().joint_limits
    rng = np.random.default_rng(0)
    return [rng.uniform(np.clip(limits[:, 0], -4, 4), np.clip(limits[:, 1], -4, 4)) for _ in range(n)]


def test_link_frames_match_pinocchio() -> None:
    planner = _planner()
    shapes = robot_shapes(planner)
    model = planner.pinocchio_model
    names = list(model.get_link_names())
    for q in _configurations(50):
        shapes.place(q)
        model.compute_forward_kinematics(q)
        for i, name in enumerate(names):
            pose = model.get_link_pose(i)
            frame = shapes.link_frame(name)
            assert np.allclose(frame[:3, 3], pose[:3], atol=1e-9)
            w, x, y, z = pose[3:]
            rotation = np.array(
                [
                    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
                ]
            )
            assert np.allclose(frame[:3, :3], rotation, atol=1e-9)


def test_shape_poses_match_mplib_and_bound_the_shapes() -> None:
    shapes = robot_shapes(_planner())
    for q in _configurations(50):
        shapes.place(q)
        for k, obj in enumerate(shapes.placed_objects()):
            assert np.allclose(shapes.rotations[k], obj.get_rotation(), atol=1e-9)
            vertices = np.asarray(obj.get_collision_geometry().get_vertices())  # type: ignore[attr-defined]  # Convex
            world = vertices @ obj.get_rotation().T + obj.get_translation()
            assert np.all(np.abs(world - shapes.centres[k]) <= shapes.halves[k] + 1e-9)


def test_a_joint_the_model_does_not_know_is_named(tmp_path) -> None:  # type: ignore[no-untyped-def]
    urdf = fetch_files().planning_urdf
    with pytest.raises(ValueError, match="is not in list"):
        load_chain(urdf, ["root_x_axis_joint"])
    bad = tmp_path / "bad.urdf"
    bad.write_text(urdf.read_text().replace('type="prismatic"', 'type="planar"', 1))
    with pytest.raises(ValueError, match="unsupported type 'planar'"):
        load_chain(bad, list(_planner().user_joint_names))
