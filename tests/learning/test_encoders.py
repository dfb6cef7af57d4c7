"""The pretrained encoders load offline from their wheels and give the documented feature sizes."""

from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.errors import PigiError
from pigi_sapien.learning import augment, features
from pigi_sapien.learning.encoders import (
    IMAGE_FEATURES,
    TEXT_FEATURES,
    _pretrained_image_model,
    encode_images,
    vocabulary_features,
)
from pigi_sapien.learning.phrases import VOCABULARY
from pigi_sapien.world.crops import BACKGROUND
from tests.learning.helpers import tiny_clip


def _crop(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    image = np.zeros((96, 96, 3), np.uint8)
    image[20:70, 30:80] = rng.integers(0, 256, 3)
    return image


def test_image_features_are_deterministic_and_tell_crops_apart() -> None:
    a, b = _crop(0), _crop(1)
    out = encode_images([a, b, a])
    assert out.shape == (3, IMAGE_FEATURES) and out.dtype == np.float32
    assert np.array_equal(out[0], out[2]) and not np.allclose(out[0], out[1])


def test_folded_batch_norms_give_the_pretrained_network_s_features(monkeypatch: pytest.MonkeyPatch) -> None:
    """The encoder folds batch norm into the convolutions for speed; the pretrained network as shipped, run
    unchanged on the same crops, is the reference."""
    import torch

    from pigi_sapien.learning import encoders

    crops = [_crop(seed) for seed in range(4)]
    folded = encode_images(crops)
    reference = _pretrained_image_model()
    assert any(isinstance(m, torch.nn.BatchNorm2d) for m in reference.modules())
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in encoders._image_model().modules())
    monkeypatch.setattr(encoders, "_image_model", lambda: reference)
    unfolded = encode_images(crops)
    assert np.allclose(folded, unfolded, atol=1e-4, rtol=1e-4)
    assert float(np.abs(unfolded).max()) > 1.0  # features of real size, not near zero


def test_phrase_features_cover_the_vocabulary() -> None:
    text = vocabulary_features()
    assert tuple(text.shape) == (len(VOCABULARY), TEXT_FEATURES)
    pick, place, door = (text[VOCABULARY.index(w)] for w in ("pick", "place", "Door"))
    cos = lambda x, y: float(x @ y / (x.norm() * y.norm()))  # noqa: E731
    assert cos(pick, place) > cos(pick, door)  # the sentence encoder knows what the phrases mean


def test_augmented_views_are_seeded_and_the_first_is_the_crop() -> None:
    crop = _crop(2)
    views = augment.views(crop, 4, seed=7)
    assert views[0] is crop and all(v.shape == crop.shape for v in views)
    assert all(not np.array_equal(v, crop) for v in views[1:])
    assert all(np.array_equal(x, y) for x, y in zip(views, augment.views(crop, 4, seed=7), strict=True))
    assert augment.BACKGROUND == BACKGROUND


def test_crop_features_are_cached_by_key(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from PIL import Image

    monkeypatch.setenv("PIGI_CACHE_DIR", str(tmp_path / "cache"))
    crops = {}
    for i, name in enumerate(("tomato1", "fridge1:door1")):
        crops[name] = tmp_path / f"{i}.png"
        Image.fromarray(_crop(i)).save(crops[name])
    first = features.crop_features("scene-a", crops, 3)
    path = features.features_path("scene-a", 3)
    stamp = path.stat().st_mtime_ns
    again = features.crop_features("scene-a", crops, 3)
    assert path.stat().st_mtime_ns == stamp
    assert set(first) == set(crops) and first["tomato1"].shape == (3, IMAGE_FEATURES)
    assert all(np.array_equal(first[n], again[n]) for n in first)


def test_clip_text_backend_reads_a_local_checkpoint(tmp_path: Path) -> None:
    folder = tiny_clip(tmp_path / "clip")
    text = vocabulary_features("clip", str(folder))
    assert tuple(text.shape) == (len(VOCABULARY), 16)
    assert len({tuple(row.tolist()) for row in text}) == len(VOCABULARY)  # every phrase its own features
    assert np.array_equal(text.numpy(), vocabulary_features("clip", str(folder)).numpy())


def test_a_folder_without_clip_is_one_clear_error(tmp_path: Path) -> None:
    with pytest.raises(PigiError, match="not a local CLIP checkpoint"):
        vocabulary_features("clip", str(tmp_path))
    with pytest.raises(PigiError, match="needs clip"):
        vocabulary_features("clip", None)
