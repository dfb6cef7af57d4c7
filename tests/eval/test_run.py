"""`pigi eval` end to end on CI: a small replay and a small live evaluation of the committed test sets
(2 problems, short timeouts), checking the files and that the numbers agree with each other and with the
test sets' recorded labels and effort."""

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from pigi_sapien.config.registry import TASK_SETS
from pigi_sapien.data.store import open_dataset
from pigi_sapien.eval.folder import open_results
from pigi_sapien.eval.rows import COLUMNS, Row

REPO = Path(__file__).resolve().parents[2]
SETS = ["one_fridge_table_pick", "two_fridge_in"]


def _pigi(*args: str) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "pigi_sapien.cli.main", *args]
    result = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=1200)
    assert result.returncode == 0, result.stderr[-3000:]
    return result


def _experiment(path: Path, mode: str, planners: list[str]) -> Path:
    path.write_text(
        f"name: ci_{mode}\nmode: {mode}\nsets: [{', '.join(SETS)}]\nplanners: [{', '.join(planners)}]\n"
        "problems: 2\ntimeout: 60\n"
    )
    return path


def _rows(out: Path) -> list[Row]:
    with (out / "results.csv").open() as f:
        reader = csv.DictReader(f)
        assert tuple(reader.fieldnames or ()) == COLUMNS
        return [Row.from_json(r) for r in json.loads((out / "results.json").read_text())["rows"]]


def _recorded_baseline(set_name: str, seed: int) -> tuple[float, int]:
    """Seconds and samples the test set recorded up to its first feasible skeleton in search order (or all)."""
    record = open_dataset(TASK_SETS[set_name].test_set).read(seed)
    seconds, samples = 0.0, 0
    for label, t in zip(record.labels, record.run["skeleton_seconds"], strict=True):
        seconds += t
        samples += label.samples
        if label.label:
            break
    return seconds, samples


@pytest.fixture(scope="module")
def replayed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("replay")
    spec = _experiment(root / "replay.yaml", "replay", ["baseline", "pigi", "pigi01", "oracle", "cheapest"])
    _pigi("eval", str(spec), "--workers", "2", "--out", str(root / "out"))
    return root


def test_replay_writes_its_files_and_agrees_with_the_recorded_effort(replayed: Path) -> None:
    out = replayed / "out"
    for name in ("results.csv", "results.json", "report.html", "figures/runtime.png", "figures/classification.png"):
        assert (out / name).is_file(), name
    rows = _rows(out)
    assert len(rows) == len(SETS) * 2 * 5
    for row in rows:
        assert row.false_positives == row.refined - int(row.solved)
        if row.planner == "baseline":
            seconds, samples = _recorded_baseline(row.set, row.seed)
            assert row.seconds == pytest.approx(seconds, abs=1e-9) and row.samples == samples
            assert row.skipped == 0
        if row.planner in ("oracle", "cheapest") and row.solvable:
            assert row.solved and row.refined == 1
    summary = json.loads((out / "results.json").read_text())
    models = {c["model"] for c in summary["classification"]}
    assert models == {f"checkpoints/{s}/piginet.pt" for s in SETS}
    assert all(0.0 <= c["auroc"] <= 1.0 for c in summary["classification"])
    # The shipped models have a cost head: each problem file keeps its expected costs (for ranking_bounds).
    for path in open_results(out).problems.glob("*/*.json"):
        data = json.loads(path.read_text())
        assert set(data["costs"]) == set(data["probabilities"]), path
        assert all(len(c) == len(data["labels"]) and min(c) > 0.0 for c in data["costs"].values()), path


def test_a_resumed_replay_equals_an_uninterrupted_one(replayed: Path) -> None:
    spec = replayed / "replay.yaml"
    out = replayed / "resumed"
    _pigi("eval", str(spec), "--workers", "1", "--out", str(out))
    folder = open_results(out)
    for path in sorted(folder.problems.glob("*/*.json"))[1:]:
        path.unlink()  # a run stopped after its first problem
    _pigi("eval", str(spec), "--workers", "2", "--out", str(out))
    assert (out / "results.csv").read_text() == (replayed / "out" / "results.csv").read_text()
    report = subprocess.run(
        [sys.executable, "-m", "pigi_sapien.cli.main", "eval", "report", str(out)],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
    )
    assert (
        report.returncode == 0 and (out / "results.csv").read_text() == (replayed / "out" / "results.csv").read_text()
    )


def test_a_live_evaluation_plans_every_problem_with_every_planner(tmp_path: Path) -> None:
    spec = _experiment(tmp_path / "live.yaml", "live", ["baseline", "pigi", "oracle"])
    out = tmp_path / "out"
    _pigi("eval", str(spec), "--workers", "2", "--out", str(out))
    rows = _rows(out)
    assert len(rows) == len(SETS) * 2 * 3
    assert {(r.set, r.planner) for r in rows} == {(s, p) for s in SETS for p in ("baseline", "pigi", "oracle")}
    for row in rows:
        assert row.mode == "live" and row.refinement == "ours"
        assert row.seconds == pytest.approx(row.search_seconds + row.scoring_seconds + row.refine_seconds, abs=1e-9)
        assert row.false_positives == row.refined - int(row.solved)
        assert row.solved == (row.status == "solved")
        if row.planner == "oracle" and row.solved:
            assert row.refined == 1 and row.false_positives == 0
        if row.planner == "pigi":
            assert row.scoring_seconds > 0  # the scene's crops rendered and encoded inside the plan
        if row.planner == "baseline":
            assert row.skipped == 0
    shown = re.findall(r"<img src='([^']+)'", (out / "report.html").read_text())
    assert {"figures/runtime.png", "figures/false_positives.png"} <= set(shown)
    assert all((out / name).is_file() for name in shown)  # the report's pictures lie beside it
    solved_first = {r.set for r in rows if r.planner == "pigi" and r.solved and r.seed == min(x.seed for x in rows)}
    assert {f"gifs/{s}-{min(r.seed for r in rows)}-pigi.gif" for s in solved_first} <= set(shown)


def test_a_retrained_model_is_another_run_not_one_to_resume(tmp_path: Path) -> None:
    model = tmp_path / "piginet.pt"
    model.write_bytes((REPO / "checkpoints" / "two_fridge_pick" / "piginet.pt").read_bytes())
    spec = tmp_path / "replay.yaml"
    spec.write_text(
        "name: ci_model\nmode: replay\nsets: [two_fridge_pick]\nproblems: 1\n"
        f"planners: [baseline, {{name: mine, planner: pigi, checkpoint: {model}}}]\n"
    )
    out = tmp_path / "out"
    _pigi("eval", str(spec), "--out", str(out))
    assert next(iter(open_results(out).identity["models"].values())) != "missing"
    model.write_bytes((REPO / "checkpoints" / "one_fridge_table_pick" / "piginet.pt").read_bytes())  # "retrained"
    before = (out / "results.csv").read_text()
    command = [sys.executable, "-m", "pigi_sapien.cli.main", "eval", str(spec), "--out", str(out)]
    again = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=600)
    assert again.returncode == 2 and "another version of the model" in again.stderr, again.stderr
    assert len(again.stderr.strip().splitlines()) == 1 and (out / "results.csv").read_text() == before
