"""Feasibility scorers f(I, pi, G) -> [0, 1] behind one interface, and the threshold rules that use them.

Baseline scores every skeleton 1 (so refinement goes in ascending plan length); Oracle scores 1 only the
skeleton logged feasible offline; PIGI (`learning.scorer`) scores with the learned model.

A learned scorer also needs to see the scene: a `SceneScorer` is handed a `SceneView` (a key for the
scene's content and its objects' crop images, as files) before it scores that scene's problem. The view
is a protocol of plain paths, so this layer stays free of geometry and rendering.
"""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Protocol, runtime_checkable

from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton


class Scorer(Protocol):
    @property
    def name(self) -> str: ...

    def score(self, problem: Problem, skeletons: Sequence[Skeleton]) -> list[float]: ...


class SceneView(Protocol):
    @property
    def key(self) -> str:
        """A content hash of what the crops are rendered from: equal keys, equal crops."""
        ...

    def crops(self) -> Mapping[str, Path]:
        """Object name -> its crop image (rendered on first use)."""
        ...

    def windows(self) -> Mapping[str, tuple[float, float, float, float]]:
        """Object name -> where its crop sits in the scene picture (u0, v0, u1, v1 over its width, height)."""
        ...


@runtime_checkable
class SceneScorer(Protocol):
    """A scorer that must see the scene: `with_scene` gives one bound to a problem's scene."""

    @property
    def name(self) -> str: ...

    def with_scene(self, scene: SceneView) -> Scorer: ...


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


@runtime_checkable
class CostScorer(Protocol):
    """A scorer that also predicts what refining each skeleton costs (e.g. its binder samples, bound or not)."""

    @property
    def name(self) -> str: ...

    def score(self, problem: Problem, skeletons: Sequence[Skeleton]) -> list[float]: ...

    def estimate(self, problem: Problem, skeletons: Sequence[Skeleton]) -> "Estimates": ...


@dataclass(frozen=True)
class Estimates:
    scores: list[float]  # feasibility, as `Scorer.score`
    costs: list[float]  # expected refinement cost, in any unit shared by the batch (samples, actions)


def estimate(scorer: Scorer, problem: Problem, skeletons: Sequence[Skeleton]) -> Estimates:
    """Scores and expected costs: the scorer's own where it predicts costs (`CostScorer`), else the plan
    length stands for the cost (refinement binds every action, so longer plans cost more to try)."""
    if isinstance(scorer, CostScorer):
        return scorer.estimate(problem, skeletons)
    return Estimates(scorer.score(problem, skeletons), [float(len(s.actions)) for s in skeletons])


def accept_scores(probabilities: Sequence[float], accept: float) -> list[float]:
    """PIGI-0/1: 1 at or above `accept`, 0 below."""
    return [1.0 if p >= accept else 0.0 for p in probabilities]


ThresholdRule = Literal["cost", "paper", "cascade", "none"]
CASCADE = (0.5, 0.25, 1e-4)


def select(scores: Sequence[float], rule: ThresholdRule, costs: Sequence[float] | None = None) -> list[int]:
    """Indices of the skeletons to refine, in order. Skeletons scoring 0 are never refined (Algorithm 1,
    line 14); ties keep batch order (ascending length).

    - "cost": every positive score, in decreasing score / cost: refining alternatives until one succeeds,
      this order minimises the expected cost to the first success (for independent outcomes with success
      probability p_i and cost c_i, descending p_i / c_i). A 0.995 12-action plan no longer goes before a
      0.987 6-action one; with every score 1 (Baseline) it is ascending cost. Needs `costs`;
    - "paper": decreasing score; drop scores below 0.5 unless all are below it;
    - "cascade" (the authors' code): threshold 0.5, then 0.25, then 1e-4 while at most one passes;
    - "none": every positive score, in decreasing score.
    """
    if rule == "cost":
        if costs is None or len(costs) != len(scores):
            raise ValueError("the cost rule needs one expected cost per score")
        ratio = [s / max(c, 1e-9) for s, c in zip(scores, costs, strict=True)]
        return sorted((i for i in range(len(scores)) if scores[i] > 0), key=lambda i: (-ratio[i], i))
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
