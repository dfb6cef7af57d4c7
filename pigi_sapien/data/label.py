"""Label one problem: sample its scene, take the first K skeletons of FORBID-SEARCH, refine and label them.

    record = label_problem(config, seed, LabelSettings())

A label is what SAMPLE-PLAN decides under a budget of samples (the wall-clock cap is a safety net whose
labels are marked uncertain), with each binding attempt seeded by where it is in its skeleton: so a label
is a function of (task, seed, skeleton, settings), whatever else was refined and however busy the machine
is. The scene is restored before each skeleton. "solutions" mode reproduces the authors' labels: refine
in Baseline order (ascending length) until the first solution, label it 1 and every other skeleton 0.
"""

import logging
import resource
import time
from dataclasses import dataclass, field
from typing import Any

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.data.record import ProblemRecord, SkeletonLabel
from pigi_sapien.data.session import ProblemSession
from pigi_sapien.data.settings import CERTAINTY, LabelSettings
from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton
from pigi_sapien.motion.bind_memo import BindMemo
from pigi_sapien.motion.refine import BoundPlan, RefineFailure, sample_plan
from pigi_sapien.planning.forbid_search import ForbidSearch
from pigi_sapien.world.spec import SceneSpec

log = logging.getLogger(__name__)


@dataclass
class _Clock:
    parts: dict[str, float] = field(default_factory=dict)

    def add(self, part: str, since: float) -> float:
        now = time.perf_counter()
        self.parts[part] = self.parts.get(part, 0.0) + now - since
        return now


def first_skeletons(problem: Problem, settings: LabelSettings) -> list[Skeleton]:
    return ForbidSearch(problem, max_length=settings.max_length).next_batch(settings.skeletons)


def label_problem(
    config: TaskConfig, seed: int, settings: LabelSettings, spec: SceneSpec | None = None
) -> ProblemRecord:
    """The labelled record of problem `seed` of the task (its `run` part holds seconds and memory); with
    `spec`, of that recorded scene rather than one sampled again (`ProblemSession.rebuild`)."""
    clock = _Clock()
    t = time.perf_counter()
    session = ProblemSession.open(config, seed) if spec is None else ProblemSession.rebuild(config, seed, spec)
    problem, ctx = session.problem, session.ctx
    t = clock.add("scene", t)
    skeletons = first_skeletons(problem, settings)
    t = clock.add("search", t)
    memo = BindMemo(seed) if settings.share_prefixes else None
    initial = ctx.snapshot()
    outcomes: dict[int, BoundPlan | RefineFailure] = {}
    seconds = [0.0] * len(skeletons)  # per skeleton, in the skeletons' order (0 for one not refined)
    for index in _refine_order(skeletons, settings):
        began = time.perf_counter()
        outcome = sample_plan(ctx, problem, skeletons[index], settings.budget, memo=memo)
        seconds[index] = time.perf_counter() - began
        outcomes[index] = outcome
        ctx.restore(initial)  # a bound plan leaves the scene in its final state
        if settings.labels == "solutions" and isinstance(outcome, BoundPlan):
            break
    clock.add("refinement", t)
    labels = [_label(skeletons[i], outcomes.get(i), settings) for i in range(len(skeletons))]
    bound = [o for o in outcomes.values() if isinstance(o, BoundPlan)]
    plan = min(bound, key=lambda p: (len(p.skeleton), skeletons.index(p.skeleton))) if bound else None
    run: dict[str, Any] = {
        "seconds": {**clock.parts, **{f"bind {k}": v for k, v in sorted(ctx.bind_seconds.items())}},
        "skeleton_seconds": seconds,
        "remembered_attempts": memo.hits if memo is not None else 0,
        "remembered_seconds": memo.saved_seconds if memo is not None else 0.0,  # what sharing saved
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }
    log.info("%s seed %d: %d/%d feasible", config.task, seed, sum(x.label for x in labels), len(labels))
    return ProblemRecord(config.task, seed, session.spec.to_json(), problem.to_json(), labels, _plan_json(plan), run)


def _refine_order(skeletons: list[Skeleton], settings: LabelSettings) -> list[int]:
    """Every skeleton in search order; in solutions mode, Baseline's order (ascending length, ties in order)."""
    order = list(range(len(skeletons)))
    if settings.labels == "solutions":
        order.sort(key=lambda i: (len(skeletons[i]), i))
    return order


def _label(skeleton: Skeleton, outcome: BoundPlan | RefineFailure | None, settings: LabelSettings) -> SkeletonLabel:
    if outcome is None:  # solutions mode, after the first solution
        return SkeletonLabel(skeleton, 0, CERTAINTY["not refined"], "not refined", "", 0, 0)
    if isinstance(outcome, BoundPlan):
        return SkeletonLabel(skeleton, 1, CERTAINTY[""], "", "", outcome.samples, outcome.bindings)
    return SkeletonLabel(
        skeleton, 0, CERTAINTY[outcome.ended], outcome.ended, str(outcome), outcome.samples, outcome.bindings
    )


def _plan_json(plan: BoundPlan | None) -> dict[str, Any] | None:
    if plan is None:
        return None
    return {
        "skeleton": plan.skeleton.to_json(),
        "actions": [a.to_json() for a in plan.actions],
        "values": {name: [round(float(v), 6) for v in value] for name, value in sorted(plan.values.items())},
    }
