"""Handles found by part label or by what stands proud of the door around them, on the shared fridges."""

import numpy as np
import pytest

from pigi_sapien.assets.catalog import entry_geometry
from tests.assets.test_spaces import REAL_FRIDGES, fridge_entry


@pytest.mark.parametrize("key", REAL_FRIDGES)
def test_handles_are_found_or_the_door_is_reported(key: str) -> None:
    geometry = entry_geometry(fridge_entry(key))
    for door in geometry.doors:
        assert door.handle_note
        if door.handle_part:
            assert door.handle_box is not None
            proud = door.handle_box.size[np.abs(np.array(geometry.front)) > 0.5][0]
            assert proud >= 0.008, door.handle_note
        else:
            assert "no grip" in door.handle_note or "no handle" in door.handle_note
