"""One result row per problem, planner and refinement: what `results.csv` holds and the report reads.

Seconds split as BATCH-SORTED-TAMP measures them (search, scoring, refinement; their sum is `seconds`);
scoring includes rendering and encoding the scene's crops, which a learned planner does once per problem.
In replay, `seconds` is the recorded refinement effort of the skeletons the ordering refines, and
`samples` the binder samples they drew (machine-independent).
"""

from dataclasses import asdict, dataclass, fields
from typing import Any

from pigi_sapien.eval.replay import ReplayOutcome


@dataclass(frozen=True)
class Row:
    set: str  # the task set (config.registry.TASK_SETS)
    seed: int
    planner: str  # the variant's name
    refinement: str  # "ours", "plain"; "recorded" in replay
    mode: str
    status: str  # "solved", "timeout", "exhausted", "unsolved" (replay), "no oracle"
    solved: bool
    seconds: float
    search_seconds: float
    scoring_seconds: float
    refine_seconds: float
    samples: int  # binder samples the refined skeletons drew (replay; -1 in live)
    refined: int  # skeletons refined
    false_positives: int  # refined skeletons that did not bind
    false_positive_seconds: float
    skipped: int  # skeletons found before the solution, not refined
    plan_length: int | None
    solvable: bool  # the test set records a feasible skeleton for this problem

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @staticmethod
    def from_json(data: dict[str, Any]) -> "Row":
        return Row(**{f.name: data[f.name] for f in fields(Row)})


COLUMNS = tuple(f.name for f in fields(Row))


def replay_row(name: str, set_name: str, seed: int, outcome: ReplayOutcome, solvable: bool, skipped: int) -> Row:
    return Row(
        set=set_name,
        seed=seed,
        planner=name,
        refinement="recorded",
        mode="replay",
        status="solved" if outcome.solved else "unsolved",
        solved=outcome.solved,
        seconds=outcome.seconds,
        search_seconds=0.0,
        scoring_seconds=0.0,
        refine_seconds=outcome.seconds,
        samples=outcome.samples,
        refined=outcome.refined,
        false_positives=outcome.false_positives,
        false_positive_seconds=outcome.false_positive_seconds,
        skipped=skipped,
        plan_length=outcome.plan_length,
        solvable=solvable,
    )
