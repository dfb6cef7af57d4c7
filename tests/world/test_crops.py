from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.config.task import load_task
from pigi_sapien.world.camera import Picture, add_camera, take_picture
from pigi_sapien.world.crops import BACKGROUND, Crop, object_crops
from pigi_sapien.world.realise import Realised, realise


@pytest.fixture(scope="module")
def rendered() -> tuple[Realised, Picture, list[Crop]]:
    realised = realise(load_task(Path("tasks/two_fridge_in.yaml")), 0)
    picture = take_picture(realised.built, add_camera(realised.built, realised.spec.camera))
    return realised, picture, object_crops(realised.built, picture, 64)


def test_picture_shows_the_scene(rendered: tuple[Realised, Picture, list[Crop]]) -> None:
    realised, picture, _ = rendered
    assert picture.rgb.shape == (realised.spec.camera.height, realised.spec.camera.width, 3)
    assert picture.rgb.std() > 10  # not a blank frame
    ids = set(np.unique(picture.segmentation))
    robot_ids = {link.entity.per_scene_id for link in realised.built.robot.links}
    assert ids & robot_ids, "the robot is in view"


def test_doors_and_bodies_are_separate_segments(rendered: tuple[Realised, Picture, list[Crop]]) -> None:
    realised, _, crops = rendered
    names = {c.name for c in crops}
    for fridge in (o for o in realised.spec.objects if o.kind == "fridge"):
        assert fridge.name in names
        for door, _ in fridge.doors:
            assert f"{fridge.name}:{door}" in names
    ids = realised.built.segment_ids()
    door_ids = {i for n, v in ids.items() if ":" in n for i in v}
    body_ids = {i for n, v in ids.items() if n.startswith("fridge") and ":" not in n for i in v}
    assert door_ids and body_ids and not door_ids & body_ids


def test_every_visible_object_gets_a_non_empty_crop(rendered: tuple[Realised, Picture, list[Crop]]) -> None:
    realised, _picture, crops = rendered
    assert {c.name for c in crops} == set(realised.built.segments)
    for crop in crops:
        assert crop.image.shape == (64, 64, 3)
        background = np.all(crop.image == np.array(BACKGROUND), axis=-1)
        if crop.visible_pixels:
            assert not background.all(), f"{crop.name} is visible but its crop is empty"
        else:
            assert background.all(), f"{crop.name} is hidden but its crop shows pixels"
    assert sum(c.visible_pixels > 0 for c in crops) >= len(crops) // 2


def test_hidden_object_crop_sits_where_the_object_projects(rendered: tuple[Realised, Picture, list[Crop]]) -> None:
    realised, picture, crops = rendered
    for crop in crops:
        if crop.visible_pixels == 0 and crop.name in realised.built.actors:
            u0, v0, u1, v1 = crop.window
            p = np.array([realised.built.actors[crop.name].pose.p])
            u, v = picture.project(p)[0]
            assert u0 - 2 <= u <= u1 + 2 and v0 - 2 <= v <= v1 + 2


def test_every_space_gets_a_crop_around_its_box(rendered: tuple[Realised, Picture, list[Crop]]) -> None:
    from pigi_sapien.world.builder import to_sapien
    from pigi_sapien.world.crops import space_crops
    from pigi_sapien.world.sampler import object_geometry

    realised, picture, _ = rendered
    crops = {c.name: c for c in space_crops(realised.built, picture, 64)}
    fridges = [o for o in realised.spec.objects if o.kind == "fridge"]
    expected = {f"{f.name}:{s.name}" for f in fridges for s in object_geometry(f).spaces}
    assert set(crops) == expected and expected
    for fridge in fridges:
        root = to_sapien(fridge.pose).to_transformation_matrix()
        for space in object_geometry(fridge).spaces:
            crop = crops[f"{fridge.name}:{space.name}"]
            u, v = picture.project((root[:3, :3] @ np.array(space.box.center) + root[:3, 3])[None])[0]
            u0, v0, u1, v1 = crop.window
            assert u0 <= u <= u1 and v0 <= v <= v1
            assert crop.image.shape == (64, 64, 3) and crop.image.std() > 5  # the fridge is in it, not a blank
