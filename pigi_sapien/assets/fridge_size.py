"""How big a fridge really is: a mini fridge (on a table) or a full-size one (on the floor), and its scale.

PartNet-Mobility models come normalised (every fridge about two units across) and all share the category
`Refrigerator`, so size has to come from shape. Each class has a prior over real dimensions (width across
the doors, depth, height; log-normal, from retail sizes); a model takes the class whose prior its
proportions fit best, at the scale that fits that prior best, with the height kept inside the class's
range. A compartment must still take a food item and the hand: `roomier` scales a model up (within its
class) until its roomiest compartment does.
"""

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

FridgeClass = Literal["mini", "full"]


@dataclass(frozen=True)
class SizePrior:
    typical: tuple[float, float, float]  # metres: width, depth, height
    spread: tuple[float, float, float]  # standard deviation of the log of each
    heights: tuple[float, float]  # metres the height is kept within


PRIORS: dict[FridgeClass, SizePrior] = {
    # Compact and cube fridges, under-counter and countertop coolers.
    "mini": SizePrior((0.48, 0.50, 0.70), (0.18, 0.18, 0.30), (0.45, 0.95)),
    # Top-freezer, bottom-freezer, side-by-side and French-door fridges.
    "full": SizePrior((0.80, 0.72, 1.75), (0.12, 0.12, 0.06), (1.55, 1.90)),
}
FULL_HEIGHT = 1.2  # metres: a model already at true size is full-size from this height up
# The roomiest compartment takes a food item and the hand around it: this much across and deep, and high.
MIN_ROOM = 0.16
MIN_ROOM_HEIGHT = 0.12


def fit(dimensions: np.ndarray, prior: SizePrior) -> tuple[float, float]:
    """The scale that best fits `dimensions` (width, depth, height in model units) to the prior, with the
    height kept in range, and the misfit (sum of squared log deviations in units of the spread)."""
    logs = np.log(np.asarray(dimensions, dtype=float))
    typical, spread = np.log(prior.typical), np.array(prior.spread)
    weights = 1 / spread**2
    log_scale = float(np.sum(weights * (typical - logs)) / np.sum(weights))
    lo, hi = (math.log(h) - logs[2] for h in prior.heights)
    log_scale = min(max(log_scale, lo), hi)
    misfit = float(np.sum(((logs + log_scale - typical) / spread) ** 2))
    return math.exp(log_scale), misfit


def classify(dimensions: np.ndarray) -> tuple[FridgeClass, float]:
    """The class a model's proportions fit best, and its scale (metres per model unit)."""
    fits = {name: fit(dimensions, prior) for name, prior in PRIORS.items()}
    best: FridgeClass = min(fits, key=lambda name: fits[name][1])
    return best, fits[best][0]


def class_of_height(height: float) -> FridgeClass:
    """The class of a model already at its true size."""
    return "full" if height >= FULL_HEIGHT else "mini"


def roomier(scale: float, height: float, fridge_class: FridgeClass, room: tuple[float, float]) -> float | None:
    """A larger scale at which the roomiest compartment (`room`: its smaller side across and its height,
    metres at `scale`) takes MIN_ROOM x MIN_ROOM_HEIGHT, within the class's heights (`height`: the
    model's, metres at `scale`); None when it already does or cannot."""
    factor = max(
        MIN_ROOM / room[0] if room[0] > 0 else math.inf, MIN_ROOM_HEIGHT / room[1] if room[1] > 0 else math.inf
    )
    if factor <= 1.0:
        return None
    factor = min(factor * 1.02, PRIORS[fridge_class].heights[1] / height)  # 2% over, for rounding
    return scale * factor if factor > 1.0 else None
