"""A door's relief map and the collision pieces that follow it."""

import numpy as np
import trimesh

from pigi_sapien.assets import cavities
from pigi_sapien.assets.relief import greedy_rectangles, relief_boxes, relief_map


def test_greedy_rectangles_cover_each_label_exactly() -> None:
    rng = np.random.default_rng(0)
    labels = rng.integers(-1, 3, size=(9, 7))
    covered = np.zeros_like(labels)
    for (i0, j0), (i1, j1) in greedy_rectangles(labels, empty=-1):
        block = labels[i0:i1, j0:j1]
        assert np.all(block == block[0, 0]) and block[0, 0] != -1
        covered[i0:i1, j0:j1] += 1
    assert np.array_equal(covered, (labels != -1).astype(int))


def test_relief_boxes_follow_a_handle_in_a_recess() -> None:
    """A slab with a recess and a bar standing in it: the pieces keep the recess open round the bar."""

    def box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> trimesh.Trimesh:
        centre = (np.array(lo) + np.array(hi)) / 2
        move = trimesh.transformations.translation_matrix(centre)
        return trimesh.creation.box(np.array(hi) - np.array(lo), transform=move)

    # A door 30 mm thick (outward normal +x, face at x = 0.015) with a recess 20 mm deep, 80 x 200 mm,
    # and a bar 15 mm wide standing in the recess up to the face.
    parts = [
        box((-0.015, -0.15, -0.25), (-0.005, 0.15, 0.25)),  # behind the recess
        box((-0.005, -0.15, -0.25), (0.015, -0.04, 0.25)),  # beside it
        box((-0.005, 0.04, -0.25), (0.015, 0.15, 0.25)),
        box((-0.005, -0.04, -0.25), (0.015, 0.04, -0.1)),  # below and above it
        box((-0.005, -0.04, 0.1), (0.015, 0.04, 0.25)),
        box((-0.005, -0.0075, -0.075), (0.015, 0.0075, 0.075)),  # the bar
    ]
    relief = relief_map(parts, np.array([1.0, 0.0, 0.0]), 0.005)
    boxes = relief_boxes(relief, 0.002, 0.004)
    beside_bar = np.array([[0.012, 0.025, 0.0]])  # in the recess, next to the bar: free
    on_bar = np.array([[0.01, 0.0, 0.0]])
    assert not any(cavities.inside_convex(b, beside_bar)[0] for b in boxes)
    assert any(cavities.inside_convex(b, on_bar)[0] for b in boxes)
