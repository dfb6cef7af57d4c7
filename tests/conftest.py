"""Shared fixtures: the real PartNet-Mobility models in ../shared (skipped cleanly when absent)."""

from pathlib import Path

import pytest

from pigi_sapien.paths import PARTNET_ASSETS_DIR, TASKS_DIR, shared_partnet_dir

TASK_NAMES = ("one_fridge_table_pick", "two_fridge_pick", "one_fridge_table_in", "two_fridge_in")


def real_model_dirs() -> list[Path]:
    root = shared_partnet_dir()
    return sorted(p.parent for p in root.glob("*/*/mobility.urdf")) if root else []


def generated_model_dirs() -> list[Path]:
    return sorted(p.parent for p in PARTNET_ASSETS_DIR.glob("*/*/mobility.urdf"))


@pytest.fixture
def shared_partnet() -> Path:
    root = shared_partnet_dir()
    if root is None:
        pytest.skip("../shared/partnet_mobility is not present")
    return root


@pytest.fixture(params=TASK_NAMES)
def task_path(request: pytest.FixtureRequest) -> Path:
    return TASKS_DIR / f"{request.param}.yaml"
