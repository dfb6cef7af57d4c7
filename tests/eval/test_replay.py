"""Replay against hand-computed costs and against the committed test sets' recorded effort."""

from pathlib import Path

import pytest

from pigi_sapien.data.store import open_dataset
from pigi_sapien.eval.replay import (
    ProblemEffort,
    RecordedSkeleton,
    baseline_scores,
    cheapest_feasible_scores,
    first_feasible_scores,
    replay_order,
    replay_scores,
)
from pigi_sapien.planning.scorers import accept_scores

REPO = Path(__file__).resolve().parents[2]
TEST_SET = REPO / "datasets" / "two_fridge_pick" / "test"

# five skeletons in search order: two cheap refutations, an expensive budget failure, two feasible ones
EFFORT = ProblemEffort(
    "t",
    0,
    (
        RecordedSkeleton(False, 0.01, 2, 2),
        RecordedSkeleton(False, 0.02, 3, 4),
        RecordedSkeleton(False, 9.0, 150, 6),
        RecordedSkeleton(True, 3.0, 40, 6),
        RecordedSkeleton(True, 1.0, 20, 8),
    ),
)


def test_baseline_refines_in_search_order_until_the_first_feasible() -> None:
    out = replay_scores(EFFORT, baseline_scores(EFFORT), "paper")
    assert out.solved and out.choice == 3 and out.plan_length == 6
    assert out.seconds == pytest.approx(0.01 + 0.02 + 9.0 + 3.0) and out.samples == 2 + 3 + 150 + 40
    assert out.refined == 4 and out.false_positives == 3 and out.false_positive_seconds == pytest.approx(9.03)


def test_the_oracles_refine_exactly_one_skeleton() -> None:
    first = replay_scores(EFFORT, first_feasible_scores(EFFORT), "paper")
    assert (first.refined, first.false_positives, first.choice, first.seconds) == (1, 0, 3, 3.0)
    cheapest = replay_scores(EFFORT, cheapest_feasible_scores(EFFORT), "paper")
    assert (cheapest.refined, cheapest.choice, cheapest.seconds) == (1, 4, 1.0)


def test_a_scored_order_follows_the_planners_selection_rule() -> None:
    scores = [0.9, 0.2, 0.95, 0.6, 0.4]  # paper rule: 0.95, 0.9, 0.6 refined; below 0.5 dropped
    out = replay_scores(EFFORT, scores, "paper")
    assert out.choice == 3 and out.refined == 3 and out.seconds == pytest.approx(9.0 + 0.01 + 3.0)
    nothing = replay_scores(EFFORT, [0.9, 0.95, 0.7, 0.1, 0.2], "paper")  # both feasible ones dropped
    assert not nothing.solved and nothing.refined == 3 and nothing.plan_length is None
    binary = replay_scores(EFFORT, accept_scores([0.1, 0.2, 0.3, 0.7, 0.9], 0.5), "paper")
    assert binary.choice == 3 and binary.refined == 1  # PIGI-0/1: accepted ones in ascending length
    assert replay_order(EFFORT, []).refined == 0


def test_the_cost_rule_weighs_probability_against_expected_cost() -> None:
    """Near-saturated scores no longer decide alone: 0.99 at 8 actions goes after 0.95 at 6 (0.99/8 <
    0.95/6). With predicted costs, two unlikely skeletons that are refuted in milliseconds are worth trying
    first, and the 8-action one expected to cost 1 s goes before the 6-action one expected to cost 3 s."""
    scores = [0.05, 0.05, 0.3, 0.95, 0.99]
    by_length = replay_scores(EFFORT, scores, "cost")
    assert by_length.choice == 3 and by_length.refined == 1 and by_length.plan_length == 6
    by_cost = replay_scores(EFFORT, scores, "cost", [0.01, 0.02, 9.0, 3.0, 1.0])
    assert by_cost.choice == 4 and by_cost.refined == 3 and by_cost.seconds == pytest.approx(1.03)
    assert replay_scores(EFFORT, baseline_scores(EFFORT), "cost") == replay_scores(
        EFFORT, baseline_scores(EFFORT), "paper"
    )  # every score 1: ascending length, Baseline's order either way


@pytest.mark.skipif(not TEST_SET.is_dir(), reason="the committed two_fridge_pick test set is not here")
def test_replayed_baseline_effort_equals_the_recorded_effort() -> None:
    """On a committed test set: Baseline's replay costs the recorded seconds of every skeleton up to the first
    one labelled feasible, and chooses the dataset's own shortest bound plan."""
    folder = open_dataset(TEST_SET)
    for seed in folder.seeds()[:10]:
        record = folder.read(seed)
        effort = ProblemEffort.of(record)
        out = replay_scores(effort, baseline_scores(effort), "paper")
        first = next(i for i, label in enumerate(record.labels) if label.label)
        assert out.seconds == pytest.approx(sum(record.run["skeleton_seconds"][: first + 1]))
        assert out.samples == sum(label.samples for label in record.labels[: first + 1])
        assert record.plan is not None and out.plan_length == record.plan["skeleton"]["length"]
        assert replay_scores(effort, first_feasible_scores(effort), "paper").seconds <= out.seconds
