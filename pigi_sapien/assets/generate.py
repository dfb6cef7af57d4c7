"""The project's own models, generated deterministically in the PartNet-Mobility layout.

`pigi assets generate` rewrites `partnet_assets/` from this file: 9 fridges (1-3 doors, hinges left or
right, varied size, colour and handle), 11 foods, 10 tables (0.5-0.9 m) and 5 hinged staplers, plus
`catalog.json` with each model's kind and split. All sizes are metres (catalog size rule "none").
"""

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from pigi_sapien.assets.urdf import Joint, Origin
from pigi_sapien.assets.writer import Color, LinkSpec, ModelSpec, Part, box, write_model

WALL = 0.018
DOOR = 0.022
# The shelf stops this far behind the front, as glass shelves do: the level above rests on the shelf
# (`assets/spaces.py`), so a shelf set far back would leave its front part a gap food falls through.
SHELF_GAP = 0.015
COLORS: dict[str, Color] = {
    "white": (0.92, 0.92, 0.9),
    "silver": (0.7, 0.72, 0.75),
    "red": (0.75, 0.12, 0.1),
    "blue": (0.15, 0.3, 0.7),
    "cream": (0.93, 0.87, 0.7),
    "black": (0.12, 0.12, 0.13),
    "mint": (0.55, 0.85, 0.7),
    "yellow": (0.95, 0.8, 0.2),
    "grey": (0.4, 0.4, 0.42),
}


@dataclass(frozen=True)
class FridgeParams:
    width: float  # along y
    depth: float  # along x (front is +x)
    height: float
    layout: str  # "single", "side_by_side", "stacked", "freezer_top_pair"
    hinge: str  # "left" or "right" (seen from the front), for single doors and the stacked pair
    color: str
    handle: str  # "bar" or "knob"
    handle_color: str
    open_limit: float


FRIDGES = [
    FridgeParams(0.40, 0.38, 0.50, "single", "left", "white", "bar", "silver", 2.0),
    FridgeParams(0.36, 0.36, 0.46, "single", "right", "red", "bar", "black", 1.9),
    FridgeParams(0.46, 0.40, 0.56, "single", "right", "silver", "knob", "black", 2.2),
    FridgeParams(0.48, 0.40, 0.52, "side_by_side", "left", "blue", "bar", "silver", 2.0),
    FridgeParams(0.42, 0.38, 0.60, "stacked", "left", "cream", "bar", "grey", 1.8),
    FridgeParams(0.50, 0.42, 0.62, "freezer_top_pair", "left", "black", "bar", "silver", 1.7),
    FridgeParams(0.38, 0.37, 0.48, "single", "left", "mint", "knob", "white", 2.1),
    FridgeParams(0.44, 0.39, 0.58, "stacked", "right", "yellow", "bar", "black", 1.9),
    FridgeParams(0.50, 0.41, 0.54, "side_by_side", "right", "grey", "knob", "white", 2.0),
]


def _handle_part(door_lo: np.ndarray, door_hi: np.ndarray, free_y: float, style: str, color: str, i: int) -> Part:
    """A handle on the door's outer face (+x), near the free edge."""
    inset = 0.03 if free_y > (door_lo[1] + door_hi[1]) / 2 else -0.03
    y = free_y - inset
    zc = (door_lo[2] + door_hi[2]) / 2
    x0 = door_hi[0]
    if style == "bar":
        half = min(0.09, (door_hi[2] - door_lo[2]) * 0.3)
        mesh = box((x0, y - 0.008, zc - half), (x0 + 0.03, y + 0.008, zc + half))
    else:
        mesh = box((x0, y - 0.015, zc - 0.015), (x0 + 0.03, y + 0.015, zc + 0.015))
    return Part(f"handle-{i}", mesh, COLORS[color])


def fridge_spec(name: str, p: FridgeParams) -> ModelSpec:
    w, d, h = p.width, p.depth, p.height
    x0, x1, y0, y1 = -d / 2, d / 2, -w / 2, w / 2
    color = COLORS[p.color]
    walls = [
        ("back", (x0, y0, 0.0), (x0 + WALL, y1, h)),
        ("left_wall", (x0, y0, 0.0), (x1, y0 + WALL, h)),
        ("right_wall", (x0, y1 - WALL, 0.0), (x1, y1, h)),
        ("bottom", (x0, y0, 0.0), (x1, y1, WALL)),
        ("top", (x0, y0, h - WALL), (x1, y1, h)),
    ]
    # Door openings as (y range, z range, hinge side "left" = low y seen from the front at +x).
    # Seen from the front (looking along -x), "left" is +y.
    mid_z, mid_y = h * 0.62, 0.0
    if p.layout == "single":
        doors = [((y0, y1), (0.0, h), p.hinge)]
    elif p.layout == "side_by_side":
        doors = [((mid_y, y1), (0.0, h), "left"), ((y0, mid_y), (0.0, h), "right")]
    elif p.layout == "stacked":
        doors = [((y0, y1), (mid_z, h), p.hinge), ((y0, y1), (0.0, mid_z), p.hinge)]
        walls.append(("divider", (x0, y0, mid_z - WALL / 2), (x1, y1, mid_z + WALL / 2)))
    else:  # freezer on top, a pair below
        doors = [
            ((y0, y1), (mid_z, h), p.hinge),
            ((mid_y, y1), (0.0, mid_z), "left"),
            ((y0, mid_y), (0.0, mid_z), "right"),
        ]
        walls.append(("divider", (x0, y0, mid_z - WALL / 2), (x1, y1, mid_z + WALL / 2)))
    if p.layout in ("single", "side_by_side"):
        walls.append(("shelf", (x0 + WALL, y0 + WALL, h * 0.5 - 0.006), (x1 - SHELF_GAP, y1 - WALL, h * 0.5 + 0.006)))
    body = LinkSpec(
        "link_0",
        [Part(f"{n}-{i}", box(lo, hi), color) for i, (n, lo, hi) in enumerate(walls)],
        ("heavy", "refrigerator_body"),
    )
    links, joints = [body], [Joint("joint_0", "fixed", "base", "link_0")]
    gap = 0.002
    for k, ((ya, yb), (za, zb), hinge) in enumerate(doors, start=1):
        hinge_y = yb if hinge == "left" else ya
        free_y = ya if hinge == "left" else yb
        # Door geometry in the link frame, whose origin is the hinge line at the body's front face.
        lo = np.array([0.0, min(ya, yb) + gap - hinge_y, za + gap])
        hi = np.array([DOOR, max(ya, yb) - gap - hinge_y, zb - gap])
        panel = Part(f"door_frame-{k}", box(tuple(lo), tuple(hi)), color)
        handle = _handle_part(lo, hi, free_y - hinge_y, p.handle, p.handle_color, k)
        # Positive rotation opens outward (+x) when the free edge lies at lower y than the hinge.
        axis = (0.0, 0.0, 1.0) if free_y < hinge_y else (0.0, 0.0, -1.0)
        links.append(LinkSpec(f"link_{k}", [panel, handle], ("hinge", "door")))
        joints.append(
            Joint(f"joint_{k}", "revolute", "link_0", f"link_{k}", Origin((x1, hinge_y, 0.0)), axis, 0.0, p.open_limit)
        )
    return ModelSpec(name, "Refrigerator", links, joints, {"layout": p.layout, "color": p.color})


@dataclass(frozen=True)
class FoodParams:
    name: str
    shape: str  # "sphere", "ellipsoid", "cylinder", "box"
    size: tuple[float, float, float]  # extents in metres
    color: str | Color


FOODS = [
    FoodParams("tomato", "sphere", (0.065, 0.065, 0.06), (0.85, 0.15, 0.1)),
    FoodParams("apple", "sphere", (0.07, 0.07, 0.068), (0.6, 0.8, 0.2)),
    FoodParams("orange", "sphere", (0.072, 0.072, 0.07), (0.98, 0.55, 0.1)),
    FoodParams("potato", "ellipsoid", (0.09, 0.06, 0.05), (0.7, 0.55, 0.35)),
    FoodParams("cucumber", "cylinder_x", (0.11, 0.04, 0.04), (0.2, 0.5, 0.15)),
    FoodParams("cheese", "box", (0.08, 0.06, 0.04), (0.98, 0.85, 0.3)),
    FoodParams("butter", "box", (0.09, 0.045, 0.035), (0.98, 0.95, 0.6)),
    FoodParams("yogurt", "cylinder", (0.06, 0.06, 0.07), (0.95, 0.95, 0.98)),
    FoodParams("eggplant", "ellipsoid", (0.1, 0.055, 0.055), (0.35, 0.1, 0.4)),
    FoodParams("lemon", "ellipsoid", (0.075, 0.055, 0.055), (0.98, 0.92, 0.2)),
    FoodParams("tofu", "box", (0.07, 0.07, 0.04), (0.95, 0.93, 0.85)),
]


def _food_mesh(p: FoodParams) -> trimesh.Trimesh:
    sx, sy, sz = p.size
    if p.shape in ("sphere", "ellipsoid"):
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
        mesh.apply_scale((sx, sy, sz))
    elif p.shape == "cylinder":
        mesh = trimesh.creation.cylinder(radius=sx / 2, height=sz, sections=20)
    elif p.shape == "cylinder_x":
        mesh = trimesh.creation.cylinder(radius=sy / 2, height=sx, sections=20)
        mesh.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, (0, 1, 0)))
    else:
        mesh = box((-sx / 2, -sy / 2, -sz / 2), (sx / 2, sy / 2, sz / 2))
    # Origin at the bottom centre, so a pose's z is the resting height.
    mesh.apply_translation((0, 0, -mesh.bounds[0][2]))
    return mesh


def food_spec(p: FoodParams) -> ModelSpec:
    color = p.color if isinstance(p.color, tuple) else COLORS[p.color]
    link = LinkSpec("link_0", [Part("body-0", _food_mesh(p), color)], ("free", p.name))
    return ModelSpec(p.name, "Food", [link], [Joint("joint_0", "fixed", "base", "link_0")], {"name": p.name})


TABLE_COLORS: list[Color] = [
    (0.55, 0.36, 0.2),
    (0.75, 0.6, 0.42),
    (0.4, 0.26, 0.15),
    (0.85, 0.85, 0.82),
    (0.3, 0.3, 0.32),
]


def table_spec(name: str, index: int) -> ModelSpec:
    rng = np.random.default_rng(1000 + index)
    height = 0.5 + 0.4 * index / 9
    length = float(rng.uniform(0.9, 1.2))  # along x
    depth = float(rng.uniform(0.6, 0.75))  # along y
    top = 0.03
    leg = 0.045
    color = TABLE_COLORS[index % len(TABLE_COLORS)]
    parts = [Part("top-0", box((-length / 2, -depth / 2, height - top), (length / 2, depth / 2, height)), color)]
    for i, (sx, sy) in enumerate([(-1, -1), (-1, 1), (1, -1), (1, 1)], start=1):
        cx, cy = sx * (length / 2 - 0.06), sy * (depth / 2 - 0.06)
        parts.append(
            Part(f"leg-{i}", box((cx - leg / 2, cy - leg / 2, 0.0), (cx + leg / 2, cy + leg / 2, height - top)), color)
        )
    link = LinkSpec("link_0", parts, ("static", "table"))
    return ModelSpec(name, "Table", [link], [Joint("joint_0", "fixed", "base", "link_0")], {"height": round(height, 4)})


def stapler_spec(name: str, index: int) -> ModelSpec:
    rng = np.random.default_rng(2000 + index)
    length = float(rng.uniform(0.13, 0.18))
    width = float(rng.uniform(0.03, 0.045))
    color = list(COLORS.values())[index * 2 % len(COLORS)]
    base = LinkSpec(
        "link_0",
        [Part("base-0", box((-length / 2, -width / 2, 0.0), (length / 2, width / 2, 0.015)), (0.15, 0.15, 0.15))],
        ("static", "stapler_base"),
    )
    lid = LinkSpec(
        "link_1",
        [Part("lid-1", box((0.0, -width / 2 + 0.003, 0.0), (length - 0.01, width / 2 - 0.003, 0.025)), color)],
        ("hinge", "lid"),
    )
    joints = [
        Joint("joint_0", "fixed", "base", "link_0"),
        Joint(
            "joint_1", "revolute", "link_0", "link_1", Origin((-length / 2 + 0.005, 0.0, 0.016)), (0, -1, 0), 0.0, 0.6
        ),
    ]
    return ModelSpec(name, "Stapler", [base, lid], joints)


HELD_OUT_FOODS = ("eggplant", "lemon", "tofu")
HELD_OUT_FRIDGES = ("fridge_07", "fridge_08", "fridge_09")


def generate_all(root: Path) -> dict[str, object]:
    """Write every generated model and `catalog.json` into the new folder `root`; returns the catalog.

    `pigi assets generate` passes an `OutputFolder`'s staging folder, so an existing root is replaced
    whole, and only when pigi wrote it."""
    entries: list[dict[str, object]] = []

    def add(category: str, spec: ModelSpec, kind: str, name: str, split: str) -> None:
        write_model(spec, root / category / spec.name)
        entries.append(
            {"key": f"{category}/{spec.name}", "kind": kind, "name": name, "split": split, "size": {"measure": "none"}}
        )

    for i, params in enumerate(FRIDGES, start=1):
        mid = f"fridge_{i:02d}"
        add("Fridge", fridge_spec(mid, params), "fridge", "fridge", "heldout" if mid in HELD_OUT_FRIDGES else "train")
    for food in FOODS:
        add("Food", food_spec(food), "food", food.name, "heldout" if food.name in HELD_OUT_FOODS else "train")
    for i in range(10):
        add("Table", table_spec(f"table_{i + 1:02d}", i), "table", "table", "train")
    for i in range(5):
        add("Stapler", stapler_spec(f"stapler_{i + 1:02d}", i), "stapler", "stapler", "unseen_category")
    catalog: dict[str, object] = {
        "description": "Models generated by pigi_sapien.assets.generate (PartNet-Mobility layout).",
        "models": entries,
    }
    (root / "catalog.json").write_text(json.dumps(catalog, indent=1) + "\n")
    return catalog
