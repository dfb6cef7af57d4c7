import random
from pathlib import Path

import pytest

from pigi_sapien.config.task import load_task
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.domain.kitchen import satisfied, simulate
from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Action, Skeleton, is_free
from pigi_sapien.planning.forbid_search import ForbidSearch
from pigi_sapien.world.sampler import layout_spec
from tests.domain.builders import L, one_door_problem


def _counts(problem: Problem, max_length: int, loops: bool = False) -> dict[int, int]:
    search = ForbidSearch(problem, max_length=max_length, forbid_state_loops=not loops)
    counts: dict[int, int] = {}
    for s in search.next_batch(10_000):
        counts[len(s)] = counts.get(len(s), 0) + 1
    return counts


def test_exact_counts_on_a_hand_worked_problem() -> None:
    # tomato1 in fridge1:space1 (one door), cheese1 on table1; goal Holding(tomato1), so tomato1 may be
    # picked only last. 2: pick T.  4: pull, pick T.  6: pick C, place C at a new pose (space or table),
    # pick T (placing C back at p1 returns to the initial state: a loop).  8: the pull before or after
    # that pick-place pair (placing back now loops too).
    problem = one_door_problem(cheese=True)
    assert _counts(problem, 8) == {2: 1, 4: 1, 6: 2, 8: 4}
    # With state loops allowed, placing C back at p1 adds one plan at 6 and two at 8.
    assert _counts(problem, 8, loops=True) == {2: 1, 4: 1, 6: 3, 8: 6}
    # Without cheese only the door can come first.
    assert _counts(one_door_problem(), 8) == {2: 1, 4: 1}


def test_exact_counts_for_an_in_goal() -> None:
    # Goal On(tomato1, table1), tomato1 in the fridge. 4: pick, place on the table.  6: pull first.
    # 8: none: re-picking tomato1 right after putting it down repeats the "holding tomato1" state (a
    # loop), and placing it on the table earlier reaches the goal early.  10: pick, place in the space
    # at a new pose, pull, pick, place on the table (placing back at p0 instead returns to the start).
    problem = one_door_problem((L("On", "tomato1", "table1"),))
    assert _counts(problem, 10) == {4: 1, 6: 1, 10: 1}
    # With loops allowed: 8 adds pick, place in the space (new or back at p0), pick, place on the table.
    assert _counts(problem, 8, loops=True) == {4: 1, 6: 1, 8: 2}


def test_an_open_door_can_still_be_pulled() -> None:
    counts = _counts(one_door_problem(door_open=True), 4)
    assert counts == {2: 1, 4: 1}


def test_a_door_without_a_handle_is_never_pulled() -> None:
    # Without HasHandle (no handle was found on the door) only the plan that leaves the door alone remains.
    problem = one_door_problem(cheese=True)
    handless = Problem(
        problem.name,
        problem.objects,
        tuple(lit for lit in problem.init if lit.predicate != "HasHandle"),
        problem.goal,
        problem.values,
    )
    assert _counts(handless, 8) == {2: 1, 6: 2}
    assert all(a.name != "pull_open" for s in ForbidSearch(handless, max_length=8).next_batch(100) for a in s.actions)


@pytest.fixture(scope="module")
def two_fridge_problem() -> Problem:
    return problem_from_spec(layout_spec(load_task(Path("tasks/two_fridge_in.yaml")), 0))


def test_distinct_ordered_and_reaching_the_goal(task_path: Path) -> None:
    problem = problem_from_spec(layout_spec(load_task(task_path), 2))
    search = ForbidSearch(problem)
    skeletons = search.next_batch(300)
    # Loop-free plans are finite: a small holding problem can run out before 300.
    assert len(skeletons) == 300 or (len(skeletons) >= 20 and not search.new_parameters())
    assert len(set(skeletons)) == len(skeletons)
    lengths = [len(s) for s in skeletons]
    assert lengths == sorted(lengths)
    for s in skeletons:
        assert s == s.canonical()
        assert s.actions[-1].name != "move"  # no dangling moves
        states = simulate(problem, s)
        assert satisfied(problem.goal, states[-1])
        assert not any(satisfied(problem.goal, st) for st in states[:-1]), "goal reached before the end"


def test_free_parameters_as_in_the_paper(two_fridge_problem: Problem) -> None:
    first = ForbidSearch(two_fridge_problem).search()
    assert first is not None
    move, pick = first.actions[0], first.actions[1]
    assert move.values == ("q0", "?q1")
    assert pick.values[0].startswith("p") and not is_free(pick.values[0])
    assert [is_free(v) for v in pick.values[1:]] == [True, True, True]


def test_never_repeats_and_honours_forbidden(two_fridge_problem: Problem) -> None:
    search = ForbidSearch(two_fridge_problem)
    first = search.next_batch(5)
    search2 = ForbidSearch(two_fridge_problem)
    # The same skeleton with its free parameters renamed (kind letter kept): still forbidden.
    renamed = Skeleton(
        tuple(
            Action(a.name, a.objects, tuple(v[:2] + "_r" + v[2:] if v.startswith("?") else v for v in a.values))
            for a in first[1].actions
        )
    )
    search2.forbid(renamed)
    assert first[1] not in search2.next_batch(5)
    more = search.next_batch(50)
    assert not set(first) & set(more)


def test_new_parameters_widens_the_bound(two_fridge_problem: Problem) -> None:
    search = ForbidSearch(two_fridge_problem)
    assert search.bound == 4
    while search.search() is not None:
        pass
    assert search.exhausted_up_to == 4
    assert search.new_parameters() and search.bound == 6
    nxt = search.search()
    assert nxt is not None and len(nxt) == 6
    limited = ForbidSearch(two_fridge_problem, max_length=6)
    everything = limited.next_batch(10_000)
    assert max(len(s) for s in everything) == 6 and not limited.new_parameters()


def test_deterministic(two_fridge_problem: Problem) -> None:
    assert ForbidSearch(two_fridge_problem).next_batch(200) == ForbidSearch(two_fridge_problem).next_batch(200)


def test_renaming_invariance_on_generated_skeletons(two_fridge_problem: Problem) -> None:
    rng = random.Random(0)
    for s in ForbidSearch(two_fridge_problem).next_batch(50):
        free = sorted({v for a in s.actions for v in a.values if is_free(v)})
        numbers = list(range(len(free)))
        rng.shuffle(numbers)
        mapping = {a: f"?{a[1]}_r{n}" for a, n in zip(free, numbers, strict=True)}
        renamed = Skeleton(
            tuple(Action(a.name, a.objects, tuple(mapping.get(v, v) for v in a.values)) for a in s.actions)
        )
        assert renamed.canonical() == s
