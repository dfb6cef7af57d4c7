"""The scene camera frames every table and fridge: checked by geometry, and on a rendered picture by
where the segmentation puts the fridges (the renderer's own projection, not the framing's)."""

from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.config.task import load_task
from pigi_sapien.world.builder import build_scene
from pigi_sapien.world.camera import add_camera, take_picture
from pigi_sapien.world.framing import box_corners, framed_eye, in_view, to_world
from pigi_sapien.world.sampler import layout_spec
from pigi_sapien.world.spec import SceneSpec


def test_a_point_off_to_the_side_is_out_of_view_until_the_camera_backs_off() -> None:
    target = np.array([0.0, 0.0, 0.0])
    offset = np.array([0.0, -1.0, 0.0])  # one metre in front, looking along +y
    point = np.array([[1.0, 0.0, 0.0]])  # 45 degrees to the side: outside a 60 degree picture
    assert not in_view(point, target + offset, target, 60.0, 1.0)
    eye = framed_eye(point, offset, target, 60.0, 1.0)
    assert eye[1] < -1.0 and in_view(point, eye, target, 60.0, 1.0)
    assert not in_view(np.array([[0.0, -2.0, 0.0]]), target + offset, target, 60.0, 1.0)  # behind the camera


def test_box_corners_turn_with_the_yaw() -> None:
    corners = to_world(
        box_corners(np.array([0.0, 0.0, 0.0]), np.array([2.0, 1.0, 1.0])), np.array([1.0, 0.0, 0.0]), np.pi / 2
    )
    assert np.allclose(corners.min(axis=0), [0.0, 0.0, 0.0]) and np.allclose(corners.max(axis=0), [1.0, 2.0, 1.0])


def _spec(task: str, seed: int) -> SceneSpec:
    return layout_spec(load_task(Path(f"tasks/{task}.yaml")), seed)


def test_the_generated_kitchens_keep_about_the_tasks_camera() -> None:
    """The task's offset nearly frames two tables with mini fridges: the camera backs off little, if at all."""
    task_distance = float(np.linalg.norm([-0.7, -2.1, 2.1 - 0.6]))
    for seed in range(8):
        camera = _spec("two_fridge_in", seed).camera
        distance = float(np.linalg.norm(np.subtract(camera.eye, camera.target)))
        assert task_distance - 1e-9 <= distance <= 1.2 * task_distance


@pytest.mark.usefixtures("shared_partnet")
def test_a_full_size_fridge_on_the_floor_is_whole_in_the_picture() -> None:
    spec = _spec("two_fridge_in_real", 0)
    built = build_scene(spec)
    picture = take_picture(built, add_camera(built, spec.camera))
    border = np.concatenate(
        [picture.segmentation[0], picture.segmentation[-1], picture.segmentation[:, 0], picture.segmentation[:, -1]]
    )
    for fridge in (o for o in spec.objects if o.kind == "fridge"):
        ids = [i for name, v in built.segment_ids().items() if name.split(":")[0] == fridge.name for i in v]
        assert np.isin(picture.segmentation, ids).any(), f"{fridge.name} is not in the picture"
        assert not np.isin(border, ids).any(), f"{fridge.name} ({fridge.model.key}) is cut off at the picture's edge"
