"""Object kinds the kitchen worlds use, and how each is scaled to real-world size."""

from dataclasses import dataclass
from typing import Literal

Kind = Literal["fridge", "food", "table", "stapler", "bottle"]
KINDS: tuple[Kind, ...] = ("fridge", "food", "table", "stapler", "bottle")


@dataclass(frozen=True)
class SizeRule:
    """Uniform scale that makes `measure` of the closed model's bounding box equal `target` metres."""

    measure: Literal["height", "longest", "none", "fridge"]  # "fridge": by class, `assets/fridge_size.py`
    target: float = 1.0


# Heights and lengths of the real objects the paper's kitchens hold; PartNet-Mobility models come in
# arbitrary units (food in authoring units), so every model is normalised by its bounding box.
DEFAULT_SIZE: dict[Kind, SizeRule] = {
    "fridge": SizeRule("fridge"),
    "food": SizeRule("longest", 0.085),
    "table": SizeRule("none"),  # generated at true size
    "stapler": SizeRule("longest", 0.16),
    "bottle": SizeRule("height", 0.22),
}

_CATEGORY_KINDS: dict[str, Kind] = {
    "refrigerator": "fridge",
    "minifridge": "fridge",
    "fridge": "fridge",
    "table": "table",
    "stapler": "stapler",
    "bottle": "bottle",
}


def kind_of(category: str) -> Kind:
    """Map a PartNet-Mobility category (meta.json `model_cat` or folder name) to a kind."""
    key = category.lower()
    if key in _CATEGORY_KINDS:
        return _CATEGORY_KINDS[key]
    if key.startswith(("veggie", "meat", "food", "fruit")):
        return "food"
    raise ValueError(f"unknown category {category!r}; known: fridges, tables, staplers, bottles, Veggie*/Meat*/Food*")
