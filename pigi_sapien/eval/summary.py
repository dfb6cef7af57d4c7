"""From rows to the numbers a report shows: per test set and planner (and over all sets), how many problems
were solved and what planning cost, relative to Baseline on the same problems; and, for the learned
planners in replay, how well they classify the recorded labels.

Means are over the problems that have a feasible skeleton in the test set (`solvable`), as the replay
of issue 31 counts them; an unsolved problem counts with the time it used (up to the timeout), so a planner
cannot look fast by giving up. Ratios are of means over the same problems.
"""

import statistics
from collections import defaultdict
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from pigi_sapien.eval.rows import Row
from pigi_sapien.learning.metrics import evaluate

ALL = "all"
BASELINE = "baseline"


@dataclass(frozen=True)
class Cell:
    set: str
    planner: str
    refinement: str
    problems: int  # solvable problems counted
    solved: int
    mean_seconds: float
    median_seconds: float
    q25_seconds: float
    q75_seconds: float
    vs_baseline: float | None  # mean seconds over Baseline's on the same problems
    mean_samples: float | None  # replay only
    refined: float  # skeletons refined per problem
    false_positives: float  # per problem
    false_positive_seconds: float  # per problem
    plan_length: float | None  # mean over the problems it solved
    plan_length_vs_baseline: float | None  # over the problems both solved

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def cells(rows: list[Row]) -> list[Cell]:
    """One cell per (set, planner, refinement), then one per (all sets, planner, refinement)."""
    groups: dict[tuple[str, str, str], list[Row]] = defaultdict(list)
    for row in rows:
        if row.solvable:
            groups[(row.set, row.planner, row.refinement)].append(row)
            groups[(ALL, row.planner, row.refinement)].append(row)
    order = _order(rows)
    out = []
    for key in sorted(groups, key=lambda k: (k[0] == ALL, order["set"][k[0]], order["refinement"][k[2]],
                                            order["planner"][k[1]])):  # fmt: skip
        set_name, planner, refinement = key
        baseline = {(r.set, r.seed): r for r in groups.get((set_name, BASELINE, refinement), [])}
        out.append(_cell(set_name, planner, refinement, groups[key], baseline))
    return out


def _order(rows: list[Row]) -> dict[str, dict[str, int]]:
    out: dict[str, dict[str, int]] = {"set": {ALL: 10**6}, "planner": {}, "refinement": {}}
    for row in rows:
        out["set"].setdefault(row.set, len(out["set"]))
        out["planner"].setdefault(row.planner, len(out["planner"]))
        out["refinement"].setdefault(row.refinement, len(out["refinement"]))
    return out


def _cell(set_name: str, planner: str, refinement: str, rows: list[Row], baseline: dict[Any, Row]) -> Cell:
    seconds = [r.seconds for r in rows]
    q25, q50, q75 = (float(x) for x in np.percentile(seconds, [25, 50, 75]))
    paired = [(r, baseline[(r.set, r.seed)]) for r in rows if (r.set, r.seed) in baseline]
    base_mean = statistics.mean(b.seconds for _, b in paired) if paired else 0.0
    vs = statistics.mean(r.seconds for r, _ in paired) / base_mean if paired and base_mean > 0 else None
    lengths = [r.plan_length for r in rows if r.plan_length is not None]
    both = [(r.plan_length, b.plan_length) for r, b in paired if r.plan_length and b.plan_length]
    length_vs = sum(a for a, _ in both) / sum(b for _, b in both) if both else None
    samples = [r.samples for r in rows if r.samples >= 0]
    return Cell(
        set=set_name,
        planner=planner,
        refinement=refinement,
        problems=len(rows),
        solved=sum(r.solved for r in rows),
        mean_seconds=statistics.mean(seconds),
        median_seconds=q50,
        q25_seconds=q25,
        q75_seconds=q75,
        vs_baseline=vs,
        mean_samples=statistics.mean(samples) if samples else None,
        refined=statistics.mean(r.refined for r in rows),
        false_positives=statistics.mean(r.false_positives for r in rows),
        false_positive_seconds=statistics.mean(r.false_positive_seconds for r in rows),
        plan_length=statistics.mean(lengths) if lengths else None,
        plan_length_vs_baseline=length_vs,
    )


@dataclass(frozen=True)
class Classification:
    set: str
    model: str  # checkpoint path, as the experiment resolved it
    skeletons: int
    accuracy: float
    auroc: float
    certain_skeletons: int
    certain_auroc: float

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def classification(problems: list[dict[str, Any]]) -> list[Classification]:
    """Per test set and over all, per model: accuracy at 0.5 and AUROC on all labels and on the certain ones
    (1s, and 0s refinement refuted), from the probabilities replay recorded."""
    pooled: dict[tuple[str, str], tuple[list[float], list[int], list[bool]]] = {}
    for data in problems:
        for model, p in data.get("probabilities", {}).items():
            for key in ((data["set"], model), (ALL, model)):
                ps, ys, cs = pooled.setdefault(key, ([], [], []))
                ps.extend(p)
                ys.extend(data["labels"])
                cs.extend(data["certain"])
    out = []
    for (set_name, model), (ps, ys, cs) in sorted(pooled.items(), key=lambda kv: (kv[0][0] == ALL, kv[0])):
        p, y, c = np.array(ps), np.array(ys), np.array(cs, bool)
        every, certain = evaluate(p, y), evaluate(p[c], y[c])
        out.append(Classification(set_name, model, len(p), every.accuracy, every.auroc, int(c.sum()), certain.auroc))
    return out
