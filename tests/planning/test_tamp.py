"""Algorithm 1's loop logic, with refinement scripted per skeleton (the real refinement is tested in
tests/motion); here what matters is which skeletons get refined, in which order, and what is reported."""

from pigi_sapien.domain.terms import Skeleton
from pigi_sapien.planning.forbid_search import ForbidSearch
from pigi_sapien.planning.scorers import BaselineScorer, OracleScorer
from pigi_sapien.planning.tamp import batch_sorted_tamp
from tests.domain.builders import one_door_problem


def _door_then_pick(s: Skeleton) -> bool:
    return s.compact == "move pull_open(fridge1:door1) move pick(tomato1,fridge1:space1)"


def test_baseline_refines_in_ascending_length_until_one_binds() -> None:
    problem = one_door_problem()
    seen: list[Skeleton] = []

    def refine(s: Skeleton, seconds_left: float) -> tuple[str | None, str]:
        seen.append(s)
        return ("bound", "") if _door_then_pick(s) else (None, "collision with fridge1:door1")

    result = batch_sorted_tamp(problem, BaselineScorer(), refine, k=10, timeout=10)
    assert result.status == "solved" and result.plan == "bound"
    assert [len(s) for s in seen] == [2, 4]
    assert result.false_positives == 1
    assert result.attempts[0].reason == "collision with fridge1:door1"
    assert result.solution_rank == 1 and result.skipped == 0


def test_oracle_refines_only_the_feasible_skeleton() -> None:
    problem = one_door_problem(cheese=True)
    target = next(s for s in ForbidSearch(problem).next_batch(20) if _door_then_pick(s))
    seen: list[Skeleton] = []

    def refine(s: Skeleton, seconds_left: float) -> tuple[str | None, str]:
        seen.append(s)
        return "bound", ""

    result = batch_sorted_tamp(problem, OracleScorer(frozenset({target.tuples})), refine, k=5, timeout=10)
    assert seen == [target] and result.false_positives == 0
    order = [s for s in ForbidSearch(problem).next_batch(20)]
    assert result.solution_rank == order.index(target) and result.skipped == order.index(target)


def test_exhausted_and_timeout() -> None:
    problem = one_door_problem()

    def never(skeleton: Skeleton, left: float) -> tuple[str | None, str]:
        return None, "no IK"

    result = batch_sorted_tamp(problem, BaselineScorer(), never, k=5, timeout=10, max_length=6)
    assert result.status == "exhausted" and len(result.attempts) == 2  # the only two skeletons up to 6
    slow = batch_sorted_tamp(problem, BaselineScorer(), never, k=5, timeout=0.0)
    assert slow.status == "timeout" and slow.plan is None


class _LaterFirst:
    """Scores skeletons by their place in search order: a learned scorer that prefers longer plans."""

    name = "later-first"

    def score(self, problem: object, skeletons: list[Skeleton]) -> list[float]:
        return [0.6 + 0.01 * i for i in range(len(skeletons))]


def test_skipped_counts_only_unrefined_skeletons_found_before_the_solution() -> None:
    """Solved in a later batch after refining skeletons found after the solution (PIGI's order): the count of
    skipped skeletons is the solution's rank less the refined skeletons ranked before it, never negative."""
    problem = one_door_problem(cheese=True)
    order = ForbidSearch(problem).next_batch(12)
    target = order[4]  # in the second batch of 3: refined after order[5], which scores higher
    seen: list[Skeleton] = []

    def refine(s: Skeleton, seconds_left: float) -> tuple[str | None, str]:
        seen.append(s)
        return ("bound", "") if s == target else (None, "no IK")

    result = batch_sorted_tamp(problem, _LaterFirst(), refine, k=3, timeout=10, rule="paper")  # type: ignore[arg-type]
    assert result.status == "solved" and result.batches == 2
    assert seen == [order[2], order[1], order[0], order[5], order[4]]
    assert [a.rank for a in result.attempts] == [2, 1, 0, 5, 4]
    assert result.solution_rank == 4
    refined_before = {a.rank for a in result.attempts if a.rank < 4}
    assert result.skipped == 4 - len(refined_before) == 1  # order[3], never refined
    assert result.false_positives == len(result.attempts) - 1


def test_the_skeleton_limit_stops_a_search_that_refines_nothing() -> None:
    """A scorer that scores every skeleton 0 refines none: the search stops at `max_skeletons` (its memory
    grows with every skeleton it returns), not at the timeout, and says so."""
    problem = one_door_problem(cheese=True)

    def refine(s: Skeleton, seconds_left: float) -> tuple[str | None, str]:
        raise AssertionError("nothing scores above 0")

    nothing = OracleScorer(frozenset())
    assert len(ForbidSearch(problem).next_batch(11)) == 11  # more than the limit to find
    result = batch_sorted_tamp(problem, nothing, refine, k=4, timeout=60, max_skeletons=10)
    assert result.status == "skeleton limit" and result.skeletons_found == 10 and result.batches == 3
    assert result.plan is None and not result.attempts
