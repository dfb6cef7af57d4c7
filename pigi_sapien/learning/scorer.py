"""PIGINet as a planning-layer scorer (`planning.scorers.SceneScorer`, and `CostScorer` once bound to a
scene): PIGI orders by the model's probability over its expected cost (`cost_head`), PIGI-0/1 accepts
what scores at least a threshold. The scene's crops are encoded once per scene (and
cached on disk by content), so later batches of one problem cost the Transformer alone.

    scorer = PigiScorer.load(path)                 # a bad checkpoint fails here, in one line
    scores = scorer.with_scene(view).score(problem, skeletons)
"""

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from pigi_sapien.config.registry import base_task
from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton
from pigi_sapien.errors import PigiError
from pigi_sapien.learning.batch import ProblemInputs
from pigi_sapien.learning.checkpoint import Checkpoint, load_checkpoint
from pigi_sapien.learning.features import crop_features
from pigi_sapien.learning.train import predict_estimates
from pigi_sapien.paths import CHECKPOINTS_DIR
from pigi_sapien.planning.scorers import Estimates, SceneView, Scorer, accept_scores

ALL_TASKS = "all"


@lru_cache(maxsize=8)
def _cached(path: str, stamp: int) -> Checkpoint:
    return load_checkpoint(Path(path))


def cached_checkpoint(path: Path) -> Checkpoint:
    """A checkpoint loaded once per process (reloaded when the file changes)."""
    return _cached(str(path.resolve()), path.stat().st_mtime_ns if path.is_file() else 0)


def shipped_checkpoint(task: str) -> Path:
    """The shipped model for a task: `checkpoints/TASK/piginet.pt`; a split (`two_fridge_in_real`) uses its
    task's model; otherwise PIGI-all (`checkpoints/all/piginet.pt`)."""
    for name in (task, base_task(task), ALL_TASKS):
        path = CHECKPOINTS_DIR / name / "piginet.pt"
        if path.is_file():
            return path
    raise PigiError(f"no shipped PIGINet checkpoint for task {task!r} under {CHECKPOINTS_DIR}; give --checkpoint")


def task_mismatch(checkpoint: Checkpoint, path: Path, task: str) -> str | None:
    """A warning when a checkpoint was not trained on `task` (nor on the task its split belongs to): a
    per-task model ranks another task's skeletons without having seen one."""
    tasks = checkpoint.tasks
    if not tasks or task in tasks or base_task(task) in tasks:
        return None
    return (
        f"{path} was trained on {', '.join(sorted(tasks))}, not on {base_task(task)}: its ranking of this task's "
        "skeletons is untested (use the task's own model or PIGI-all, checkpoints/all/piginet.pt)"
    )


def has_shipped_checkpoint(task: str) -> bool:
    try:
        shipped_checkpoint(task)
    except PigiError:
        return False
    return True


@dataclass
class PigiScorer:
    checkpoint: Checkpoint
    accept: float | None = None  # PIGI-0/1: 1 at or above it, 0 below; None: the probability itself
    scene: SceneView | None = None
    name: str = "pigi"
    _inputs: dict[str, ProblemInputs] = field(default_factory=dict, repr=False)

    @staticmethod
    def load(path: Path, accept: float | None = None) -> "PigiScorer":
        return PigiScorer(cached_checkpoint(path), accept, name="pigi01" if accept is not None else "pigi")

    def with_scene(self, scene: SceneView) -> Scorer:
        return replace(self, scene=scene, _inputs={})

    def inputs(self, problem: Problem) -> ProblemInputs:
        if problem.name not in self._inputs:
            features, windows = None, None
            if self.checkpoint.settings.objects != "name":
                if self.scene is None:
                    raise PigiError("PIGINet looks at the scene's crops: bind the scorer to a scene first")
                store = bool(getattr(self.scene, "cached", True))  # `data.images.FreshScene`: past the caches
                features = crop_features(self.scene.key, self.scene.crops(), 1, store)
                windows = dict(self.scene.windows())
            self._inputs[problem.name] = ProblemInputs(problem, features, windows)
        return self._inputs[problem.name]

    def probabilities(self, problem: Problem, skeletons: Sequence[Skeleton]) -> np.ndarray:
        return self.predictions(problem, skeletons)[0]

    def predictions(self, problem: Problem, skeletons: Sequence[Skeleton]) -> tuple[np.ndarray, np.ndarray | None]:
        """The model's probabilities and, with a cost head, its expected refinement costs (one forward pass)."""
        inputs = self.inputs(problem)
        return predict_estimates(self.checkpoint.model, [(inputs, s) for s in skeletons])

    def score(self, problem: Problem, skeletons: Sequence[Skeleton]) -> list[float]:
        return self.estimate(problem, skeletons).scores

    def estimate(self, problem: Problem, skeletons: Sequence[Skeleton]) -> Estimates:
        """Scores and expected costs (`planning.scorers.CostScorer`). PIGI-0/1 and a model without a cost
        head give plan lengths as costs: PIGI-0/1 then refines what it accepts in ascending length."""
        p, costs = self.predictions(problem, skeletons)
        return self.estimates_of(p, costs, skeletons, self.accept)

    @staticmethod
    def estimates_of(
        p: np.ndarray, costs: np.ndarray | None, skeletons: Sequence[Skeleton], accept: float | None
    ) -> Estimates:
        """The estimates a PIGI (accept None) or PIGI-0/1 planner takes from the model's outputs."""
        lengths = [float(len(s.actions)) for s in skeletons]
        if accept is not None:
            return Estimates(accept_scores([float(x) for x in p], accept), lengths)
        return Estimates([float(x) for x in p], lengths if costs is None else [float(c) for c in costs])
