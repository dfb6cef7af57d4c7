"""Issue 29's cases through the real CLI: resume never re-signs corrupt data, a refused run writes nothing,
bad input is caught before the work (and before any progress bar), and counts add up.

The datasets are copies of a committed test set (50 problems): resuming it labels nothing, so each case
runs in seconds.
"""

import gzip
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pigi_sapien.data.store import label_digest
from tests.cli.test_bad_input import _assert_one_clean_line, _snapshot

REPO = Path(__file__).resolve().parents[2]
COMMITTED = REPO / "datasets" / "two_fridge_pick" / "test"
TASK = str(REPO / "tasks" / "two_fridge_pick.yaml")
# The committed set's own command (its identity): labelled in its recorded scenes (issue 32's relabelling).
RESUME = ["generate", TASK, "-n", "50", "--seed", "100000", "--scenes", str(COMMITTED)]
SMALL_MODEL = [
    x
    for s in ("model.objects=name", "model.text=onehot", "model.width=16", "model.feedforward=32", "training.epochs=1")
    for x in ("--set", s)
]

pytestmark = pytest.mark.skipif(not COMMITTED.is_dir(), reason="the committed two_fridge_pick test set is not here")


def pigi(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pigi_sapien.cli.main", *args], capture_output=True, text=True, cwd=cwd, timeout=600
    )


def one_line(result: subprocess.CompletedProcess[str], code: int, fragment: str) -> str:
    """The run exited with `code` and printed exactly one line on stderr (no bar before it, no traceback)."""
    _assert_one_clean_line(result, code, fragment)
    return result.stderr.strip()


@pytest.fixture
def dataset(tmp_path: Path) -> Path:
    out = tmp_path / "ds"
    shutil.copytree(COMMITTED, out)
    (out / ".lock").unlink(missing_ok=True)
    return out


def _rewrite_gz(path: Path, edit: object) -> None:
    data = json.loads(gzip.decompress(path.read_bytes()))
    edit(data)  # type: ignore[operator]
    path.write_bytes(gzip.compress((json.dumps(data, indent=1, sort_keys=True) + "\n").encode(), mtime=0))


def _flip_first_label(data: dict[str, list[dict[str, int]]]) -> None:
    data["skeletons"][0]["label"] = 1 - data["skeletons"][0]["label"]


def test_resuming_a_dataset_with_a_label_flipped_by_hand_stops_and_rewrites_nothing(dataset: Path) -> None:
    _rewrite_gz(dataset / "problems" / "100007" / "skeletons.json.gz", _flip_first_label)
    before = _snapshot(dataset)
    line = one_line(pigi(*RESUME, "--out", str(dataset)), 1, "problems/100007/skeletons.json.gz")
    assert "nothing was changed" in line
    assert _snapshot(dataset) == before  # the manifest is not re-signed, no lock file is left
    assert pigi("dataset", "verify", str(dataset)).returncode == 1  # and verify still catches it


def test_a_resume_refused_for_a_truncated_file_writes_nothing(dataset: Path) -> None:
    plan = dataset / "problems" / "100003" / "plan.json.gz"
    plan.write_bytes(plan.read_bytes()[:60])
    before = _snapshot(dataset)
    one_line(pigi(*RESUME, "--out", str(dataset)), 1, "not a whole gzip file")
    assert _snapshot(dataset) == before and not (dataset / ".lock").exists()


def _drop_from_manifest(dataset: Path, seed: int) -> None:
    """As a run killed between putting problem `seed` in place and rewriting the manifest leaves it."""
    path = dataset / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["seeds"].remove(seed)
    manifest["files"] = {k: v for k, v in manifest["files"].items() if f"/{seed:06d}/" not in k}
    manifest["label_digest"] = label_digest(manifest["files"])
    path.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")


def test_a_whole_problem_the_manifest_does_not_list_yet_is_adopted(dataset: Path) -> None:
    original = (dataset / "manifest.json").read_text()
    _drop_from_manifest(dataset, 100011)
    done = pigi(*RESUME, "--out", str(dataset))
    assert done.returncode == 0, done.stderr
    assert "adopted 1 whole problems" in done.stderr
    assert (dataset / "manifest.json").read_text() == original  # signed again exactly as it was
    assert pigi("dataset", "verify", str(dataset)).returncode == 0
    assert not (dataset / ".lock").exists()  # the run removed the lock file it made


def test_a_problem_the_manifest_does_not_list_is_adopted_only_whole(dataset: Path) -> None:
    _drop_from_manifest(dataset, 100011)
    (dataset / "problems" / "100011" / "run.json").unlink()
    before = _snapshot(dataset)
    one_line(pigi(*RESUME, "--out", str(dataset)), 1, "not whole (run.json missing)")
    assert _snapshot(dataset) == before


def test_an_unlisted_problem_that_cannot_be_read_is_not_adopted(dataset: Path) -> None:
    """What the manifest does not vouch for is read whole before it is adopted: a corrupt one stops the run."""
    _drop_from_manifest(dataset, 100011)
    spec = dataset / "problems" / "100011" / "spec.json.gz"
    spec.write_bytes(b"not gzip")
    before = _snapshot(dataset)
    one_line(pigi(*RESUME, "--out", str(dataset)), 1, "100011")
    assert _snapshot(dataset) == before


def test_verify_refuses_manifest_entries_outside_the_dataset(dataset: Path, tmp_path: Path) -> None:
    (tmp_path / "x").write_text("someone else's file\n")
    path = dataset / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["files"]["../../x"] = "0" * 64
    path.write_text(json.dumps(manifest))
    one_line(pigi("dataset", "verify", str(dataset)), 1, "'../../x', which is not a file of a problem")
    one_line(pigi(*RESUME, "--out", str(dataset)), 1, "'../../x'")


def test_train_says_up_front_that_a_folder_is_not_a_dataset(dataset: Path, tmp_path: Path) -> None:
    (dataset / ".pigi-output.json").unlink()
    out = tmp_path / "m.pt"
    result = pigi("train", "training/piginet.yaml", "--set", f"datasets=[{dataset}]", "--set", f"out={out}")
    one_line(result, 2, "not a pigi dataset")
    assert result.stdout == "" and not out.exists()


def test_train_on_a_truncated_dataset_is_one_line_without_a_progress_bar(dataset: Path, tmp_path: Path) -> None:
    spec = dataset / "problems" / "100020" / "spec.json.gz"
    spec.write_bytes(spec.read_bytes()[:50])
    out = tmp_path / "models" / "m.pt"
    result = pigi(
        "train", "training/piginet.yaml", *SMALL_MODEL, "--set", f"datasets=[{dataset}]", "--set", f"out={out}"
    )
    one_line(result, 1, "problems/100020/spec.json.gz")
    assert not (tmp_path / "models").exists()


def test_dataset_render_of_a_truncated_dataset_is_one_line_without_a_progress_bar(dataset: Path) -> None:
    spec = dataset / "problems" / "100030" / "spec.json.gz"
    spec.write_bytes(spec.read_bytes()[:50])
    one_line(pigi("dataset", "render", str(dataset)), 2, "problems/100030: unreadable problem")


@pytest.mark.parametrize("where", ["/proc/pigi-train/m.pt", "/proc/m.pt"])
def test_a_checkpoint_path_that_cannot_be_written_fails_before_training(dataset: Path, where: str) -> None:
    """As root, os.access says /proc is writable; creating the folder and a test file says it is not."""
    result = pigi(
        "train", "training/piginet.yaml", *SMALL_MODEL, "--set", f"datasets=[{dataset}]", "--set", f"out={where}"
    )
    one_line(result, 2, f"out: {where} cannot be written")
    assert result.stdout == ""  # nothing was trained


def test_a_per_task_checkpoint_on_another_task_says_so() -> None:
    """A two_fridge_in model scoring one_fridge_table_pick's skeletons: a warning on stderr, the ranking kept."""
    checkpoint = REPO / "checkpoints" / "two_fridge_in" / "piginet.pt"
    if not checkpoint.is_file():
        pytest.skip("the shipped two_fridge_in model is not here")
    result = pigi("score", str(checkpoint), str(REPO / "tasks" / "one_fridge_table_pick.yaml"), "-k", "2")
    assert result.returncode == 0, result.stderr
    warning = [line for line in result.stderr.splitlines() if line.startswith("pigi: warning:")]
    assert len(warning) == 1 and "trained on two_fridge_in, not on one_fridge_table_pick" in warning[0]
    assert result.stdout.count("\n") >= 3  # still ranked: the warning does not stop the command
