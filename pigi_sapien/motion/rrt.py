"""Seeded RRT-Connect with shortcut smoothing, over any collision checker.

Our own rather than OMPL's (through mplib) for three reasons: OMPL in mplib 0.1.1 cannot be seeded, so
its paths (and, near the time limit, its successes) differ between runs; it checks the robot only,
not the food the gripper holds; and its path simplification alone took ~0.85 s per plan here, most
of the cost of a move. Limits are counted in iterations, so a result does not depend on machine speed.

Every edge is checked in steps of at most `resolution` in the weighted L1 norm
(sum of weight x joint change): with weights bounding how far a joint moves any point of the robot, no
point moves more than `resolution` metres between checks. Without weights, the largest joint change.

A tree of few nodes grows toward samples near them (`RRTSettings.local_sigma`). A move's goal with the
hand reaching into a compartment, or its start beside a door leaf just pushed, leaves room only for short
steps in a few directions, and a step of 1.5 rad toward a sample anywhere in the box collides nearly
every time: with uniform samples only, such a tree stayed at one node for 1000 rounds and the move
failed. A tree in open space soon has its few nodes and samples uniformly from then on. On the 66 moves
no straight line could make in real-fridge refinements (`scripts/bench_motion.py --tasks
two_fridge_in_real one_fridge_table_in_real --seeds 4 --only-project`, three seeds each): 131/198 solved,
mean 0.47 s, against 113/198, mean 0.58 s, with uniform samples only.
"""

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

IsFree = Callable[[np.ndarray], bool]


@dataclass(frozen=True)
class RRTSettings:
    # Largest tree edge (joint-space Euclidean norm). Long edges suit RRT-Connect here: on 69 real moves
    # that a straight line could not make, steps 0.5 / 1.0 / 2.0 solved 66 / 69 / 69 in 0.56 / 0.33 / 0.32 s.
    step: float = 1.5
    resolution: float = 0.02  # largest step between collision checks along an edge (see the module notes)
    weights: tuple[float, ...] | None = None  # per joint; None: steps are measured by the largest joint change
    search_resolutions: tuple[float, ...] = ()  # coarser checks while growing the trees, tried in turn (rrt_connect)
    max_iterations: int = 1000  # extend-and-connect rounds before giving up
    # A tree with fewer than `stuck_below` nodes draws the samples it grows toward near its own nodes
    # (normal, this standard deviation per joint) instead of across the whole box; None: never.
    local_sigma: float | None = None
    stuck_below: int = 8


def segment_steps(a: np.ndarray, b: np.ndarray, resolution: float, weights: tuple[float, ...] | None = None) -> int:
    """Checks needed along a -> b so that consecutive ones are at most `resolution` apart."""
    delta = np.abs(b - a)
    span = float(delta.max()) if weights is None else float(np.dot(weights, delta))
    return max(1, int(np.ceil(span / resolution)))


@lru_cache(maxsize=4096)
def _coarse_to_fine(steps: int) -> tuple[int, ...]:
    """1..steps, the end first, then midpoints level by level (steps/2, steps/4 and 3 steps/4, ...)."""
    order, spans = [steps], [(0, steps)]
    while spans:
        halves = []
        for lo, hi in spans:
            if hi - lo > 1:
                mid = (lo + hi) // 2
                order.append(mid)
                halves += [(lo, mid), (mid, hi)]
        spans = halves
    return tuple(order)


@lru_cache(maxsize=4096)
def _fractions(steps: int) -> np.ndarray:
    """`_coarse_to_fine(steps)` over steps, as a column: where along a segment each check lies."""
    out = (np.array(_coarse_to_fine(steps)) / steps)[:, None]
    out.flags.writeable = False
    return out


def free_segment(
    is_free: IsFree, a: np.ndarray, b: np.ndarray, resolution: float, weights: tuple[float, ...] | None = None
) -> bool:
    """Whether the straight segment a -> b is free (the end included, the start assumed free).

    The same configurations as checking from a outward, end first and then coarse to fine: a blocked
    segment (most of a hard move's straight line, a tree extension into a wall) is found blocked after a
    few checks wherever along it the obstacle lies."""
    # All the segment's points at once (the same numbers as a + (b - a) * (i / steps) one by one).
    points = a + (b - a) * _fractions(segment_steps(a, b, resolution, weights))
    return all(is_free(q) for q in points)


class _Tree:
    def __init__(self, root: np.ndarray, capacity: int) -> None:
        self.nodes = np.empty((capacity, len(root)))
        self.parents = np.empty(capacity, dtype=np.int64)
        self.nodes[0], self.parents[0], self.size = root, -1, 1

    def add(self, q: np.ndarray, parent: int) -> int:
        if self.size == len(self.nodes):
            self.nodes = np.concatenate([self.nodes, np.empty_like(self.nodes)])
            self.parents = np.concatenate([self.parents, np.empty_like(self.parents)])
        self.nodes[self.size], self.parents[self.size] = q, parent
        self.size += 1
        return self.size - 1

    def nearest(self, q: np.ndarray) -> int:
        # ndarray methods: numpy's module-level wrappers cost more than the arithmetic on small trees.
        return int(((self.nodes[: self.size] - q) ** 2).sum(axis=1).argmin())

    def branch(self, index: int) -> list[np.ndarray]:
        """Configurations from node `index` back to the root."""
        out = []
        while index >= 0:
            out.append(self.nodes[index])
            index = int(self.parents[index])
        return out


REACHED, ADVANCED, TRAPPED = "reached", "advanced", "trapped"


def _extend(tree: _Tree, target: np.ndarray, is_free: IsFree, settings: RRTSettings) -> tuple[int, str]:
    """Grow from the nearest node one step toward `target`, if that step is free.

    Returns the new node and REACHED (it is the target) or ADVANCED, or -1 and TRAPPED. Keeping the free
    part of a blocked step instead was worse on 69 real moves: 66/69 solved against 69/69 at step 1.0."""
    near = tree.nearest(target)
    start = tree.nodes[near]
    delta = target - start
    distance = math.sqrt(float(delta.dot(delta)))  # np.linalg.norm's own arithmetic, without its wrapper
    within = distance <= settings.step
    goal = target if within else start + delta * (settings.step / distance)
    if not free_segment(is_free, start, goal, settings.resolution, settings.weights):
        return -1, TRAPPED
    return tree.add(goal.copy(), near), REACHED if within else ADVANCED


def _connect(tree: _Tree, target: np.ndarray, is_free: IsFree, settings: RRTSettings) -> int:
    """Extend toward `target` until it is reached (its node index) or blocked (-1)."""
    while True:
        index, status = _extend(tree, target, is_free, settings)
        if status == REACHED:
            return index
        if status == TRAPPED:
            return -1


def rrt_connect(
    is_free: IsFree,
    start: np.ndarray,
    goal: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    rng: np.random.Generator,
    settings: RRTSettings = RRTSettings(),
) -> np.ndarray | None:
    """Waypoints from start to goal, every segment between them free, or None (start and goal must be free).

    Lazy checking: for each of `search_resolutions` in turn, the trees are grown checking edges that
    coarsely and the smoothed path is then checked at `resolution`; a path that fails that check is
    dropped and the next (finer) search tried, the last one at `resolution` throughout. Every returned
    segment is free at `resolution`."""
    if free_segment(is_free, start, goal, settings.resolution, settings.weights):
        return np.stack([start, goal])
    for resolution in settings.search_resolutions:
        coarse = replace(settings, resolution=resolution)
        path = _search(is_free, (start, goal), (lower, upper), rng, coarse)
        if path is None:
            return None  # coarse checks accept more edges: a finer search would hardly find more room
        path = shortcut(path, is_free, coarse)
        if all(free_segment(is_free, a, b, settings.resolution, settings.weights) for a, b in itertools.pairwise(path)):
            return path
    path = _search(is_free, (start, goal), (lower, upper), rng, settings)
    return shortcut(path, is_free, settings) if path is not None else None


class _Box:
    """Where samples are drawn: lower and upper joint bounds, and their span (computed once per search)."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray) -> None:
        self.lower, self.upper = lower, upper
        self.span = upper - lower

    def uniform(self, rng: np.random.Generator) -> np.ndarray:
        """The draw `rng.uniform(lower, upper)` makes, bit for bit and with the same generator state after it
        (lower + span x a standard uniform, per joint), without its argument checks, which cost several times
        the draw itself."""
        return self.lower + self.span * rng.random(len(self.lower))


def _sample(tree: _Tree, box: _Box, rng: np.random.Generator, settings: RRTSettings) -> np.ndarray:
    """Where a tree grows toward next: uniform in the box, or, for a tree of fewer than `stuck_below` nodes
    (one just started, or stuck where it started: module notes), near one of its nodes, a short step away."""
    if settings.local_sigma is not None and tree.size < settings.stuck_below:
        node = tree.nodes[int(rng.integers(tree.size))]
        return np.clip(node + rng.normal(0.0, settings.local_sigma, len(node)), box.lower, box.upper)
    return box.uniform(rng)


def _search(
    is_free: IsFree,
    ends: tuple[np.ndarray, np.ndarray],
    box: tuple[np.ndarray, np.ndarray],
    rng: np.random.Generator,
    settings: RRTSettings,
) -> np.ndarray | None:
    """RRT-Connect proper: grow a tree from each end until they meet; the raw path through both.
    Samples are drawn in the box (lower, upper), as `_sample` says."""
    trees = (_Tree(ends[0], 256), _Tree(ends[1], 256))
    bounds = _Box(*box)
    for iteration in range(settings.max_iterations):
        grow, other = trees[iteration % 2], trees[1 - iteration % 2]
        sample = _sample(grow, bounds, rng, settings)
        index, _ = _extend(grow, sample, is_free, settings)
        if index < 0:  # blocked at once
            continue
        meet = _connect(other, grow.nodes[index], is_free, settings)
        if meet < 0:
            continue
        halves = (grow.branch(index), other.branch(meet))
        from_start, from_goal = halves if grow is trees[0] else halves[::-1]
        return np.array(from_start[::-1] + from_goal[1:])
    return None


def shortcut(path: np.ndarray, is_free: IsFree, settings: RRTSettings) -> np.ndarray:
    """Greedy smoothing: from each kept waypoint, jump to the furthest later one a free straight segment
    reaches. Random shortcutting (40 tries) cost as much again as the search itself on real moves."""
    out, i = [path[0]], 0
    while i < len(path) - 1:
        j = next(
            j
            for j in range(len(path) - 1, i, -1)
            if j == i + 1 or free_segment(is_free, path[i], path[j], settings.resolution, settings.weights)
        )
        out.append(path[j])
        i = j
    return np.array(out)


def densify(path: np.ndarray, spacing: float) -> np.ndarray:
    """Insert points so no two consecutive ones differ by more than `spacing` in any joint.

    A spline through sparse waypoints can bulge away from the checked straight segments; through dense
    points it cannot go far."""
    out = [path[0]]
    for a, b in itertools.pairwise(path):
        steps = max(1, int(np.ceil(np.max(np.abs(b - a)) / spacing)))
        out += [a + (b - a) * (i / steps) for i in range(1, steps + 1)]
    return np.array(out)
