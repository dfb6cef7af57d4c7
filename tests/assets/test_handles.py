"""Handles found by part label or by what stands proud of the door around them, on the shared fridges and on
synthetic models written here."""

from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.assets.catalog import CatalogEntry, entry_geometry, find_entry, load_catalog, load_model
from pigi_sapien.assets.geometry import shut_pieces
from pigi_sapien.assets.urdf import Joint, Origin
from pigi_sapien.assets.writer import LinkSpec, ModelSpec, Part, box, write_model
from pigi_sapien.motion.handle_fit import HandleGrasp, fit_handle
from pigi_sapien.motion.model_check import check_model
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


DOOR = 0.02  # the synthetic door's thickness: its outer face is at x = DOOR in its link's frame


def _mini_fridge_with_a_top_bar(root: Path, label_the_handle: bool, handle: list[Part] | None = None) -> CatalogEntry:
    """A mini fridge (0.5 m cube, one door hinged on its left seen from the front) whose handle is a link of
    its own, fixed to the door: a bar 20 mm proud, 20 mm tall and 33 cm long across the door's top (8 cm below
    its edge), nearer the
    hinge than the free edge on the average, its meshes unnamed ("xx") as in some real models; `semantics.txt`
    calls it a handle only if asked. `handle` replaces the bar's parts (door frame: the free edge at
    y = -0.45, the door's outer face at x = DOOR)."""
    wall, depth, width, height, door = 0.015, 0.5, 0.45, 0.5, DOOR
    walls = [
        ((0.0, 0.0, 0.0), (wall, width, height)),  # back
        ((0.0, 0.0, 0.0), (depth, width, wall)),  # bottom
        ((0.0, 0.0, height - wall), (depth, width, height)),  # top
        ((0.0, 0.0, 0.0), (depth, wall, height)),  # sides
        ((0.0, width - wall, 0.0), (depth, width, height)),
    ]
    grey = (0.8, 0.8, 0.8)
    body = LinkSpec(
        "link_0", [Part(f"xx-{i}", box(lo, hi), grey) for i, (lo, hi) in enumerate(walls)], ("heavy", "body")
    )
    # Door frame: origin on the hinge line (y = width) at the body's front face; the free edge at y = -width.
    panel = LinkSpec("link_1", [Part("xx-5", box((0.0, -width + 0.002, 0.002), (door, -0.002, height - 0.002)), grey)])
    panel.semantic = ("hinge", "door")
    parts = handle or [Part("xx-6", box((door, -0.35, 0.40), (door + 0.02, -0.02, 0.42)), grey)]
    bar = LinkSpec("link_2", parts)
    bar.semantic = ("static", "handle") if label_the_handle else None
    joints = [
        Joint("joint_0", "fixed", "base", "link_0"),
        Joint("joint_1", "revolute", "link_0", "link_1", Origin((depth, width, 0.0)), (0.0, 0.0, 1.0), 0.0, 1.9),
        Joint("joint_2", "fixed", "link_1", "link_2"),
    ]
    write_model(ModelSpec("top_bar", "MiniFridge", [body, panel, bar], joints), root / "MiniFridge" / "90001")
    load_catalog.cache_clear()
    return find_entry(root, "MiniFridge/90001")


@pytest.mark.parametrize("label_the_handle", [True, False], ids=["labelled", "unlabelled"])
def test_a_bar_along_the_top_of_the_door_is_a_handle_the_hand_closes_on_from_above(
    tmp_path: Path, label_the_handle: bool
) -> None:
    """Issue 32: a handle link of its own (found by its label) or a bar across the door's top, away from the
    free edge (found by geometry); the fingers close across the bar's 20 mm height, held at its outer half."""
    entry = _mini_fridge_with_a_top_bar(tmp_path, label_the_handle)
    geometry = entry_geometry(entry)
    (door,) = geometry.doors
    assert door.handle_part, door.handle_note
    assert ("part label" if label_the_handle else "away from the free edge") in door.handle_note, door.handle_note
    report = check_model(entry)
    assert report.doors[0].pullable, report.doors[0].grip
    model = load_model(entry.path)
    _, pieces = shut_pieces(model, geometry)
    s = geometry.scale
    front = np.array(geometry.front)
    fit = fit_handle([np.asarray(p.vertices) * s for p in pieces[door.name]], door, front, np.eye(4))
    assert isinstance(fit, HandleGrasp), fit
    fingers = fit.grasp.to_transformation_matrix()[:3, 1]  # Fetch's fingers slide along the gripper's y axis
    assert abs(fingers[2]) > 0.99, f"fingers close along {fingers}, not across the bar"
    assert door.handle_box is not None
    lo, hi = np.array(door.handle_box.lo), np.array(door.handle_box.hi)
    assert abs(2 * fit.closed - (hi[2] - lo[2])) < 0.008, "closed across the bar's height (with play), not along it"
    axis = np.array(door.hinge_axis)

    def from_hinge(point: np.ndarray) -> float:
        offset = point - np.array(door.hinge_point)
        return float(np.linalg.norm(offset - (offset @ axis) * axis))

    assert from_hinge(np.array(door.handle)) > from_hinge((lo + hi) / 2), "held at the bar's half nearer the free edge"


def test_a_bar_on_a_wide_mounting_plate_is_held_beyond_the_plate(tmp_path: Path) -> None:
    """Issue 32: a vertical bar (20 mm wide, 30 mm proud) on a mounting plate 85 mm wide and 8 mm thick, near the
    free edge: at the door the plate is too wide for the open hand in either direction, so the fingertips are
    held beyond the plate, across the bar."""
    grey = (0.8, 0.8, 0.8)
    plate = Part("xx-6", box((DOOR, -0.43, 0.10), (DOOR + 0.008, -0.345, 0.40)), grey)
    bar = Part("xx-7", box((DOOR + 0.008, -0.3975, 0.12), (DOOR + 0.038, -0.3775, 0.38)), grey)
    entry = _mini_fridge_with_a_top_bar(tmp_path, True, [plate, bar])
    geometry = entry_geometry(entry)
    (door,) = geometry.doors
    assert door.handle_part, door.handle_note
    model = load_model(entry.path)
    _, pieces = shut_pieces(model, geometry)
    front = np.array(geometry.front)
    fit = fit_handle([np.asarray(p.vertices) * geometry.scale for p in pieces[door.name]], door, front, np.eye(4))
    assert isinstance(fit, HandleGrasp), fit
    s = geometry.scale
    assert abs(2 * fit.closed - 0.020 * s) < 0.008, f"closed to {2000 * fit.closed:.0f} mm, not across the bar"
    grasp = fit.grasp.to_transformation_matrix()
    assert abs(grasp[:3, 1] @ np.array([0.0, 0.0, 1.0])) < 0.01, "the fingers close across the vertical bar"
    assert check_model(entry).doors[0].pullable


def test_a_handle_too_wide_everywhere_says_how_wide(tmp_path: Path) -> None:
    """A block 12 cm wide and 30 cm tall, 30 mm proud, has no side the open hand spans: the report gives its width."""
    grey = (0.8, 0.8, 0.8)
    block = Part("xx-6", box((DOOR, -0.44, 0.10), (DOOR + 0.03, -0.32, 0.40)), grey)
    entry = _mini_fridge_with_a_top_bar(tmp_path, True, [block])
    report = check_model(entry)
    (door,) = report.doors
    assert not door.pullable
    assert door.grip.startswith("handle too wide for the fingers ("), door.grip
