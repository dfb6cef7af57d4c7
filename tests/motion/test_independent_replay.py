"""Solved plans replayed densely against the visual meshes by an independent checker (`replay_check`)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.motion.replay_check import check_solution
from tests.motion.test_push import full_size_fridges

REPO = Path(__file__).resolve().parents[2]


def _solve(tmp_path: Path, task: str | Path, seed: int) -> Path:
    path = task if isinstance(task, Path) else Path(f"tasks/{task}.yaml")
    out = tmp_path / f"{path.stem}-{seed}"
    cmd = [sys.executable, "-m", "pigi_sapien.cli.main", "plan", str(path), "--seed", str(seed)]
    result = subprocess.run(
        [*cmd, "--no-gif", "--out", str(out)], capture_output=True, text=True, cwd=REPO, timeout=900
    )
    assert result.returncode == 0, result.stdout + result.stderr
    return out


def _assert_faithful(folder: Path) -> None:
    report = check_solution(folder)
    assert report.samples > 100
    assert report.contacts == [], report.contacts[:5]
    assert report.finger_penetration <= 0.002, f"fingers {report.finger_penetration * 1000:.1f} mm into food"
    assert report.handle_penetration <= 0.002, f"fingers {report.handle_penetration * 1000:.1f} mm into a handle"
    assert report.limit_violations == [], report.limit_violations[:5]
    assert report.self_contacts == [], report.self_contacts[:5]


def test_a_solved_pick_is_physically_faithful(tmp_path: Path) -> None:
    _assert_faithful(_solve(tmp_path, "one_fridge_table_pick", 2))


@pytest.mark.slow
@pytest.mark.parametrize("task", ["one_fridge_table_in", "two_fridge_in"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_solved_pick_and_place_plans_are_physically_faithful(tmp_path: Path, task: str, seed: int) -> None:
    _assert_faithful(_solve(tmp_path, task, seed))


def test_a_pick_behind_a_door_pushed_on_is_physically_faithful(tmp_path: Path, shared_partnet: Path) -> None:
    """A full-size real fridge on the floor, its doors shut, food inside: the plan pulls the door, pushes it
    on with the fingertips on its inner face (`motion/push.py`) and picks the food; replayed, the hand
    touches only the door it presses, the fingers at most 2 mm into it."""
    full = full_size_fridges(shared_partnet)
    if not full:
        pytest.skip(f"no full-size real fridge under {shared_partnet}")
    task = tmp_path / "pushed_pick.yaml"
    task.write_text(
        "task: pushed_pick\ngoal: {kind: holding, start: fridge}\n"
        "scene: {tables: 1, fridge_tables: [], floor_fridges: 1, foods_per_fridge: [1, 1], foods_per_table: [0, 0],"
        " door_closed_probability: 1.0}\n"
        f"assets: {{fridges: {{root: '{shared_partnet}', models: [{', '.join(full)}]}}}}\n"
    )
    for seed in range(3):
        folder = _solve(tmp_path, task, seed)
        kinds = [s["kind"] for s in json.loads((folder / "trajectory.json").read_text())["segments"]]
        if "push" in kinds:
            break
    assert "push" in kinds, f"no plan of seeds 0-2 pushed a door on: {kinds}"
    _assert_faithful(folder)
