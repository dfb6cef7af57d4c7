"""BATCH-SORTED-TAMP (the paper's Algorithm 1): search a batch of k distinct skeletons, score them, refine
in the rule's order (by default decreasing score / expected cost: `scorers.select`), return the first bound
plan. Refinement is injected, so this stays free of geometry.
"""

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Generic, TypeVar

from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton
from pigi_sapien.planning.forbid_search import ForbidSearch
from pigi_sapien.planning.registry import PlannerDefaults
from pigi_sapien.planning.scorers import Scorer, ThresholdRule, estimate, select

log = logging.getLogger(__name__)
Plan = TypeVar("Plan")
_DEFAULTS = PlannerDefaults()


@dataclass
class Attempt:
    skeleton: Skeleton
    score: float
    feasible: bool
    seconds: float
    reason: str = ""
    rank: int = 0  # the skeleton's place in FORBID-SEARCH order (0: the first found)


@dataclass
class TampResult(Generic[Plan]):
    plan: Plan | None
    attempts: list[Attempt] = field(default_factory=list)
    batches: int = 0
    skeletons_found: int = 0
    search_seconds: float = 0.0
    scoring_seconds: float = 0.0
    refine_seconds: float = 0.0
    status: str = ""  # "solved", "timeout", "exhausted", "skeleton limit"
    solution_rank: int | None = None  # the bound skeleton's place in FORBID-SEARCH order (0: the first found)

    @property
    def skipped(self) -> int:
        """Skeletons found before the solution, in search order (Baseline's order), that were not refined."""
        if self.solution_rank is None:
            return 0
        # PIGI may refine skeletons found after the solution (a higher score in the same batch): only the
        # refined ones found before it count against the skeletons found before it
        refined_before = sum(a.rank < self.solution_rank for a in self.attempts)
        return self.solution_rank - refined_before

    @property
    def total_seconds(self) -> float:
        return self.search_seconds + self.scoring_seconds + self.refine_seconds

    @property
    def false_positives(self) -> int:
        """Skeletons refined that turned out infeasible."""
        return sum(not a.feasible for a in self.attempts)


# refine(skeleton, seconds left before the overall timeout) -> (bound plan or None, failure reason)
RefineFn = Callable[[Skeleton, float], tuple[Plan | None, str]]


def batch_sorted_tamp(
    problem: Problem,
    scorer: Scorer,
    refine: RefineFn[Plan],
    k: int = _DEFAULTS.k,
    timeout: float = _DEFAULTS.timeout,
    rule: ThresholdRule = _DEFAULTS.rule,
    max_length: int = _DEFAULTS.max_length,
    max_skeletons: int = _DEFAULTS.max_skeletons,
) -> TampResult[Plan]:
    """Plan until a skeleton binds, the skeletons run out (up to `max_length`), `max_skeletons` have been
    found, or `timeout` seconds pass.

    The timeout is checked before each refinement, and each refinement is told the seconds left so that
    it stops there too: the whole run ends close to `timeout`. `max_skeletons` bounds the search's memory
    (it remembers every skeleton it returned, about 5 kB each): a scorer that scores every skeleton 0 (an
    Oracle whose one skeleton failed) would otherwise search millions in the timeout.
    """
    start = time.perf_counter()
    search = ForbidSearch(problem, max_length=max_length)
    result: TampResult[Plan] = TampResult(None)

    def seconds_left() -> float:
        return timeout - (time.perf_counter() - start)

    def out_of_time() -> bool:
        return seconds_left() <= 0

    while not out_of_time():
        t0 = time.perf_counter()
        if result.skeletons_found >= max_skeletons:
            result.status = "skeleton limit"
            return result
        batch = search.next_batch(min(k, max_skeletons - result.skeletons_found))
        result.search_seconds += time.perf_counter() - t0
        if not batch:
            result.status = "exhausted"
            return result
        result.batches += 1
        offset = result.skeletons_found
        result.skeletons_found += len(batch)
        t0 = time.perf_counter()
        estimates = estimate(scorer, problem, batch)
        scores = estimates.scores
        result.scoring_seconds += time.perf_counter() - t0
        for index in select(scores, rule, estimates.costs):
            if out_of_time():
                break
            skeleton = batch[index]
            t0 = time.perf_counter()
            plan, reason = refine(skeleton, seconds_left())
            seconds = time.perf_counter() - t0
            result.refine_seconds += seconds
            result.attempts.append(
                Attempt(skeleton, scores[index], plan is not None, seconds, reason, rank=offset + index)
            )
            log.info(
                "%s %.2f %s (%.1f s)",
                "bound" if plan is not None else "failed",
                scores[index],
                skeleton.compact,
                seconds,
            )
            if plan is not None:
                result.plan = plan
                result.status = "solved"
                result.solution_rank = offset + index
                return result
    result.status = "timeout"
    return result
