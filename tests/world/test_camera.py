from pathlib import Path

import numpy as np

from pigi_sapien.config.task import load_task
from pigi_sapien.world.camera import add_camera, look_at, take_picture
from pigi_sapien.world.realise import realise


def test_pictures_without_sapien_s_brdf_table_equal_those_with_it() -> None:
    """`add_camera` gives SAPIEN a table of zeros instead of the BRDF table it would compute (seconds on
    the CPU): no pixel may change, in colour or segmentation."""
    realised = realise(load_task(Path("tasks/two_fridge_in.yaml")), 3)
    built, spec = realised.built, realised.spec.camera
    ours = take_picture(built, add_camera(built, spec))
    sapiens = built.scene.add_camera("sapien_table", spec.width, spec.height, np.deg2rad(spec.fovy_deg), 0.05, 20.0)
    sapiens.entity.set_pose(look_at(np.array(spec.eye), np.array(spec.target)))
    theirs = take_picture(built, sapiens)  # this camera has no table given: SAPIEN computes its own
    assert ours.rgb.std() > 10  # a real picture, not a blank one
    np.testing.assert_array_equal(ours.rgb, theirs.rgb)
    np.testing.assert_array_equal(ours.segmentation, theirs.segmentation)
