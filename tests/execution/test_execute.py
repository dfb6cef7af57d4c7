"""A solved plan executed under physics: the food held by friction succeeds; the same plan with the gripper
left open fails evaluate(), and the report names the grasp that missed."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from pigi_sapien.cli.plan import PlanOptions, plan_problem
from pigi_sapien.config.task import load_task
from pigi_sapien.errors import PigiError
from pigi_sapien.execution.execute import ExecutionSettings, execute_plan
from pigi_sapien.execution.plan_folder import PlanFolder
from pigi_sapien.execution.reference import Reference
from pigi_sapien.paths import REPO_DIR, TASKS_DIR
from pigi_sapien.robot.model import FETCH

TASK, SEED = "one_fridge_table_pick", 14  # a short plan: the fridge door open, the food picked from inside


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("plan")
    result = plan_problem(load_task(TASKS_DIR / f"{TASK}.yaml"), SEED, PlanOptions(gif=False), out)
    assert result.plan is not None
    return out


def test_the_plan_executed_in_physics_holds_the_food(plan_dir: Path) -> None:
    report = execute_plan(PlanFolder.read(plan_dir))
    assert report.success, (report.goal, report.failure)
    assert report.failure is None, report.failure
    assert report.food_offset is not None and report.food_offset < 0.02
    assert report.tracking["arm"] < 0.05
    assert len(report.segments) == len(PlanFolder.read(plan_dir).segments)


def test_a_door_pulled_by_its_grasped_handle_follows_the_hand(tmp_path: Path) -> None:
    """Seed 0 starts with the fridge shut: the hand closes on the handle and pulls, and the door, free on
    its hinge (no drive, no friction), follows it to the planned angle; then the food is picked."""
    result = plan_problem(load_task(TASKS_DIR / f"{TASK}.yaml"), 0, PlanOptions(gif=False), tmp_path)
    assert result.plan is not None
    folder = PlanFolder.read(tmp_path)
    pulls = [s for s in folder.segments if s.kind == "pull"]
    assert pulls, "the plan opens the door"
    report = execute_plan(folder)
    assert report.success, (report.goal, report.failure)
    for pull in pulls:
        assert report.segments[pull.index]["ok"], report.segments[pull.index]


def test_the_same_plan_with_the_gripper_left_open_fails(plan_dir: Path) -> None:
    report = execute_plan(PlanFolder.read(plan_dir), settings=ExecutionSettings(grip=False))
    assert not report.success
    assert report.failure is not None and report.failure["kind"] == "close"
    assert "the grasp missed" in report.failure["cause"]


def test_the_gripper_squeezes_only_while_it_holds(plan_dir: Path) -> None:
    folder = PlanFolder.read(plan_dir)
    reference = Reference(folder, squeeze=0.01)
    finger = folder.joint_names.index(FETCH.group("gripper")[0])
    for segment in folder.segments:
        middle = reference.at(segment.start + segment.times[-1] / 2)
        planned = float(middle.position[finger])
        holding = reference.gripping[segment.index]
        tolerance = 0.011 if segment.kind == "close" else 1e-9  # closing: the squeeze grows from 0 to 1 cm
        assert middle.fingers == pytest.approx(planned - 0.01 if holding else planned, abs=tolerance)
    assert any(reference.gripping) and reference.sideways_speed() >= 0.0


def test_a_folder_that_is_not_a_solved_plan_is_refused(plan_dir: Path, tmp_path: Path) -> None:
    with pytest.raises(PigiError, match="not a folder"):
        PlanFolder.read(tmp_path / "none")
    with pytest.raises(PigiError, match=r"no spec\.json"):
        PlanFolder.read(tmp_path)
    for name in ("spec.json", "trajectory.json"):
        (tmp_path / name).write_text((plan_dir / name).read_text())
    plan = json.loads((plan_dir / "plan.json").read_text())
    (tmp_path / "plan.json").write_text(json.dumps({**plan, "status": "timeout"}))
    with pytest.raises(PigiError, match="did not solve"):
        PlanFolder.read(tmp_path)
    (tmp_path / "plan.json").write_text("{")
    with pytest.raises(PigiError, match="not valid JSON"):
        PlanFolder.read(tmp_path)


def test_pigi_execute_writes_the_report_and_the_gif(plan_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    command = [sys.executable, "-m", "pigi_sapien.cli.main", "execute", str(plan_dir), "--out", str(out)]
    done = subprocess.run(command, capture_output=True, text=True, cwd=REPO_DIR)
    assert done.returncode == 0, done.stderr
    assert "execution succeeded" in done.stdout
    report = json.loads((out / "execution.json").read_text())
    assert report["success"] and report["task"] == TASK and report["seed"] == SEED
    assert (out / "execution.gif").read_bytes()[:3] == b"GIF"


@pytest.mark.slow
def test_pigi_plan_execute_plans_then_executes(tmp_path: Path) -> None:
    out = tmp_path / "plan"
    command = [sys.executable, "-m", "pigi_sapien.cli.main", "plan", str(TASKS_DIR / f"{TASK}.yaml")]
    done = subprocess.run(
        [*command, "--seed", str(SEED), "--execute", "--no-gif", "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=REPO_DIR,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads((out / "execution" / "execution.json").read_text())["success"]
