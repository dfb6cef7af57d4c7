"""Pretrained crop features, cached on disk by content so that epochs (and later runs) never rerun the
image encoder. One file per scene: (objects, views, 1280) float16, view 0 the crop itself and views
1.. augmented ones (fixed seeds), under `cache_dir()/features/`.

The scene's key is the caller's content hash of what the crops were rendered from (`data.images` uses
the spec's hash), so a changed scene or renderer never meets stale features.
"""

import hashlib
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from pigi_sapien.learning.augment import views
from pigi_sapien.learning.encoders import IMAGE_ENCODER, IMAGE_INPUT, encode_images
from pigi_sapien.paths import cache_dir

AUGMENT_VERSION = 1  # bump when `augment` changes: cached views are then recomputed


def features_path(key: str, count: int) -> Path:
    return cache_dir() / "features" / f"{IMAGE_ENCODER}-{IMAGE_INPUT}-aug{AUGMENT_VERSION}" / f"{key}-v{count}.npz"


def _view_seed(key: str, name: str) -> int:
    return int.from_bytes(hashlib.sha256(f"{key}/{name}".encode()).digest()[:4], "little")


def crop_features(key: str, crops: Mapping[str, Path], count: int, store: bool = True) -> dict[str, np.ndarray]:
    """Object name -> (count, 1280) float32 features of its crop's views, computed once per scene (`store`
    False: computed now, past the cache, as for a scene never seen)."""
    path = features_path(key, count)
    names = sorted(crops)
    if store and path.is_file():
        with np.load(path) as stored:
            if list(stored["names"]) == names:
                return {n: stored["features"][i].astype(np.float32) for i, n in enumerate(names)}
    from PIL import Image

    images = []
    for name in names:
        crop = np.asarray(Image.open(crops[name]).convert("RGB"), np.uint8)
        images.extend(views(crop, count, _view_seed(key, name)))
    encoded = encode_images(images).reshape(len(names), count, -1)
    if not store:  # the same float16 rounding as a stored entry, so scores do not depend on the cache
        return {n: encoded[i].astype(np.float16).astype(np.float32) for i, n in enumerate(names)}
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = path.with_name(f".{path.stem}.tmp-{os.getpid()}.npz")
    np.savez(staging, names=np.array(names), features=encoded.astype(np.float16))
    os.replace(staging, path)
    return {n: encoded[i].astype(np.float16).astype(np.float32) for i, n in enumerate(names)}
