"""Replay: what an ordering of a test problem's recorded skeletons would have cost, from the labels and
the per-skeleton refinement effort the dataset recorded, without planning again.

A planner's ordering is `planning.scorers.select(scores, rule, costs)` of its estimates for the recorded batch
(the same function `batch_sorted_tamp` refines by), so Baseline (every score 1), PIGI, PIGI-0/1 and any
new rule replay exactly as they would choose; the two oracles are score vectors too (the first feasible
skeleton in Baseline's order; the cheapest feasible one). The cost of an ordering is the seconds and
binder samples (machine-independent) of every skeleton refined up to and including the first feasible.

Bias, stated: effort was recorded refining the skeletons in Baseline's order with shared prefixes
remembered (`run.json`'s `remembered_seconds`), so a skeleton whose prefix an earlier one had bound cost
less than it would first in another order; and the recorded batch is the first K skeletons found, so a
problem with no feasible skeleton among those the ordering refines counts as unsolved here, where live
planning would search a next batch.
"""

from collections.abc import Sequence
from dataclasses import dataclass

from pigi_sapien.data.record import ProblemRecord
from pigi_sapien.planning.scorers import ThresholdRule, select


@dataclass(frozen=True)
class RecordedSkeleton:
    feasible: bool
    seconds: float  # refinement wall-clock when the dataset was labelled
    samples: int  # binder samples drawn
    length: int  # actions


@dataclass(frozen=True)
class ProblemEffort:
    """One test problem's recorded batch, in FORBID-SEARCH (Baseline's) order."""

    task: str
    seed: int
    skeletons: tuple[RecordedSkeleton, ...]

    @staticmethod
    def of(record: ProblemRecord) -> "ProblemEffort":
        seconds = [float(s) for s in record.run.get("skeleton_seconds", [])]
        if len(seconds) != len(record.labels):
            raise ValueError(
                f"{record.task} problem {record.seed}: {len(seconds)} recorded refinement times for "
                f"{len(record.labels)} skeletons (a dataset labelled before skeleton_seconds was recorded?)"
            )
        return ProblemEffort(
            record.task,
            record.seed,
            tuple(
                RecordedSkeleton(bool(label.label), t, label.samples, len(label.skeleton))
                for label, t in zip(record.labels, seconds, strict=True)
            ),
        )

    @property
    def solvable(self) -> bool:
        return any(s.feasible for s in self.skeletons)


@dataclass(frozen=True)
class ReplayOutcome:
    solved: bool
    seconds: float
    samples: int
    refined: int
    false_positives: int  # skeletons refined that did not bind
    false_positive_seconds: float
    plan_length: int | None  # of the skeleton that bound
    choice: int | None  # its index in the recorded batch


def replay_order(effort: ProblemEffort, order: Sequence[int]) -> ReplayOutcome:
    """Refine the recorded skeletons in `order` until one is feasible."""
    seconds = wasted = 0.0
    samples = 0
    for count, index in enumerate(order, 1):
        skeleton = effort.skeletons[index]
        seconds += skeleton.seconds
        samples += skeleton.samples
        if skeleton.feasible:
            return ReplayOutcome(True, seconds, samples, count, count - 1, wasted, skeleton.length, index)
        wasted += skeleton.seconds
    return ReplayOutcome(False, seconds, samples, len(order), len(order), wasted, None, None)


def replay_scores(
    effort: ProblemEffort, scores: Sequence[float], rule: ThresholdRule, costs: Sequence[float] | None = None
) -> ReplayOutcome:
    """What a planner scoring the batch with `scores` (and expecting `costs`; plan lengths by default, as
    `planning.scorers.estimate` gives for a scorer without costs) would have refined, and at what cost."""
    if len(scores) != len(effort.skeletons):
        raise ValueError(f"{len(scores)} scores for {len(effort.skeletons)} recorded skeletons")
    return replay_order(effort, select(scores, rule, lengths(effort) if costs is None else costs))


def lengths(effort: ProblemEffort) -> list[float]:
    """The recorded skeletons' plan lengths: the expected costs of a scorer that predicts none."""
    return [float(s.length) for s in effort.skeletons]


def baseline_scores(effort: ProblemEffort) -> list[float]:
    """f = 1: ascending length, which is the recorded (search) order."""
    return [1.0] * len(effort.skeletons)


def first_feasible_scores(effort: ProblemEffort) -> list[float]:
    """The oracle of the paper (and of `pigi plan --planner oracle`): only the skeleton logged feasible first
    in Baseline's order scores."""
    first = next((i for i, s in enumerate(effort.skeletons) if s.feasible), None)
    return [1.0 if i == first else 0.0 for i in range(len(effort.skeletons))]


def cheapest_feasible_scores(effort: ProblemEffort) -> list[float]:
    """A lower bound on any ordering: only the feasible skeleton that took the least refinement scores."""
    feasible = [i for i, s in enumerate(effort.skeletons) if s.feasible]
    cheapest = min(feasible, key=lambda i: (effort.skeletons[i].seconds, i)) if feasible else None
    return [1.0 if i == cheapest else 0.0 for i in range(len(effort.skeletons))]
