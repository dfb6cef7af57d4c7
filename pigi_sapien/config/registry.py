"""The tasks and their generalisation splits, in one registry: a base task (`two_fridge_in`) plus a split
overlay (`_heldout`: held-out food and fridge instances; `_stapler`: an unseen category; `_real`: real
PartNet-Mobility fridges), each with its task config, its committed test set and its seed range.

Seeds: training problems from 0, test problems from `TEST_SEED`, so that no test scene is a training scene
(training/datasets.sh generates them so). `pigi eval`, the scorer's choice of model and the tests read this
instead of taking task names apart.

    entry = TASK_SETS["two_fridge_in_real"]   # .base "two_fridge_in", .split.name "real"
    entry.config, entry.test_set              # tasks/two_fridge_in_real.yaml, datasets/two_fridge_in/test_real
"""

from dataclasses import dataclass
from pathlib import Path

from pigi_sapien.paths import DATASETS_DIR, TASKS_DIR

TRAIN_SEED = 0
TEST_SEED = 100_000


@dataclass(frozen=True)
class Split:
    name: str  # "test" (the training instances), "heldout", "stapler", "real"
    suffix: str  # how a task config of the split is named after its base task
    dataset: str  # the test set's folder under datasets/BASE/
    description: str


SPLITS: dict[str, Split] = {
    s.name: s
    for s in (
        Split("test", "", "test", "the training instances, unseen scenes"),
        Split("heldout", "_heldout", "test_heldout", "held-out food and fridge instances"),
        Split("stapler", "_stapler", "test_stapler", "staplers: a category never trained on"),
        Split("real", "_real", "test_real", "real PartNet-Mobility fridges"),
    )
}


@dataclass(frozen=True)
class TaskSet:
    """A base task in one split: its config and its committed test set."""

    base: str
    split: Split

    @property
    def task(self) -> str:
        return self.base + self.split.suffix

    @property
    def config(self) -> Path:
        return TASKS_DIR / f"{self.task}.yaml"

    @property
    def test_set(self) -> Path:
        return DATASETS_DIR / self.base / self.split.dataset

    @property
    def train_set(self) -> Path:
        return DATASETS_DIR / self.base / "train"


BASE_TASKS: tuple[str, ...] = ("two_fridge_pick", "one_fridge_table_pick", "two_fridge_in", "one_fridge_table_in")
# Real fridges only where the food goes into one: the pick tasks take it out onto a table, which the real
# split's fridges add nothing to.
_SPLITS_OF: dict[str, tuple[str, ...]] = {
    "two_fridge_pick": ("test", "heldout", "stapler"),
    "one_fridge_table_pick": ("test", "heldout", "stapler"),
    "two_fridge_in": ("test", "heldout", "stapler", "real"),
    "one_fridge_table_in": ("test", "heldout", "stapler", "real"),
}
TASK_SETS: dict[str, TaskSet] = {
    t.task: t for t in (TaskSet(base, SPLITS[split]) for base in BASE_TASKS for split in _SPLITS_OF[base])
}


def base_task(task: str) -> str:
    """The task a split belongs to (`two_fridge_in_real` -> `two_fridge_in`); a task the registry does not
    know (a user's own config) is its own base unless its name ends in a split's suffix."""
    if task in TASK_SETS:
        return TASK_SETS[task].base
    for split in SPLITS.values():
        if split.suffix and task.endswith(split.suffix):
            return task.removesuffix(split.suffix)
    return task


def task_sets(bases: tuple[str, ...] | None = None, splits: tuple[str, ...] | None = None) -> list[TaskSet]:
    """The registered task sets of these base tasks and splits (all when None), in registry order."""
    return [
        t
        for t in TASK_SETS.values()
        if (bases is None or t.base in bases) and (splits is None or t.split.name in splits)
    ]
