"""The compiled box tests against numpy's and FCL's answers: every touching pair kept, in order, and the
pairs kept exactly those whose boxes meet."""

import numpy as np
from mplib.pymp.collision_detection import fcl

from pigi_sapien.motion.box_cull import obstacle_candidates, self_candidates
from pigi_sapien.motion.shapes import collide, overlap


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return np.asarray(q * np.sign(np.linalg.det(q)))


def _quaternion(m: np.ndarray) -> np.ndarray:
    w = np.sqrt(max(0.0, 1 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + m[0, 0] - m[1, 1] - m[2, 2])) / 2, m[2, 1] - m[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - m[0, 0] + m[1, 1] - m[2, 2])) / 2, m[0, 2] - m[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - m[0, 0] - m[1, 1] + m[2, 2])) / 2, m[1, 0] - m[0, 1])
    return np.array([w, x, y, z])


def _boxes(n: int, seed: int) -> tuple[list[fcl.CollisionObject], np.ndarray, np.ndarray]:
    """n random boxes: FCL objects and the world boxes (centres, half-extents) bounding them."""
    rng = np.random.default_rng(seed)
    rotations = np.array([_rotation(rng) for _ in range(n)])
    centres = rng.uniform(-0.5, 0.5, (n, 3))
    local_halves = rng.uniform(0.02, 0.2, (n, 3))
    objects = [
        fcl.CollisionObject(fcl.Box(np.asarray(2 * h, dtype=np.float64)), c, _quaternion(r))
        for r, c, h in zip(rotations, centres, local_halves, strict=True)
    ]
    return objects, centres, np.einsum("nij,nj->ni", np.abs(rotations), local_halves) + 1e-6


def test_self_candidates_are_the_pairs_whose_boxes_meet() -> None:
    objects, centres, halves = _boxes(16, seed=1)
    pairs = np.array([(i, j) for i in range(16) for j in range(i + 1, 16)], dtype=np.int64)
    kept = self_candidates(pairs, centres, halves)
    a, b = pairs[:, 0], pairs[:, 1]
    meet = np.flatnonzero(overlap(centres[a], halves[a], centres[b], halves[b]))
    assert kept.tolist() == pairs[meet].tolist()
    touching = [(int(i), int(j)) for i, j in pairs if collide(objects[i], objects[j])]
    assert touching and set(touching) <= {(i, j) for i, j in kept.tolist()} and len(kept) < len(pairs)


def test_obstacle_candidates_keep_every_touching_pair_in_order() -> None:
    objects, centres, halves = _boxes(40, seed=2)
    shapes = np.array([3, 0, 7, 5], dtype=np.int64)  # the order given is the order kept
    obstacles = slice(10, 40)
    close = obstacle_candidates(shapes, centres, halves, centres[obstacles], halves[obstacles])
    expected = [
        (int(i), int(k))
        for i in shapes
        for k in np.flatnonzero(overlap(centres[obstacles], halves[obstacles], centres[i], halves[i]))
    ]
    assert [tuple(p) for p in close.tolist()] == expected
    for i in shapes:
        for k in range(30):
            if collide(objects[i], objects[10 + k]):
                assert (int(i), k) in expected
    assert len(obstacle_candidates(shapes[:0], centres, halves, centres[obstacles], halves[obstacles])) == 0
