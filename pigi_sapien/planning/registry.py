"""The planner variants and the planning defaults that every command, script and evaluation shares.

One place for the names `--planner` accepts and for k, the timeout and the per-skeleton budgets, so
`pigi plan`, `pigi demo` and the benchmark scripts cannot drift apart.
"""

from dataclasses import dataclass
from typing import get_args

from pigi_sapien.planning.scorers import ThresholdRule

PLANNERS = ("baseline", "oracle")
THRESHOLD_RULES: tuple[str, ...] = get_args(ThresholdRule)


@dataclass(frozen=True)
class PlannerDefaults:
    k: int = 100  # skeletons per batch
    timeout: float = 300.0  # planning seconds in all
    rule: ThresholdRule = "paper"
    skeleton_seconds: float = 40.0  # refinement time cap per skeleton (a safety net)
    skeleton_samples: int = 150  # binder samples per skeleton
    max_length: int = 30  # longest skeleton, in actions
