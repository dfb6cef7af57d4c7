"""The planner variants and the planning defaults that every command, script and evaluation shares.

One place for the names `--planner` accepts and for k, the timeout and the per-skeleton budgets, so
`pigi plan`, `pigi demo` and the benchmark scripts cannot drift apart.
"""

from dataclasses import dataclass
from typing import get_args

from pigi_sapien.planning.scorers import ThresholdRule


@dataclass(frozen=True)
class PlannerSpec:
    name: str
    description: str
    learned: bool = False  # scores with a PIGINet checkpoint
    binary: bool = False  # PIGI-0/1: accept a skeleton when its score reaches `PlannerDefaults.accept`


# Every planner variant by name (the paper's section 6): `--planner`, its help, the evaluation read this.
PLANNERS: dict[str, PlannerSpec] = {
    p.name: p
    for p in (
        PlannerSpec("baseline", "every skeleton scores 1: refine in ascending plan length"),
        PlannerSpec("oracle", "refine only the skeleton a solved plan.json bound (--oracle)"),
        PlannerSpec("pigi", "order by PIGINet's probability over its expected cost (--threshold)", learned=True),
        PlannerSpec(
            "pigi01", "accept what PIGINet scores >= the accept threshold; ascending length", learned=True, binary=True
        ),
    )
}
THRESHOLD_RULES: tuple[str, ...] = get_args(ThresholdRule)


@dataclass(frozen=True)
class PlannerDefaults:
    k: int = 100  # skeletons per batch
    timeout: float = 300.0  # planning seconds in all
    # Refinement order: decreasing feasibility / expected cost (`scorers.select`). The paper's rule (decreasing
    # feasibility, below 0.5 dropped) chose 12-action plans over 6-action ones on near-saturated scores.
    rule: ThresholdRule = "cost"
    skeleton_seconds: float = 40.0  # refinement time cap per skeleton (a safety net)
    skeleton_samples: int = 150  # binder samples per skeleton
    max_length: int = 30  # longest skeleton, in actions
    max_skeletons: int = 100_000  # skeletons searched per problem at most (bounds the search's memory)
    accept: float = 0.5  # PIGI-0/1's threshold
