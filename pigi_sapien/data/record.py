"""A labelled problem: the scene, the symbolic problem, its skeletons with labels, the bound plan.

Everything but `run` is a function of the task, the seed, the settings and the code: those files are what
the manifest's label digest covers and what must be identical across back-ends and worker counts. `run`
holds what depends on the machine (seconds, memory, code version, worker).
"""

import json
from dataclasses import dataclass, field
from typing import Any

from pigi_sapien.domain.terms import Skeleton

# The files of a problem folder; the first four are the data, `run.json` describes how it was made.
LABEL_FILES = ("spec.json", "problem.json", "skeletons.json", "plan.json")
RUN_FILE = "run.json"
PROBLEM_FILES = (*LABEL_FILES, RUN_FILE)


@dataclass(frozen=True)
class SkeletonLabel:
    skeleton: Skeleton
    label: int  # 1: refinement bound it; 0: it did not (or, in solutions mode, it was not the solution)
    certainty: str  # settings.CERTAINTIES
    ended: str  # how refinement ended ("" when bound; refine.ENDINGS; "not refined")
    reason: str  # the failure, e.g. "pick(tomato1, fridge1:space1): collision with fridge1:door1"
    samples: int  # binder samples drawn (remembered attempts of shared prefixes included)
    bindings: int  # actions bound (and later undone) on the way

    def to_json(self) -> dict[str, Any]:
        return {
            **self.skeleton.to_json(),
            "tuples": [list(t) for t in self.skeleton.tuples],
            "label": self.label,
            "certainty": self.certainty,
            "ended": self.ended,
            "reason": self.reason,
            "samples": self.samples,
            "bindings": self.bindings,
        }

    @staticmethod
    def from_json(data: dict[str, Any]) -> "SkeletonLabel":
        return SkeletonLabel(
            Skeleton.from_json(data),
            int(data["label"]),
            str(data["certainty"]),
            str(data["ended"]),
            str(data["reason"]),
            int(data["samples"]),
            int(data["bindings"]),
        )


@dataclass
class ProblemRecord:
    task: str
    seed: int
    spec_json: str
    problem_json: str
    labels: list[SkeletonLabel]
    plan: dict[str, Any] | None  # the bound plan of the shortest feasible skeleton (actions and values)
    run: dict[str, Any] = field(default_factory=dict)  # seconds per part, peak memory, code version

    @property
    def feasible(self) -> int:
        return sum(label.label for label in self.labels)

    def files(self) -> dict[str, str]:
        """File name -> content, as written into the problem's folder (JSON with sorted keys, one newline)."""
        skeletons = {"task": self.task, "seed": self.seed, "skeletons": [s.to_json() for s in self.labels]}
        plan = {"task": self.task, "seed": self.seed, "plan": self.plan}
        return {
            "spec.json": self.spec_json + "\n",
            "problem.json": self.problem_json + "\n",
            "skeletons.json": dump_json(skeletons),
            "plan.json": dump_json(plan),
            RUN_FILE: dump_json(self.run),
        }

    @staticmethod
    def from_files(files: dict[str, str]) -> "ProblemRecord":
        skeletons = json.loads(files["skeletons.json"])
        plan = json.loads(files["plan.json"])
        return ProblemRecord(
            str(skeletons["task"]),
            int(skeletons["seed"]),
            files["spec.json"].rstrip("\n"),
            files["problem.json"].rstrip("\n"),
            [SkeletonLabel.from_json(s) for s in skeletons["skeletons"]],
            plan["plan"],
            json.loads(files[RUN_FILE]) if RUN_FILE in files else {},
        )


def dump_json(data: Any) -> str:
    """JSON as every dataset file is written: sorted keys, one-space indent, a final newline."""
    return json.dumps(data, indent=1, sort_keys=True) + "\n"
