"""The committed models under checkpoints/: one per task and PIGI-all, each trained on the committed training sets
as they are now (a dataset relabelled without retraining its model fails here), with its card and curves."""

import json
from pathlib import Path

import pytest

from pigi_sapien.config.registry import BASE_TASKS
from pigi_sapien.learning.checkpoint import load_checkpoint
from pigi_sapien.learning.scorer import ALL_TASKS, shipped_checkpoint
from pigi_sapien.paths import CHECKPOINTS_DIR, REPO_DIR

TASKS = sorted(BASE_TASKS)
MAX_BYTES = 10 * 1024 * 1024  # issue 12: at most 10 MB a model


def _trained_on(name: str) -> list[str]:
    return TASKS if name == ALL_TASKS else [name]


@pytest.mark.parametrize("name", [*TASKS, ALL_TASKS])
def test_a_shipped_model_is_trained_on_the_committed_training_sets(name: str) -> None:
    path = CHECKPOINTS_DIR / name / "piginet.pt"
    assert path.is_file() and path.stat().st_size <= MAX_BYTES
    assert path.with_suffix(".md").is_file() and path.with_suffix(".png").is_file()
    info = load_checkpoint(path).info
    used = {d["task"]: d for d in info["datasets"]}
    assert sorted(used) == _trained_on(name)
    for task, dataset in used.items():
        assert dataset["path"] == f"datasets/{task}/train"
        manifest = json.loads((REPO_DIR / dataset["path"] / "manifest.json").read_text())
        assert dataset["label_digest"] == manifest["label_digest"], f"{path} predates {dataset['path']}'s labels"
    assert 0.5 < info["validation"]["auroc"] <= 1.0


@pytest.mark.parametrize("task", TASKS)
def test_every_task_and_split_plans_with_its_own_model(task: str) -> None:
    own = CHECKPOINTS_DIR / task / "piginet.pt"
    assert shipped_checkpoint(task) == own
    for split in (Path(p).stem for p in (REPO_DIR / "tasks").glob(f"{task}_*.yaml")):
        assert shipped_checkpoint(split) == own
