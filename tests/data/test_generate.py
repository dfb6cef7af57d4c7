"""`pigi generate` end to end: resumable after kill -9, identical across worker counts and back-ends,
verified against its manifest, and bad input refused before anything is written."""

import gzip
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pigi_sapien.cli.main import main
from pigi_sapien.data.record import LABEL_FILES
from pigi_sapien.data.store import stored_name

REPO = Path(__file__).resolve().parents[2]
TASK = "tasks/two_fridge_pick.yaml"
ARGS = [TASK, "-n", "4", "--skeletons", "4", "--seed", "5"]


def _pigi(*args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pigi_sapien.cli.main", *args], capture_output=True, text=True, cwd=REPO, timeout=timeout
    )


def _labels(root: Path) -> dict[str, str]:
    """Every label file's text (run.json, with the machine's times, left out)."""
    out = {}
    for folder in sorted((root / "problems").iterdir()):
        for name in LABEL_FILES:
            out[f"{folder.name}/{name}"] = gzip.decompress((folder / stored_name(name)).read_bytes()).decode()
    return out


def _digest(root: Path) -> str:
    return str(json.loads((root / "manifest.json").read_text())["label_digest"])


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "ds"
    assert main(["generate", *ARGS, "--workers", "1", "--out", str(out)]) == 0
    return out


def test_a_dataset_has_its_problems_manifest_and_verifies(reference: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert sorted(p.name for p in (reference / "problems").iterdir()) == ["000005", "000006", "000007", "000008"]
    manifest = json.loads((reference / "manifest.json").read_text())
    assert manifest["seeds"] == [5, 6, 7, 8] and manifest["counts"]["skeletons"] == 16
    assert len(manifest["files"]) == 4 * 5
    assert main(["dataset", "verify", str(reference)]) == 0
    assert main(["dataset", "stats", str(reference), "--json"]) == 0
    stats = json.loads(capsys.readouterr().out.split("\n", 1)[1])
    assert stats["counts"] == manifest["counts"]
    endings = stats["timing"]["by_ending"]
    assert sum(e["skeletons"] for e in endings.values()) == 16
    assert endings["bound"]["skeletons"] == manifest["counts"]["positives"]
    assert main(["dataset", "stats", str(reference), str(reference)]) == 0
    rows = capsys.readouterr().out.strip().splitlines()
    assert len(rows) == 4 and rows[2].startswith(f"| {reference} | 4 | 16 |")


def test_two_workers_give_the_same_dataset(reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "ds"
    assert main(["generate", *ARGS, "--workers", "2", "--out", str(out)]) == 0
    assert _labels(out) == _labels(reference) and _digest(out) == _digest(reference)


def test_a_local_ray_gives_the_same_dataset(reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "ds"
    result = _pigi("generate", *ARGS, "--workers", "2", "--backend", "ray", "--out", str(out))
    assert result.returncode == 0, result.stderr[-2000:]
    assert _labels(out) == _labels(reference) and _digest(out) == _digest(reference)


def test_kill_9_mid_run_then_the_same_command_finishes_it(reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "ds"
    command = [sys.executable, "-m", "pigi_sapien.cli.main", "generate", *ARGS, "--workers", "1", "--out", str(out)]
    process = subprocess.Popen(command, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and len(list((out / "problems").glob("0*"))) < 2:
        time.sleep(0.01)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    done = sorted(p.name for p in (out / "problems").glob("0*"))
    assert 2 <= len(done) < 4, "the run should have been killed part way"
    result = _pigi("generate", *ARGS, "--workers", "1", "--out", str(out))
    assert result.returncode == 0, result.stderr[-2000:]
    assert "resuming" in result.stderr
    assert _labels(out) == _labels(reference) and _digest(out) == _digest(reference)
    assert not [p for p in (out / "problems").iterdir() if p.name.startswith(".")]  # no staging left
    assert _pigi("dataset", "verify", str(out)).returncode == 0


def test_verify_names_a_corrupt_and_a_missing_file(reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "ds"
    shutil.copytree(reference, out)
    skeletons = out / "problems" / "000006" / "skeletons.json.gz"
    text = gzip.decompress(skeletons.read_bytes()).decode().replace('"label": 1', '"label": 0', 1)
    skeletons.write_bytes(gzip.compress(text.encode()))
    result = _pigi("dataset", "verify", str(out))
    assert result.returncode == 1 and "000006/skeletons.json.gz: corrupt" in result.stderr
    shutil.copytree(reference, out, dirs_exist_ok=True)
    (out / "problems" / "000007" / "plan.json.gz").unlink()
    result = _pigi("dataset", "verify", str(out))
    assert result.returncode == 1 and "000007/plan.json.gz: missing" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_resuming_with_other_settings_is_refused_and_changes_nothing(reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "ds"
    shutil.copytree(reference, out)
    before = _labels(out)
    result = _pigi("generate", TASK, "-n", "4", "--skeletons", "5", "--seed", "5", "--out", str(out))
    assert result.returncode == 2 and "settings.skeletons" in result.stderr
    assert _labels(out) == before


def test_scenes_from_another_dataset_are_labelled_as_recorded(reference: Path, tmp_path: Path) -> None:
    """`--scenes`: a solutions-mode dataset of the refine dataset's own scenes, whatever machine sampled them."""
    out = tmp_path / "solutions"
    args = [TASK, "-n", "2", "--skeletons", "4", "--seed", "5", "--labels", "solutions", "--out", str(out)]
    assert main(["generate", *args, "--workers", "1", "--scenes", str(reference)]) == 0
    ours, theirs = _labels(out), _labels(reference)
    for seed in ("000005", "000006"):
        assert ours[f"{seed}/spec.json"] == theirs[f"{seed}/spec.json"]
    assert json.loads((out / "dataset.json").read_text())["scenes"]


@pytest.mark.parametrize("setup", ["missing_seeds", "other_task"])
def test_scenes_of_other_seeds_or_another_task_are_refused_before_anything_is_written(
    reference: Path, tmp_path: Path, setup: str
) -> None:
    task, seed = (TASK, "3") if setup == "missing_seeds" else ("tasks/two_fridge_in.yaml", "5")
    out = tmp_path / "ds"
    result = _pigi("generate", task, "-n", "2", "--seed", seed, "--scenes", str(reference), "--out", str(out))
    message = "has no problem 3" if setup == "missing_seeds" else "its task config is not this task's"
    assert result.returncode == 2 and message in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        ("bad_task", "field 'goal.kind'"),
        ("under_a_file", "is a file"),
        ("foreign", "pigi did not write"),
        ("ray_address", "no Ray head node answers"),
        ("zero_cap", "argument --cap: must be a finite number of seconds above 0"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path: Path, setup: str, message: str) -> None:
    task = TASK
    out = tmp_path / "parent" / "ds"
    if setup == "bad_task":
        task = str(tmp_path / "task.yaml")
        Path(task).write_text("task: t\ngoal: {kind: fly}\n")
    if setup == "under_a_file":  # an output that cannot be created (root ignores permission bits)
        (tmp_path / "parent").write_text("a file")
    if setup == "foreign":
        out.mkdir(parents=True)
        (out / "notes.txt").write_text("mine")
    before = sorted(str(p) for p in tmp_path.rglob("*"))
    extra = {"ray_address": ["--backend", "ray", "--address", "127.0.0.1:1"], "zero_cap": ["--cap", "0"]}.get(setup, [])
    result = _pigi("generate", task, "-n", "2", "--out", str(out), *extra)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in result.stderr
    assert sorted(str(p) for p in tmp_path.rglob("*")) == before
