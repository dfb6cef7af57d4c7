"""Replay mode's worker: one test problem, every planner of the experiment, from the recorded labels and
effort (`eval.replay`). The learned planners score the recorded batch with their model as they would in
planning (the scene's crops rendered and encoded once, then cached); the probabilities are kept too, for
the classification metrics of the ablations, and a cost head's expected costs, for `scripts/ranking_bounds.py`."""

import time
from pathlib import Path
from typing import Any

import numpy as np

from pigi_sapien.config.registry import TASK_SETS
from pigi_sapien.data.record import ProblemRecord
from pigi_sapien.data.store import DatasetFolder, open_dataset
from pigi_sapien.domain.problem import Problem
from pigi_sapien.eval.replay import (
    ProblemEffort,
    baseline_scores,
    cheapest_feasible_scores,
    first_feasible_scores,
    lengths,
    replay_scores,
)
from pigi_sapien.eval.rows import Row, replay_row
from pigi_sapien.eval.spec import Experiment, Variant, checkpoint_path, repo_relative
from pigi_sapien.planning.registry import PlannerDefaults

Job = tuple[str, int]  # (task set, seed)
Done = tuple[str, int, list[Row], dict[str, Any]]


class ReplayWorker:
    def __init__(self, experiment: dict[str, Any], threads: int = 1) -> None:
        import torch

        torch.set_num_threads(threads)
        self.experiment = Experiment.model_validate(experiment)
        self._folders: dict[str, DatasetFolder] = {}
        # The current problem's model outputs by checkpoint: PIGI and PIGI-0/1 of one model share a forward pass.
        self._predictions: dict[str, tuple[np.ndarray, np.ndarray | None]] = {}

    def folder(self, set_name: str) -> DatasetFolder:
        if set_name not in self._folders:
            self._folders[set_name] = open_dataset(TASK_SETS[set_name].test_set)
        return self._folders[set_name]

    def run(self, job: Job) -> Done:
        set_name, seed = job
        record = self.folder(set_name).read(seed)
        self._predictions = {}
        effort = ProblemEffort.of(record)
        probabilities: dict[str, list[float]] = {}
        predicted_costs: dict[str, list[float]] = {}
        score_seconds: dict[str, float] = {}
        rows = []
        for variant in self.experiment.planners:
            scores, costs = self._estimates(variant, record, effort, probabilities, predicted_costs, score_seconds)
            outcome = replay_scores(effort, scores, self.experiment.rule, costs)
            choice = outcome.choice
            refined = set(_refined(scores, costs, self.experiment.rule, choice))
            skipped = 0 if choice is None else sum(1 for i in range(choice) if i not in refined)
            rows.append(replay_row(variant.name, set_name, seed, outcome, effort.solvable, skipped))
        extra = {
            "labels": [label.label for label in record.labels],
            "certain": [label.certainty in ("bound", "refuted") for label in record.labels],
            "probabilities": probabilities,
            "costs": predicted_costs,
            "score_seconds": score_seconds,
        }
        return set_name, seed, rows, extra

    def _estimates(
        self,
        variant: Variant,
        record: ProblemRecord,
        effort: ProblemEffort,
        probabilities: dict[str, list[float]],
        predicted_costs: dict[str, list[float]],
        score_seconds: dict[str, float],
    ) -> tuple[list[float], list[float]]:
        """A planner's scores and expected costs for the recorded batch (plan lengths where it predicts none)."""
        if variant.planner == "baseline":
            return baseline_scores(effort), lengths(effort)
        if variant.planner == "oracle":
            return first_feasible_scores(effort), lengths(effort)
        if variant.planner == "cheapest":
            return cheapest_feasible_scores(effort), lengths(effort)
        path = checkpoint_path(variant, record.task)
        assert path is not None
        key = repo_relative(path)  # results name a shipped model as the repository does, on any machine
        if key not in self._predictions:
            start = time.perf_counter()
            self._predictions[key] = _predictions(path, record)
            score_seconds[key] = time.perf_counter() - start
        p, costs = self._predictions[key]
        probabilities[key] = [float(x) for x in p]
        if costs is not None:
            predicted_costs[key] = [float(x) for x in costs]
        from pigi_sapien.learning.scorer import PigiScorer

        accept = PlannerDefaults().accept if variant.planner == "pigi01" else None
        estimates = PigiScorer.estimates_of(p, costs, [label.skeleton for label in record.labels], accept)
        return estimates.scores, estimates.costs


def _predictions(path: Path, record: ProblemRecord) -> tuple[np.ndarray, np.ndarray | None]:
    from pigi_sapien.data.images import SpecScene
    from pigi_sapien.learning.scorer import PigiScorer

    scorer = PigiScorer.load(path).with_scene(SpecScene(record.spec_json))
    assert isinstance(scorer, PigiScorer)
    problem = Problem.from_json(record.problem_json)
    return scorer.predictions(problem, [label.skeleton for label in record.labels])


def _refined(scores: list[float], costs: list[float], rule: Any, choice: int | None) -> list[int]:
    """The indices an ordering refines, up to and including its choice."""
    from pigi_sapien.planning.scorers import select

    order = select(scores, rule, costs)
    return order if choice is None else order[: order.index(choice) + 1]
