"""Mini and full-size fridges from their proportions, at plausible real sizes."""

import numpy as np
import pytest

from pigi_sapien.assets.catalog import entry_geometry
from pigi_sapien.assets.fridge_size import PRIORS, classify, roomier
from tests.assets.test_spaces import REAL_FRIDGES, fridge_entry


def test_fridge_classes_from_proportions() -> None:
    tall = classify(np.array([0.64, 0.70, 1.86]))  # narrow and tall: a full-size fridge
    cube = classify(np.array([1.0, 1.05, 1.5]))
    assert tall[0] == "full" and PRIORS["full"].heights[0] <= 1.86 * tall[1] <= PRIORS["full"].heights[1]
    assert cube[0] == "mini" and PRIORS["mini"].heights[0] <= 1.5 * cube[1] <= PRIORS["mini"].heights[1]
    # Too small a compartment: scaled up until it takes the food and the hand, within the class's heights.
    assert roomier(0.5, 0.5, "mini", (0.10, 0.3)) == pytest.approx(0.5 * 1.6 * 1.02)
    assert roomier(0.5, 0.9, "mini", (0.10, 0.3)) == pytest.approx(0.5 * 0.95 / 0.9)
    assert roomier(0.5, 0.6, "mini", (0.20, 0.3)) is None


@pytest.mark.parametrize("key", REAL_FRIDGES)
def test_real_fridges_have_a_plausible_size(key: str) -> None:
    geometry = entry_geometry(fridge_entry(key))
    low, high = PRIORS[geometry.fridge_class].heights  # type: ignore[index]
    assert low - 1e-6 <= geometry.bounds.size[2] <= high + 1e-6
    room = max(min(s.box.size[:2]) for s in geometry.spaces)
    assert room >= 0.16 or geometry.bounds.size[2] >= high - 1e-6
