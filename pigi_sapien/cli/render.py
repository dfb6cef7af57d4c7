"""`pigi render`: a sampled scene's picture, segmentation, per-object crops and spec."""

import json
import logging
from pathlib import Path

import numpy as np
from PIL import Image

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.output_dir import atomic_output_dir
from pigi_sapien.world.camera import add_camera, take_picture
from pigi_sapien.world.crops import object_crops, segmentation_image
from pigi_sapien.world.realise import realise

log = logging.getLogger(__name__)


def render_scene(config: TaskConfig, seed: int, out: Path) -> dict[str, object]:
    """Write scene.png, segmentation.png, crops/*.png, segments.json and spec.json into `out`.

    Everything is written to a temporary folder beside `out` and moved in at the end, so a failed
    run leaves an existing `out` untouched.
    """
    realised = realise(config, seed)
    built, spec = realised.built, realised.spec
    camera = add_camera(built, spec.camera)
    picture = take_picture(built, camera)
    crops = object_crops(built, picture, spec.camera.crop_size)
    with atomic_output_dir(out) as tmp:
        Image.fromarray(picture.rgb).save(tmp / "scene.png")
        Image.fromarray(segmentation_image(built, picture)).save(tmp / "segmentation.png")
        np.save(tmp / "segmentation.npy", picture.segmentation.astype(np.int32))
        (tmp / "crops").mkdir()
        for crop in crops:
            Image.fromarray(crop.image).save(tmp / "crops" / f"{crop.name.replace(':', '__')}.png")
        segments = {
            name: {
                "ids": ids,
                "visible_pixels": next(c.visible_pixels for c in crops if c.name == name),
                "window": next(c.window for c in crops if c.name == name),
            }
            for name, ids in built.segment_ids().items()
        }
        (tmp / "segments.json").write_text(json.dumps(segments, indent=1) + "\n")
        (tmp / "spec.json").write_text(spec.to_json() + "\n")
    summary = {
        "out": str(out),
        "objects": len(spec.objects),
        "crops": len(crops),
        "visible": sum(c.visible_pixels > 0 for c in crops),
        "resampled": len(realised.rejections),
        "goal": f"{spec.goal.kind}({spec.goal.object}{', ' + spec.goal.target if spec.goal.target else ''})",
    }
    log.info("rendered %s", summary)
    return summary
