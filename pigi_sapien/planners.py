"""One place that builds a planner's scorer from its name (`planning.registry.PLANNERS`), for `pigi plan`,
`pigi demo`, `pigi eval` and the benchmark scripts, as predicators' `create_approach` does.

    scorer = create_scorer("pigi", "two_fridge_in_real")   # the task's shipped model (its base task's)
    scorer = create_scorer("oracle", task, oracle={skeleton_tuples})

A missing or bad checkpoint fails here in one line, before any scene is built. The learned planners are
imported only when asked for, so Baseline and Oracle never load torch.
"""

import sys
from collections.abc import Iterable
from pathlib import Path

from pigi_sapien.errors import PigiError
from pigi_sapien.planning.registry import PLANNERS, PlannerDefaults
from pigi_sapien.planning.scorers import BaselineScorer, OracleScorer, Scorer

_DEFAULTS = PlannerDefaults()
LearnerSkeleton = tuple[tuple[str, ...], ...]  # a skeleton as action tuples (`Skeleton.tuples`)


def create_scorer(
    planner: str,
    task: str,
    checkpoint: Path | None = None,
    oracle: Iterable[LearnerSkeleton] | None = None,
    defaults: PlannerDefaults = _DEFAULTS,
    warn: bool = True,
) -> Scorer:
    """The scorer of `planner` for problems of `task`. `checkpoint`: the learned planners' model (default:
    the task's shipped one); `oracle`: the skeletons the Oracle knows to be feasible. `warn`: say on stderr
    when a per-task model scores another task."""
    spec = PLANNERS.get(planner)
    if spec is None:
        raise PigiError(f"unknown planner {planner!r}; choose from {', '.join(PLANNERS)}")
    if checkpoint is not None and not spec.learned:
        raise PigiError(f"a checkpoint is for the learned planners, not {planner!r}")
    if spec.learned:
        from pigi_sapien.learning.scorer import PigiScorer, shipped_checkpoint, task_mismatch

        path = checkpoint or shipped_checkpoint(task)
        scorer = PigiScorer.load(path, accept=defaults.accept if spec.binary else None)
        warning = task_mismatch(scorer.checkpoint, path, task)
        if warn and warning is not None:
            print(f"pigi: warning: {warning}", file=sys.stderr)
        return scorer
    if planner == "oracle":
        if oracle is None:
            raise PigiError("the oracle planner needs the skeleton it knows is feasible")
        return OracleScorer(frozenset(oracle))
    return BaselineScorer()
