"""Compartments from the collision pieces, on every shared real fridge and every generated one."""

import numpy as np
import pytest
import trimesh

from pigi_sapien.assets import cavities
from pigi_sapien.assets.catalog import CatalogEntry, entry_geometry, find_entry, load_catalog, load_model
from pigi_sapien.assets.geometry import shut_pieces
from pigi_sapien.assets.spaces import MARGIN, behind_doors, free_share
from pigi_sapien.paths import PARTNET_ASSETS_DIR, shared_partnet_dir

SHARED = shared_partnet_dir()
REAL_FRIDGES = sorted(e.key for e in load_catalog(SHARED) if e.kind == "fridge") if SHARED else []
GENERATED_FRIDGES = sorted(e.key for e in load_catalog(PARTNET_ASSETS_DIR) if e.kind == "fridge")


def fridge_entry(key: str) -> CatalogEntry:
    root = PARTNET_ASSETS_DIR if key in GENERATED_FRIDGES else SHARED
    if root is None:
        pytest.skip("../shared/partnet_mobility is not present")
    return find_entry(root, key)


def _pieces(entry: CatalogEntry) -> tuple[list[trimesh.Trimesh], dict[str, list[trimesh.Trimesh]]]:
    return shut_pieces(load_model(entry.path), entry_geometry(entry))


@pytest.mark.parametrize("key", REAL_FRIDGES + GENERATED_FRIDGES)
def test_every_space_is_free_of_the_collision_pieces(key: str) -> None:
    """0% of a space's sample points inside the body's pieces, or the shut doors'."""
    entry = fridge_entry(key)
    geometry = entry_geometry(entry)
    body, doors = _pieces(entry)
    assert geometry.spaces, "a fridge must have a compartment"
    for space in geometry.spaces:
        lo, hi = np.array(space.box.lo) / geometry.scale, np.array(space.box.hi) / geometry.scale
        assert free_share(lo, hi, body) == 1.0, f"{space.name} overlaps the body"
        assert free_share(lo, hi, [p for ps in doors.values() for p in ps]) == 1.0, f"{space.name} overlaps a door"
        assert space.doors and set(space.doors) <= {d.name for d in geometry.doors}
    # Spaces do not overlap one another.
    boxes = [s.box for s in geometry.spaces]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert a.iou(b) == 0.0


@pytest.mark.parametrize("key", REAL_FRIDGES + GENERATED_FRIDGES)
def test_food_rests_on_the_floor_of_every_space(key: str) -> None:
    """Straight under (almost) every point of a space's floor a body piece's top lies within its margin and
    a millimetre: food put down there does not fall. Rays are cast on the pieces' meshes (floors can be
    far thinner than a millimetre: MiniFridge/10849's is 0.14 mm)."""
    entry = fridge_entry(key)
    geometry = entry_geometry(entry)
    body, _ = _pieces(entry)
    s = geometry.scale
    rng = np.random.default_rng(0)
    for space in geometry.spaces:
        lo, hi = np.array(space.box.lo) / s, np.array(space.box.hi) / s
        origins = np.c_[rng.uniform(lo[:2], hi[:2], size=(100, 2)), np.full(100, lo[2])]
        below = [p for p in body if lo[2] - 0.05 / s < p.bounds[1][2] <= lo[2]]
        assert below, f"{space.name}: nothing under its floor"
        points, rays, _ = trimesh.util.concatenate(below).ray.intersects_location(
            origins, np.tile([0.0, 0.0, -1.0], (100, 1))
        )
        held = np.unique(rays[points[:, 2] >= lo[2] - (MARGIN + 0.001) / s])
        assert len(held) >= 98, f"{space.name}: {100 - len(held)}% of its floor is over nothing"


def test_stacked_and_side_by_side_doors_front_their_own_compartments() -> None:
    stacked = entry_geometry(fridge_entry("Fridge/fridge_05"))  # freezer door over fridge door, a divider between
    by_door = {d: [s.box for s in stacked.spaces if d in s.doors] for d in ("door1", "door2")}
    assert all(by_door.values()) and all(len(s.doors) == 1 for s in stacked.spaces)
    top, bottom = (max(b.hi[2] for b in by_door[d]) for d in ("door1", "door2"))
    assert top > bottom  # door1 is the upper one
    side = entry_geometry(fridge_entry("Fridge/11299"))  # two doors side by side over one cavity
    assert sorted(d for s in side.spaces for d in s.doors) == ["door1", "door2"]


def test_no_compartment_behind_a_door_with_no_floor_behind_it() -> None:
    """Fridge/11846 models no partition between its freezer and its fridge: behind the upper door there
    is only the top of one tall cavity, where food would fall to the bottom. Its one compartment is the
    cavity's, behind the lower door."""
    geometry = entry_geometry(fridge_entry("Fridge/11846"))
    assert [s.doors for s in geometry.spaces] == [("door2",)]
    assert geometry.spaces[0].box.size[2] > 0.8
    assert any("behind door1" in n and "rests on the body" in n for n in geometry.space_notes), geometry.space_notes


def test_behind_doors_splits_a_box_between_neighbouring_doors() -> None:
    lo, hi = np.zeros(3), np.array([0.4, 0.6, 0.5])
    doors = {"left": (np.array([-0.1, -0.01, 0.0]), np.array([0.45, 0.32, 0.5]))}
    doors["right"] = (np.array([-0.1, 0.28, 0.0]), np.array([0.45, 0.61, 0.5]))
    parts = behind_doors(lo, hi, doors, np.array([1.0, 0.0, 0.0]))
    assert parts["left"][1][1] == pytest.approx(0.30) and parts["right"][0][1] == pytest.approx(0.30)
    assert parts["left"][0][1] == 0.0 and parts["right"][1][1] == 0.6


def test_interior_keeps_a_cavity_shut_by_a_door_with_a_gap() -> None:
    """A box open at the front, closed by a door standing one cell off it: the gap does not let the
    outside in, so the cavity is interior; a box with its front missing has none."""
    occupied = np.zeros((12, 12, 12), dtype=bool)
    occupied[2:10, 2:10, 2:10] = True
    occupied[3:10, 3:9, 3:9] = False  # hollow, open at x = 9
    assert not cavities.interior(occupied).any()
    occupied[10:11, 1:11, 1:11] = True  # a door one cell in front of the opening
    inner = cavities.interior(occupied)
    assert inner[3:9, 3:9, 3:9].all()


def test_a_panel_or_lip_in_front_of_a_compartment_lowers_its_opening() -> None:
    """MiniFridge/11231 has a 55 mm lip along its compartments' front; Fridge/10905's space6 is closed
    in front by a panel of the body (a drawer front): no way in at all. Generated fridges are open."""
    lipped = entry_geometry(fridge_entry("MiniFridge/11231"))
    for space in lipped.spaces:
        assert 0.04 < space.box.size[2] - space.opening < 0.08
    drawer = next(s for s in entry_geometry(fridge_entry("Fridge/10905")).spaces if s.name == "space6")
    assert drawer.opening < 0.02 and drawer.reach_height < 0.02
    for key in GENERATED_FRIDGES:
        assert all(s.opening == pytest.approx(s.box.size[2]) for s in entry_geometry(fridge_entry(key)).spaces)
