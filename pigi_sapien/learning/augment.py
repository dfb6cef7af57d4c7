"""Crop augmentation as the paper lists it: random crops, rotations, shifts, warps, colour jitter, blur
and grayscale. PIL and numpy only, and every draw comes from a seed, so the cached views of a crop are
the same on every machine."""

import numpy as np
from PIL import Image, ImageEnhance, ImageFilter

BACKGROUND = (0, 0, 0)  # the crops' background (world.crops.BACKGROUND; a test keeps them equal)


def augment(image: np.ndarray, seed: int) -> np.ndarray:
    """One augmented view of an (S, S, 3) uint8 crop, of the same size."""
    rng = np.random.default_rng(seed)
    size = image.shape[0]
    out = Image.fromarray(image)
    fill = BACKGROUND
    # random crop: a square of 75-100 % of the side, resized back
    side = int(size * rng.uniform(0.75, 1.0))
    u, v = rng.integers(0, size - side + 1, 2)
    out = out.crop((int(u), int(v), int(u) + side, int(v) + side)).resize((size, size), Image.Resampling.BILINEAR)
    # rotation and shift
    out = out.rotate(
        float(rng.uniform(-15, 15)),
        resample=Image.Resampling.BILINEAR,
        translate=(round(rng.uniform(-0.08, 0.08) * size), round(rng.uniform(-0.08, 0.08) * size)),
        fillcolor=fill,
    )
    # warp: move the four corners by up to 8 % of the side
    if rng.random() < 0.5:
        corners = np.array([[0, 0], [size, 0], [size, size], [0, size]], float)
        moved = corners + rng.uniform(-0.08, 0.08, (4, 2)) * size
        out = out.transform(
            (size, size), Image.Transform.QUAD, tuple(moved.ravel()), Image.Resampling.BILINEAR, fillcolor=fill
        )
    # colour jitter
    for enhancer in (ImageEnhance.Brightness, ImageEnhance.Contrast, ImageEnhance.Color):
        out = enhancer(out).enhance(float(rng.uniform(0.7, 1.3)))
    if rng.random() < 0.3:
        out = out.filter(ImageFilter.GaussianBlur(float(rng.uniform(0.3, 1.5))))
    if rng.random() < 0.1:
        out = out.convert("L").convert("RGB")
    return np.asarray(out, np.uint8)


def views(image: np.ndarray, count: int, seed: int) -> list[np.ndarray]:
    """`count` views of a crop: the crop itself, then `count - 1` augmented ones."""
    return [image] + [augment(image, seed * 1000 + i) for i in range(1, count)]
