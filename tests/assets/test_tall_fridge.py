"""A tall fridge has a compartment on every level (issue 32: a real 1.83 m two-door fridge was reported "no
compartment a food item fits in"). The model is written here in the PartNet-Mobility layout: 1.83 m tall,
four shelves, two doors meeting in the middle with bins on their inner faces."""

from pathlib import Path

import numpy as np

from pigi_sapien.assets.catalog import find_entry, load_catalog
from pigi_sapien.assets.urdf import Joint, Origin
from pigi_sapien.assets.writer import LinkSpec, ModelSpec, Part, box, write_model
from pigi_sapien.motion.model_check import check_model

Corner = tuple[float, float, float]
SHELVES = (0.45, 0.8, 1.15, 1.5)  # metres, model units (the check rescales the model a little)


def write_tall_fridge(root: Path, door_top: float = 1.828, partition: float | None = None) -> str:
    """The fridge, with doors reaching `door_top` (model units above its base) and, if asked, a partition
    reaching the doors at height `partition`."""
    wall, depth, width, height, door = 0.03, 0.7, 0.8, 1.83, 0.05
    grey = (0.9, 0.9, 0.9)
    walls: list[tuple[Corner, Corner]] = [
        ((0, 0, 0), (wall, width, height)),
        ((0, 0, 0), (depth, width, 0.1)),  # a plinth-high floor
        ((0, 0, height - wall), (depth, width, height)),
        ((0, 0, 0), (depth, wall, height)),
        ((0, width - wall, 0), (depth, width, height)),
    ]
    walls += [((wall, wall, z - 0.008), (depth - 0.04, width - wall, z + 0.008)) for z in SHELVES]
    if partition is not None:
        walls.append(((wall, wall, partition - 0.008), (depth, width - wall, partition + 0.008)))
    body = LinkSpec("link_0", [Part(f"shelf-{i}", box(lo, hi), grey) for i, (lo, hi) in enumerate(walls)])
    body.semantic = ("heavy", "body")
    half = width / 2
    doors = []
    for k, (y0, y1, sign) in enumerate([(-half + 0.002, -0.002, 1.0), (0.002, half - 0.002, -1.0)], start=1):
        inner = (y0 + 0.028, y1 - 0.028)
        parts = [Part(f"door-{10 * k}", box((0, y0, 0.1), (door, y1, door_top)), grey)]
        bar = (y0 + 0.028, y0 + 0.048) if sign > 0 else (y1 - 0.048, y1 - 0.028)
        parts.append(Part(f"handle-{10 * k + 1}", box((door, bar[0], 0.8), (door + 0.04, bar[1], 1.2)), grey))
        for i, z in enumerate((0.5, 0.9, 1.3)):  # a door bin's floor on the inner face
            parts.append(Part(f"bin-{10 * k + 2 + i}", box((-0.1, inner[0], z), (0, inner[1], z + 0.01)), grey))
        doors.append(LinkSpec(f"link_{k}", parts, ("hinge", "door")))
    joints = [
        Joint("joint_0", "fixed", "base", "link_0"),
        Joint("joint_1", "revolute", "link_0", "link_1", Origin((depth, width, 0.0)), (0.0, 0.0, 1.0), 0.0, 1.9),
        Joint("joint_2", "revolute", "link_0", "link_2", Origin((depth, 0.0, 0.0)), (0.0, 0.0, -1.0), 0.0, 1.9),
    ]
    write_model(ModelSpec("tall", "Refrigerator", [body, *doors], joints), root / "Refrigerator" / "90003")
    load_catalog.cache_clear()
    return "Refrigerator/90003"


def test_a_tall_fridge_has_a_compartment_on_every_level_behind_each_door(tmp_path: Path) -> None:
    report = check_model(find_entry(tmp_path, write_tall_fridge(tmp_path)))
    assert report.plannable, report.verdict
    levels = len(SHELVES) + 1
    assert len(report.spaces) == 2 * levels, [s.name for s in report.spaces]
    for door in ("door1", "door2"):
        floors = sorted(s.floor for s in report.spaces if s.doors == (door,))
        assert len(floors) == levels and np.all(np.diff(floors) > 0.2), floors  # one per level, levels apart
    assert all(s.hand and s.free > 0.999 for s in report.spaces)


def test_a_level_too_low_for_food_is_reported_with_its_height(tmp_path: Path) -> None:
    """A partition 4 cm under the ceiling, reaching the doors, leaves a level no food item fits in: the check
    says which level and why, and the other levels keep their compartments."""
    report = check_model(find_entry(tmp_path, write_tall_fridge(tmp_path, partition=1.76)))
    assert report.plannable, report.verdict
    assert len(report.spaces) == 2 * len(SHELVES) + 2, [s.name for s in report.spaces]
    low = [n for n in report.not_spaces if "too small for food" in n]
    assert low, report.not_spaces
    bottom, top = (float(v) for v in low[0].split()[1].split("-"))  # "level 1.68-1.71 m (...)"
    assert 1.6 < bottom < top < 1.75 and top - bottom < 0.07, low


def test_doors_short_of_the_top_leave_nothing_enclosed_and_say_so(tmp_path: Path) -> None:
    """Doors ending 8 cm below the top let the outside into the whole cavity: no compartment, and the check
    says the outside reaches in rather than that the inside is filled."""
    report = check_model(find_entry(tmp_path, write_tall_fridge(tmp_path, door_top=1.75)))
    assert report.verdict == "no compartment a food item fits in"
    assert any("the outside reaches in" in n for n in report.not_spaces), report.not_spaces
