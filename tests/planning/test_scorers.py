import pytest

from pigi_sapien.domain.terms import Action, Skeleton
from pigi_sapien.planning.scorers import BaselineScorer, OracleScorer, select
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


def test_baseline_and_oracle() -> None:
    problem = one_door_problem()
    a = Skeleton(
        (Action("move", (), ("q0", "?q1")), Action("pick", ("tomato1", "fridge1:space1"), ("p0", "?q1", "?g1", "?t1")))
    )
    b = Skeleton(
        (*a.actions[:1], Action("pull_open", ("fridge1:door1",), ("a0", "?a1", "?q1", "?g1", "?t1")), *a.actions)
    )
    assert BaselineScorer().score(problem, [a, b]) == [1.0, 1.0]
    assert OracleScorer(frozenset({b.tuples})).score(problem, [a, b]) == [0.0, 1.0]
