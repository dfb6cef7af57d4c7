"""Solved plans replayed densely against the visual meshes by an independent checker (`replay_check`)."""

import subprocess
import sys
from pathlib import Path

import pytest

from tests.motion.replay_check import check_solution

REPO = Path(__file__).resolve().parents[2]


def _solve(tmp_path: Path, task: str, seed: int) -> Path:
    out = tmp_path / f"{task}-{seed}"
    cmd = [sys.executable, "-m", "pigi_sapien.cli.main", "plan", f"tasks/{task}.yaml", "--seed", str(seed)]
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


def test_a_solved_pick_is_physically_faithful(tmp_path: Path) -> None:
    _assert_faithful(_solve(tmp_path, "one_fridge_table_pick", 2))


@pytest.mark.slow
@pytest.mark.parametrize("task", ["one_fridge_table_in", "two_fridge_in"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_solved_pick_and_place_plans_are_physically_faithful(tmp_path: Path, task: str, seed: int) -> None:
    _assert_faithful(_solve(tmp_path, task, seed))
