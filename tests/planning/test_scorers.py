import pytest

from pigi_sapien.domain.terms import Action, Skeleton
from pigi_sapien.planning.scorers import BaselineScorer, Estimates, OracleScorer, estimate, select
from tests.domain.builders import one_door_problem


@pytest.mark.parametrize(
    ("scores", "rule", "expected"),
    [
        ([0.9, 0.2, 0.6], "paper", [0, 2]),
        ([0.2, 0.3, 0.1], "paper", [1, 0, 2]),  # all below 0.5: keep all, by score
        ([0.2, 0.0, 0.1], "paper", [0, 2]),  # a zero is never refined
        ([0.9, 0.3, 0.26], "cascade", [0, 1, 2]),  # one passes 0.5, so drop to 0.25
        ([0.9, 0.6, 0.3], "cascade", [0, 1]),
        ([0.1, 0.001, 0.01], "cascade", [0, 2, 1]),  # down to 1e-4
        ([1.0, 1.0, 1.0], "paper", [0, 1, 2]),  # ties keep batch order (ascending length)
        ([0.4, 0.0, 0.7], "none", [2, 0]),
    ],
)
def test_threshold_rules(scores: list[float], rule: str, expected: list[int]) -> None:
    assert select(scores, rule) == expected  # type: ignore[arg-type]


def _pick_and_pull_then_pick() -> tuple[Skeleton, Skeleton]:
    a = Skeleton(
        (Action("move", (), ("q0", "?q1")), Action("pick", ("tomato1", "fridge1:space1"), ("p0", "?q1", "?g1", "?t1")))
    )
    b = Skeleton(
        (*a.actions[:1], Action("pull_open", ("fridge1:door1",), ("a0", "?a1", "?q1", "?g1", "?t1")), *a.actions)
    )
    return a, b


def test_baseline_and_oracle() -> None:
    problem = one_door_problem()
    a, b = _pick_and_pull_then_pick()
    assert BaselineScorer().score(problem, [a, b]) == [1.0, 1.0]
    assert OracleScorer(frozenset({b.tuples})).score(problem, [a, b]) == [0.0, 1.0]


@pytest.mark.parametrize(
    ("scores", "costs", "expected"),
    [
        ([0.9, 0.99], [6.0, 12.0], [0, 1]),  # 0.15 per action against 0.0825: the short plan first
        ([0.9, 0.5], [6.0, 1.0], [1, 0]),  # an unsure skeleton that is cheap to try goes first
        ([1.0, 1.0, 1.0], [4.0, 4.0, 6.0], [0, 1, 2]),  # Baseline: ascending cost, ties in batch order
        ([0.3, 0.0, 0.2], [1.0, 0.1, 1.0], [0, 2]),  # a zero is never refined, however cheap
    ],
)
def test_the_cost_rule_orders_by_probability_over_cost(
    scores: list[float], costs: list[float], expected: list[int]
) -> None:
    assert select(scores, "cost", costs) == expected


def test_the_cost_rule_needs_a_cost_per_score() -> None:
    with pytest.raises(ValueError, match="one expected cost per score"):
        select([0.5, 0.6], "cost")
    with pytest.raises(ValueError, match="one expected cost per score"):
        select([0.5, 0.6], "cost", [1.0])


def test_a_scorer_without_costs_is_estimated_by_plan_length() -> None:
    problem = one_door_problem()
    a, b = _pick_and_pull_then_pick()
    assert estimate(BaselineScorer(), problem, [a, b]) == Estimates([1.0, 1.0], [2.0, 4.0])
