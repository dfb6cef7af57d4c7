"""Feasibility scorers f(I, pi, G) -> [0, 1] behind one interface, and the threshold rules that use them.

Baseline scores every skeleton 1 (so refinement goes in ascending plan length); Oracle scores 1 only the
skeleton logged feasible offline. PIGI (the learned model) plugs in here with the model issue.
"""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol

from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton


class Scorer(Protocol):
    @property
    def name(self) -> str: ...

    def score(self, problem: Problem, skeletons: Sequence[Skeleton]) -> list[float]: ...


@dataclass(frozen=True)
class BaselineScorer:
    name: str = "baseline"

    def score(self, problem: Problem, skeletons: Sequence[Skeleton]) -> list[float]:
        return [1.0] * len(skeletons)


@dataclass(frozen=True)
class OracleScorer:
    """Knows which skeletons were feasible (by their learner view: action tuples)."""

    feasible: frozenset[tuple[tuple[str, ...], ...]]
    name: str = "oracle"

    def score(self, problem: Problem, skeletons: Sequence[Skeleton]) -> list[float]:
        return [1.0 if s.tuples in self.feasible else 0.0 for s in skeletons]


ThresholdRule = Literal["paper", "cascade", "none"]
CASCADE = (0.5, 0.25, 1e-4)


def select(scores: Sequence[float], rule: ThresholdRule) -> list[int]:
    """Indices of the skeletons to refine, in decreasing score (ties keep batch order: ascending length).

    - "paper": drop scores below 0.5 unless all are below it;
    - "cascade" (the authors' code): threshold 0.5, then 0.25, then 1e-4 while at most one passes;
    - "none": keep every positive score.
    Skeletons scoring 0 are never refined (Algorithm 1, line 14).
    """
    order = sorted(range(len(scores)), key=lambda i: (-scores[i], i))
    positive = [i for i in order if scores[i] > 0]
    if rule == "none":
        return positive
    if rule == "paper":
        kept = [i for i in positive if scores[i] >= 0.5]
        return kept or positive
    kept = positive
    for threshold in CASCADE:
        kept = [i for i in positive if scores[i] >= threshold]
        if len(kept) > 1:
            break
    return kept
