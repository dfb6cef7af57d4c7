"""Compiled box tests that choose which shape pairs FCL's narrow phase must look at.

A check asks about a few hundred pairs (the robot's 161 self pairs, its 20 shapes against every scene shape)
and FCL finds contact in a handful. Pairs whose axis-aligned bounding boxes are apart cannot touch; the rest
go to FCL in the order the pairs are listed, so the contacts found, and their order, are those of the numpy
tests these replace (and of testing every pair: `tests/motion/test_collision_world.py`). In numpy the tests
were most of a check's time, per-call overhead on arrays of a few rows; compiled they cost microseconds.

Why not oriented boxes as well, which would drop most of the pairs left: FCL's convex-convex test (libccd)
reports contact for some pairs that are apart. On labelling one_fridge_table_in seed 100000, a finger and a
door's handle piece were "in collision" with their hulls 2.2 mm apart by FCL's own distance query. Oriented
boxes drop such pairs, so checks would answer differently from those that labelled the committed datasets,
while FCL's calls on the pairs left cost only ~2 µs each. A change of label version could take both.
"""

import numpy as np
from numba import njit

from pigi_sapien.motion.robot_chain import compose


@njit(cache=True)
def shape_boxes(
    frames: np.ndarray,
    links: np.ndarray,
    offsets: np.ndarray,
    local_centres: np.ndarray,
    local_halves: np.ndarray,
    rotations: np.ndarray,
    centres: np.ndarray,
    halves: np.ndarray,
) -> None:  # pragma: no cover  (compiled)
    """Shape k sits at frames[links[k]] @ offsets[k]; its rotation, and the world box bounding its local box
    (centre and half-extents), into the outputs."""
    m = np.empty((4, 4))
    for k in range(len(links)):
        compose(frames[links[k]], offsets[k], m)
        for r in range(3):
            centre = m[r, 3]
            half = 0.0
            for c in range(3):
                rotations[k, r, c] = m[r, c]
                centre += m[r, c] * local_centres[k, c]
                half += abs(m[r, c]) * local_halves[k, c]
            centres[k, r] = centre
            halves[k, r] = half


@njit(cache=True)
def _boxes_meet(ca: np.ndarray, ha: np.ndarray, cb: np.ndarray, hb: np.ndarray) -> bool:  # pragma: no cover
    for r in range(3):  # noqa: SIM110  (a loop, not all() over a generator: numba compiles no generators)
        if abs(ca[r] - cb[r]) > ha[r] + hb[r]:
            return False
    return True


@njit(cache=True)
def self_candidates(pairs: np.ndarray, centres: np.ndarray, halves: np.ndarray) -> np.ndarray:  # pragma: no cover
    """The rows of `pairs` (shape indices, n x 2) whose boxes (centres, half-extents) meet, in order."""
    out = np.empty((len(pairs), 2), dtype=np.int64)
    n = 0
    for p in range(len(pairs)):
        i, j = pairs[p, 0], pairs[p, 1]
        if _boxes_meet(centres[i], halves[i], centres[j], halves[j]):
            out[n, 0], out[n, 1] = i, j
            n += 1
    return out[:n]


@njit(cache=True)
def obstacle_candidates(
    shapes: np.ndarray,
    centres: np.ndarray,
    halves: np.ndarray,
    obstacle_centres: np.ndarray,
    obstacle_halves: np.ndarray,
) -> np.ndarray:  # pragma: no cover  (compiled)
    """(shape, obstacle) pairs whose boxes meet: shapes in the order of `shapes` (indices), obstacles in
    order within each."""
    # Obstacles near the listed shapes as a whole first: most of a kitchen is far from the arm.
    low = np.full(3, np.inf)
    high = np.full(3, -np.inf)
    for k in shapes:
        for r in range(3):
            low[r] = min(low[r], centres[k, r] - halves[k, r])
            high[r] = max(high[r], centres[k, r] + halves[k, r])
    centre, half = (low + high) / 2, (high - low) / 2
    near = np.empty(len(obstacle_centres), dtype=np.int64)
    m = 0
    for o in range(len(obstacle_centres)):
        if _boxes_meet(centre, half, obstacle_centres[o], obstacle_halves[o]):
            near[m] = o
            m += 1
    out = np.empty((len(shapes) * m, 2), dtype=np.int64)
    n = 0
    for k in shapes:
        for o in near[:m]:
            if _boxes_meet(centres[k], halves[k], obstacle_centres[o], obstacle_halves[o]):
                out[n, 0], out[n, 1] = k, o
                n += 1
    return out[:n]
