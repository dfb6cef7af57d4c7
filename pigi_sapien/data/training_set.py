"""Labelled datasets as PIGINet training problems: each problem's `Problem`, its skeletons and labels,
and (for models that look at images) its crops' pretrained features, rendered from `spec.json` and
encoded once into the caches (`data.images`, `learning.features`)."""

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from pigi_sapien.data.images import problem_images
from pigi_sapien.data.store import open_dataset
from pigi_sapien.domain.problem import Problem
from pigi_sapien.learning.batch import ProblemInputs
from pigi_sapien.learning.features import crop_features
from pigi_sapien.learning.train import TrainingProblem


@dataclass(frozen=True)
class DatasetInfo:
    path: str
    task: str
    problems: int
    skeletons: int
    positives: int
    label_digest: str

    def to_json(self) -> dict[str, Any]:
        return dict(self.__dict__)


def problem_inputs(problem: Problem, spec_json: str, views: int) -> ProblemInputs:
    """A problem with its crops' features (rendered and encoded on first use, then read from the cache)."""
    images = problem_images(spec_json)
    return ProblemInputs(problem, crop_features(images.folder.name, images.crops, views), images.windows)


def load_training_problems(
    paths: Sequence[str], views: int, images: bool, progress: bool = True
) -> tuple[list[TrainingProblem], list[DatasetInfo]]:
    """Every problem of the datasets at `paths`, in dataset then seed order. With `images`, crops are
    rendered and encoded on the way (a progress bar shows it: minutes for a new dataset, seconds after)."""
    folders = [open_dataset(p) for p in paths]  # every path is checked before any work starts
    manifests = [f.read_manifest() for f in folders]
    out: list[TrainingProblem] = []
    infos = []
    for path, folder, manifest in zip(paths, folders, manifests, strict=True):
        seeds = folder.seeds()
        positives = skeletons = 0
        for seed in tqdm(seeds, desc=f"{path}", unit="problem", disable=not progress, dynamic_ncols=True):
            record = folder.read(seed)
            problem = Problem.from_json(record.problem_json)
            inputs = problem_inputs(problem, record.spec_json, views) if images else ProblemInputs(problem, None)
            labels = tuple(label.label for label in record.labels)
            plans = tuple(label.skeleton for label in record.labels)
            certainties = tuple(label.certainty for label in record.labels)
            # What refining each skeleton cost (the cost head's target): its binder samples, remembered
            # prefixes included, so not the discount a prefix bound earlier in Baseline's order gave it.
            costs = tuple(float(label.samples) for label in record.labels)
            out.append(TrainingProblem(inputs, plans, labels, certainties, costs))
            positives += sum(labels)
            skeletons += len(labels)
        infos.append(
            DatasetInfo(
                path=str(Path(path)),
                task=str(manifest.get("task", "")),
                problems=len(seeds),
                skeletons=skeletons,
                positives=positives,
                label_digest=str(manifest.get("label_digest", "")),
            )
        )
    return out, infos
