import json
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

REPO = Path(__file__).resolve().parents[2]


def _pigi(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pigi_sapien.cli.main", *args], capture_output=True, text=True, cwd=REPO, timeout=600
    )


@pytest.fixture(scope="module")
def solved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("plan") / "pick2"
    result = _pigi(
        "plan", "tasks/one_fridge_table_pick.yaml", "--seed", "2", "-k", "10", "--timeout", "200", "--out", str(out)
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "solved" in result.stdout and "false positives" in result.stdout
    return out


def test_plan_writes_solution_trajectory_and_gif(solved: Path) -> None:
    plan = json.loads((solved / "plan.json").read_text())
    assert plan["status"] == "solved"
    assert plan["attempts"][-1]["feasible"] and plan["skeleton"]["tuples"][-1][0] == "pick"
    assert all(a["failure"] for a in plan["attempts"][:-1])  # every false positive says why it failed
    trajectory = json.loads((solved / "trajectory.json").read_text())
    assert trajectory["duration"] > 0 and len(trajectory["joint_names"]) == 15
    assert {"move", "approach"} <= {s["kind"] for s in trajectory["segments"]}
    gif = Image.open(solved / "solution.gif")
    assert getattr(gif, "n_frames", 1) > 10  # an animated GIF (PIL types only `ImageFile`)
    for name in ("spec.json", "problem.json"):
        assert (solved / name).is_file()


def test_oracle_refines_only_the_known_feasible_skeleton(solved: Path, tmp_path: Path) -> None:
    out = tmp_path / "oracle"
    result = _pigi(
        "plan",
        "tasks/one_fridge_table_pick.yaml",
        "--seed",
        "2",
        "--planner",
        "oracle",
        "--oracle",
        str(solved / "plan.json"),
        "-k",
        "10",
        "--no-gif",
        "--out",
        str(out),
    )
    plan = json.loads((out / "plan.json").read_text())
    assert result.returncode == 0 and len(plan["attempts"]) == 1 and plan["false_positives"] == 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--planner", "pigi9"], "invalid choice"),
        (["--planner", "oracle"], "needs --oracle"),
        (["-k", "0"], "argument -k: must be at least 1"),
    ],
)
def test_bad_plan_arguments_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    result = _pigi("plan", "tasks/one_fridge_table_pick.yaml", *args, "--out", str(tmp_path / "o"))
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr


TIMEOUT = 0.02  # seconds: far below any machine's binding time, so the deadline always falls inside it


def test_timeout_is_honoured(tmp_path: Path) -> None:
    """Binding a two_fridge_in plan takes a quarter of a second or more (0.24 s on the fastest machine seen); with
    --timeout 0.02 the run stops at it: no refinement starts
    after the deadline (measured from the run's own split, so it holds on a loaded machine), and the one that
    runs across it stops there, not at --skeleton-seconds (40 s), unless a check of its own refuses it first
    (a refusal takes milliseconds, so on a loaded machine one can end just past the deadline). The margin for
    that stop is 10 s: a machine many times slower than this one still passes, a refinement that ignored the
    deadline does not."""
    out = tmp_path / "short"
    args = ["tasks/two_fridge_in.yaml", "--seed", "0", "--timeout", str(TIMEOUT), "--no-gif", "--out", str(out)]
    result = _pigi("plan", *args)
    plan = json.loads((out / "plan.json").read_text())
    assert result.returncode == 1 and plan["status"] == "timeout"
    seconds = plan["seconds"]
    started_before_the_deadline = (
        seconds["search"] + seconds["scoring"] + sum(a["seconds"] for a in plan["attempts"][:-1])
    )
    assert started_before_the_deadline < TIMEOUT
    if plan["attempts"]:  # none when search and scoring alone took past the deadline (a loaded machine)
        last = plan["attempts"][-1]
        # Stopped at the deadline, or refused by a check of its own once past it; either way it failed.
        assert not last["feasible"] and last["failure"]
    assert seconds["total"] < TIMEOUT + 10


def test_pigi_plans_with_the_shipped_checkpoint(tmp_path: Path) -> None:
    """`--planner pigi` with no --checkpoint uses checkpoints/two_fridge_pick/piginet.pt (committed)."""
    out = tmp_path / "pigi"
    result = _pigi(
        "plan", "tasks/two_fridge_pick.yaml", "--seed", "100003", "--planner", "pigi", "--no-gif", "--out", str(out)
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "solved" in result.stdout and "skipped" in result.stdout
    plan = json.loads((out / "plan.json").read_text())
    assert plan["status"] == "solved" and all(0 <= a["score"] <= 1 for a in plan["attempts"])
    # the summary's counts against the refined list: skipped = found before the solution and not refined
    solution = plan["attempts"][-1]["rank"]
    assert plan["skipped"] == solution - sum(a["rank"] < solution for a in plan["attempts"]) >= 0
    assert f"skipped {plan['skipped']} (found before the solution" in result.stdout
    assert plan["false_positives"] == len(plan["attempts"]) - 1


def test_pigi_counts_add_up_when_solved_in_a_later_batch(tmp_path: Path) -> None:
    """Batches of 2 on a problem whose first five skeletons (Baseline's order) are infeasible (its recorded
    labels in datasets/two_fridge_pick/test): PIGI refines across batches in its own order, and the summary's
    skipped count is the skeletons found before the solution that were not refined, never negative."""
    out = tmp_path / "later"
    result = _pigi(
        "plan", "tasks/two_fridge_pick.yaml", "--seed", "100007", "--planner", "pigi", "-k", "2", "--no-gif",
        "--out", str(out),
    )  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr
    plan = json.loads((out / "plan.json").read_text())
    assert plan["status"] == "solved" and plan["batches"] >= 3
    ranks = [a["rank"] for a in plan["attempts"]]
    solution = ranks[-1]
    assert solution >= 5 and len(set(ranks)) == len(ranks)
    assert plan["skipped"] == solution - sum(r < solution for r in ranks) >= 0
    assert plan["false_positives"] == len(ranks) - 1
    assert f"refined {len(ranks)}, false positives {len(ranks) - 1}, skipped {plan['skipped']} " in result.stdout
