"""RRT-Connect on its own: a plane with a wall, checked by an independent dense test of every segment."""

import itertools

import numpy as np

from pigi_sapien.motion.rrt import (
    RRTSettings,
    _Box,
    _coarse_to_fine,
    _fractions,
    _sample,
    _Tree,
    densify,
    free_segment,
    rrt_connect,
    segment_steps,
    shortcut,
)

LOWER, UPPER = np.array([0.0, 0.0]), np.array([10.0, 10.0])


def wall_with_gap(gap: bool):  # type: ignore[no-untyped-def]
    """A wall at x in [4, 6] across the plane, open for y in [8, 9] when `gap`."""

    def is_free(q: np.ndarray) -> bool:
        in_wall = 4.0 <= q[0] <= 6.0
        return not in_wall or (gap and 8.0 <= q[1] <= 9.0)

    return is_free


def densely_free(is_free, path: np.ndarray) -> bool:  # type: ignore[no-untyped-def]
    return all(is_free(q) for a, b in itertools.pairwise(path) for q in np.linspace(a, b, 400))


def test_a_path_goes_through_the_gap_and_every_segment_is_free() -> None:
    is_free = wall_with_gap(True)
    start, goal = np.array([1.0, 1.0]), np.array([9.0, 1.0])
    settings = RRTSettings(step=1.5, resolution=0.02, max_iterations=3000)
    path = rrt_connect(is_free, start, goal, LOWER, UPPER, np.random.default_rng(0), settings)
    assert path is not None
    assert np.array_equal(path[0], start) and np.array_equal(path[-1], goal)
    assert densely_free(is_free, path)
    assert any(8.0 <= q[1] <= 9.0 for q in densify(path, 0.05) if 4.0 <= q[0] <= 6.0)


def test_the_same_seed_gives_the_same_path() -> None:
    is_free = wall_with_gap(True)
    start, goal = np.array([1.0, 1.0]), np.array([9.0, 1.0])
    settings = RRTSettings(step=1.5, resolution=0.02, max_iterations=3000)
    paths = [rrt_connect(is_free, start, goal, LOWER, UPPER, np.random.default_rng(3), settings) for _ in range(2)]
    assert paths[0] is not None and paths[1] is not None
    assert np.array_equal(paths[0], paths[1])


def test_no_path_through_a_closed_wall_within_the_iteration_limit() -> None:
    settings = RRTSettings(step=1.5, resolution=0.02, max_iterations=300)
    path = rrt_connect(
        wall_with_gap(False),
        np.array([1.0, 1.0]),
        np.array([9.0, 1.0]),
        LOWER,
        UPPER,
        np.random.default_rng(0),
        settings,
    )
    assert path is None


def test_a_free_straight_line_is_returned_as_two_points() -> None:
    path = rrt_connect(
        wall_with_gap(False), np.array([1.0, 1.0]), np.array([3.0, 7.0]), LOWER, UPPER, np.random.default_rng(0)
    )
    assert path is not None and len(path) == 2


def test_shortcut_keeps_ends_and_freedom_and_drops_detours() -> None:
    is_free = wall_with_gap(True)
    detour = np.array([[1.0, 1.0], [1.0, 5.0], [2.0, 8.5], [3.0, 8.5], [7.0, 8.5], [9.0, 8.5], [9.0, 1.0]])
    assert densely_free(is_free, detour)
    short = shortcut(detour, is_free, RRTSettings(resolution=0.02))
    assert np.array_equal(short[0], detour[0]) and np.array_equal(short[-1], detour[-1])
    assert len(short) < len(detour) and densely_free(is_free, short)


def test_free_segment_checks_the_end_and_densify_bounds_the_spacing() -> None:
    is_free = wall_with_gap(False)
    assert not free_segment(is_free, np.array([1.0, 1.0]), np.array([5.0, 1.0]), 0.1)
    assert free_segment(is_free, np.array([1.0, 1.0]), np.array([3.9, 1.0]), 0.1)
    dense = densify(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]), 0.3)
    assert np.max(np.abs(np.diff(dense, axis=0))) <= 0.3 + 1e-12
    assert np.array_equal(dense[-1], [1.0, 2.0])


def test_lazy_search_never_returns_a_path_through_a_thin_wall() -> None:
    """Trees checked at 0.5 would step through a 5 cm wall; the path is checked at 0.02 before it is returned."""

    def is_free(q: np.ndarray) -> bool:
        return not (5.0 <= q[0] <= 5.05 and not 8.0 <= q[1] <= 9.0)

    start, goal = np.array([1.0, 1.0]), np.array([9.0, 1.0])
    lazy = RRTSettings(step=1.5, resolution=0.02, max_iterations=3000, search_resolutions=(0.5,))
    for seed in range(5):
        path = rrt_connect(is_free, start, goal, LOWER, UPPER, np.random.default_rng(seed), lazy)
        assert path is not None and densely_free(is_free, path)


def test_weighted_steps_bound_the_weighted_sweep() -> None:
    a, b = np.zeros(3), np.array([0.3, -0.2, 0.1])
    assert segment_steps(a, b, 0.1) == 3  # largest change 0.3
    assert segment_steps(a, b, 0.1, (1.0, 2.0, 0.0)) == 7  # 0.3 + 0.4


def test_a_tree_of_few_nodes_grows_toward_samples_near_them() -> None:
    """Below `stuck_below` nodes a tree samples near its nodes (a root in a narrow opening can still
    take short free steps); from then on, uniformly in the box."""
    settings = RRTSettings(local_sigma=0.3, stuck_below=3)
    rng = np.random.default_rng(0)
    tree = _Tree(np.array([2.0, 2.0]), 4)
    near = np.array([_sample(tree, _Box(LOWER, UPPER), rng, settings) for _ in range(200)])
    assert np.abs(near - 2.0).max() < 1.5 and 0.2 < near.std(axis=0).min() < 0.4
    for q in ([2.5, 2.0], [2.0, 2.5]):
        tree.add(np.array(q), 0)
    spread = np.array([_sample(tree, _Box(LOWER, UPPER), rng, settings) for _ in range(200)])
    assert spread.min(axis=0).max() < 1.0 and spread.max(axis=0).min() > 9.0  # the whole box
    uniform = RRTSettings()  # local_sigma None: uniform from the first node
    box = _Box(LOWER, UPPER)
    assert (
        np.abs(np.array([_sample(_Tree(np.array([2.0, 2.0]), 4), box, rng, uniform) for _ in range(200)]) - 2.0).max()
        > 5.0
    )


def test_box_draws_are_numpys_uniform_bit_for_bit() -> None:
    """The sampler's shortcut for `rng.uniform(lower, upper)`: the same numbers and the same generator state."""
    lower, upper = np.array([-3.1, -2.0, 0.0, -np.pi]), np.array([2.9, 2.0, 0.4, np.pi])
    box, ours, numpys = _Box(lower, upper), np.random.default_rng(3), np.random.default_rng(3)
    for _ in range(2000):
        assert np.array_equal(box.uniform(ours), numpys.uniform(lower, upper))
    assert ours.random() == numpys.random()


def test_segment_points_are_the_ones_computed_one_by_one() -> None:
    rng = np.random.default_rng(4)
    for steps in (1, 2, 7, 64, 301):
        a, b = rng.normal(size=5), rng.normal(size=5)
        one_by_one = [a + (b - a) * (i / steps) for i in _coarse_to_fine(steps)]
        assert np.array_equal(a + (b - a) * _fractions(steps), np.array(one_by_one))
