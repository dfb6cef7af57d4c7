"""`pigi render`: a sampled scene's picture, segmentation, per-object crops and spec."""

import json
import logging
from pathlib import Path

import numpy as np
from PIL import Image

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.world.camera import add_camera, take_picture
from pigi_sapien.world.crops import object_crops, segmentation_image, space_crops
from pigi_sapien.world.realise import realise

log = logging.getLogger(__name__)


def render_scene(config: TaskConfig, seed: int, out: Path) -> dict[str, object]:
    """Write scene.png, segmentation.png, crops/*.png, segments.json and spec.json into the folder `out`
    (the CLI passes an `OutputFolder`'s staging folder, swapped into place once everything is written)."""
    realised = realise(config, seed)
    built, spec = realised.built, realised.spec
    camera = add_camera(built, spec.camera)
    picture = take_picture(built, camera)
    crops = object_crops(built, picture, spec.camera.crop_size) + space_crops(built, picture, spec.camera.crop_size)
    Image.fromarray(picture.rgb).save(out / "scene.png")
    Image.fromarray(segmentation_image(built, picture)).save(out / "segmentation.png")
    np.save(out / "segmentation.npy", picture.segmentation.astype(np.int32))
    (out / "crops").mkdir()
    for crop in crops:
        Image.fromarray(crop.image).save(out / "crops" / f"{crop.name.replace(':', '__')}.png")
    ids = built.segment_ids()  # a compartment is air: no segment of its own, its crop is the picture there
    segments = {
        c.name: {"ids": ids.get(c.name, []), "visible_pixels": c.visible_pixels, "window": c.window} for c in crops
    }
    (out / "segments.json").write_text(json.dumps(segments, indent=1) + "\n")
    (out / "spec.json").write_text(spec.to_json() + "\n")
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
