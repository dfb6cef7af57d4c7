"""The task registry against the files: every registered task set has its config and its committed test
set with seeds from TEST_SEED, and every task config in tasks/ is registered."""

import json

import pytest

from pigi_sapien.config.registry import BASE_TASKS, TASK_SETS, TEST_SEED, base_task, task_sets
from pigi_sapien.config.task import load_task
from pigi_sapien.paths import TASKS_DIR


def test_every_task_config_is_registered_and_every_registered_one_exists() -> None:
    assert sorted(p.stem for p in TASKS_DIR.glob("*.yaml")) == sorted(TASK_SETS)
    assert len(TASK_SETS) == 14


@pytest.mark.parametrize("name", sorted(TASK_SETS))
def test_a_task_set_names_its_config_and_its_test_set(name: str) -> None:
    entry = TASK_SETS[name]
    assert load_task(entry.config).task == name
    manifest = json.loads((entry.test_set / "manifest.json").read_text())
    assert manifest["task"] == name
    assert manifest["seeds"][0] >= TEST_SEED
    assert entry.base in BASE_TASKS and base_task(name) == entry.base


def test_base_task_of_an_unregistered_config() -> None:
    assert base_task("my_kitchen") == "my_kitchen"
    assert base_task("my_kitchen_real") == "my_kitchen"
    assert [t.task for t in task_sets(("two_fridge_in",), ("real", "test"))] == ["two_fridge_in", "two_fridge_in_real"]
