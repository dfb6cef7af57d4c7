"""A problem's pictures, derived from its `spec.json`: the scene image and one crop per object, rendered
deterministically and cached by the spec's content, so a dataset on disk stays JSON only.

    images = problem_images(spec_json)   # renders once; later calls (and other processes) reuse it
    images.scene, images.crops["fridge1:door1"]
"""

import hashlib
import json
import os
import shutil
import tempfile
import weakref
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

from pigi_sapien.paths import cache_dir

RENDER_VERSION = 2  # bump when rendering changes: old cache entries are then ignored


@dataclass(frozen=True)
class ProblemImages:
    folder: Path
    scene: Path
    crops: dict[str, Path]  # object name -> crop PNG
    windows: dict[str, tuple[float, float, float, float]]  # object name -> crop window / picture size (0..1)


@dataclass(frozen=True)
class SpecScene:
    """A scene as a learned scorer sees it (`planning.scorers.SceneView`): its crops, rendered on first use."""

    spec_json: str

    @property
    def key(self) -> str:
        return images_folder(self.spec_json).name

    def crops(self) -> dict[str, Path]:
        return problem_images(self.spec_json).crops

    def windows(self) -> dict[str, tuple[float, float, float, float]]:
        return problem_images(self.spec_json).windows


@dataclass
class FreshScene:
    """A scene seen for the first time (`planning.scorers.SceneView`): its crops rendered into a private
    folder and encoded past the disk caches (`cached` False), so that an evaluation charges a learned
    planner the render and encode a new scene costs, however often the same scene was seen before."""

    spec_json: str
    cached: ClassVar[bool] = False
    _images: ProblemImages | None = field(default=None, repr=False)

    @property
    def key(self) -> str:
        return images_folder(self.spec_json).name

    def _loaded(self) -> ProblemImages:
        if self._images is None:
            folder = Path(tempfile.mkdtemp(prefix="pigi-scene-"))
            weakref.finalize(self, shutil.rmtree, folder, True)
            _render(self.spec_json, folder / "scene")
            self._images = _read(folder / "scene")
        return self._images

    def crops(self) -> dict[str, Path]:
        return self._loaded().crops

    def windows(self) -> dict[str, tuple[float, float, float, float]]:
        return self._loaded().windows


def images_folder(spec_json: str) -> Path:
    key = hashlib.sha256(f"{RENDER_VERSION}\n{spec_json.strip()}".encode()).hexdigest()[:20]
    return cache_dir() / "scenes" / key


def problem_images(spec_json: str) -> ProblemImages:
    folder = images_folder(spec_json)
    if not (folder / "segments.json").is_file():
        _render(spec_json, folder)
    return _read(folder)


def _read(folder: Path) -> ProblemImages:
    from PIL import Image

    segments = json.loads((folder / "segments.json").read_text())
    crops = {name: folder / "crops" / f"{name.replace(':', '__')}.png" for name in segments}
    with Image.open(folder / "scene.png") as picture:
        w, h = picture.size
    windows = {name: _normalised(s["window"], w, h) for name, s in segments.items()}
    return ProblemImages(folder, folder / "scene.png", crops, windows)


def _normalised(window: list[int], w: int, h: int) -> tuple[float, float, float, float]:
    u0, v0, u1, v1 = window
    return (u0 / w, v0 / h, u1 / w, v1 / h)


def _render(spec_json: str, folder: Path) -> None:
    """Render into a staging folder and rename it into place (another process may race: either wins)."""
    from PIL import Image

    from pigi_sapien.world.builder import build_scene
    from pigi_sapien.world.camera import add_camera, take_picture
    from pigi_sapien.world.crops import object_crops, space_crops
    from pigi_sapien.world.spec import SceneSpec

    spec = SceneSpec.from_json(spec_json)
    built = build_scene(spec)
    picture = take_picture(built, add_camera(built, spec.camera))
    crops = object_crops(built, picture, spec.camera.crop_size) + space_crops(built, picture, spec.camera.crop_size)
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = folder.with_name(f".{folder.name}.tmp-{os.getpid()}")
    shutil.rmtree(staging, ignore_errors=True)
    (staging / "crops").mkdir(parents=True)
    Image.fromarray(picture.rgb).save(staging / "scene.png")
    for crop in crops:
        Image.fromarray(crop.image).save(staging / "crops" / f"{crop.name.replace(':', '__')}.png")
    segments = {c.name: {"visible_pixels": c.visible_pixels, "window": c.window} for c in crops}
    (staging / "segments.json").write_text(json.dumps(segments, indent=1, sort_keys=True) + "\n")
    try:
        os.rename(staging, folder)
    except OSError:  # another process put it there first
        shutil.rmtree(staging, ignore_errors=True)
