"""`pigi train` through the real CLI on a committed dataset: a small model, one epoch."""

import subprocess
import sys
from pathlib import Path

import pytest

from pigi_sapien.learning.card import CARD_MARK
from pigi_sapien.learning.checkpoint import load_checkpoint
from pigi_sapien.learning.phrases import VOCABULARY
from tests.learning.helpers import tiny_clip

REPO = Path(__file__).resolve().parents[2]
DATASET = REPO / "datasets" / "two_fridge_pick" / "train"
SMALL = [
    f"datasets=[{DATASET}]",
    "model.objects=name",
    "model.text=onehot",
    "model.width=16",
    "model.feedforward=32",
    "training.epochs=1",
    "training.batch=256",
]


def pigi(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pigi_sapien.cli.main", *args], capture_output=True, text=True, cwd=REPO
    )


def _sets(out: Path, extra: list[str] | None = None) -> list[str]:
    return [x for s in [*SMALL, f"out={out}", *(extra or [])] for x in ("--set", s)]


@pytest.mark.skipif(not DATASET.is_dir(), reason="the committed two_fridge_pick dataset is not here")
def test_train_writes_checkpoint_card_and_curves(tmp_path: Path) -> None:
    out = tmp_path / "models" / "m.pt"
    done = pigi("train", "training/piginet.yaml", *_sets(out))
    assert done.returncode == 0, done.stderr
    checkpoint = load_checkpoint(out)
    assert checkpoint.info["datasets"][0]["problems"] == 150
    assert checkpoint.info["validation_problems"] == 15 and "AUROC" in done.stdout
    card = out.with_suffix(".md").read_text()
    assert card.startswith(CARD_MARK) and "pigi train training/piginet.yaml" in card
    assert out.with_suffix(".png").stat().st_size > 1000
    again = pigi("train", "training/piginet.yaml", *_sets(out))  # its own files are replaced
    assert again.returncode == 0, again.stderr


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["model.objects=pixels"], "field 'model.objects'"),
        (["training.epochs=0"], "training.epochs must be at least 1"),
        (["model.colour=red"], "field 'model.colour'"),
        (["datasets=[/nonexistent/dataset]"], "no such dataset folder"),
        (["model.text=pretrained", "text_encoder=clip"], "text_encoder clip needs clip"),
        (["model.text=pretrained", "text_encoder=clip", "clip=/nonexistent"], "not a CLIP checkpoint folder"),
    ],
)
def test_bad_config_is_one_line_and_exit_2(tmp_path: Path, extra: list[str], fragment: str) -> None:
    out = tmp_path / "m.pt"
    done = pigi("train", "training/piginet.yaml", *_sets(out, extra))
    assert done.returncode == 2 and fragment in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and not out.exists()


@pytest.mark.skipif(not DATASET.is_dir(), reason="the committed two_fridge_pick dataset is not here")
def test_train_with_the_text_tower_of_a_local_clip(tmp_path: Path) -> None:
    clip = tiny_clip(tmp_path / "clip")
    out = tmp_path / "m.pt"
    done = pigi(
        "train", "training/piginet.yaml", *_sets(out, ["model.text=pretrained", "text_encoder=clip", f"clip={clip}"])
    )
    assert done.returncode == 0, done.stderr
    checkpoint = load_checkpoint(out)
    assert tuple(checkpoint.model.text_features.shape) == (len(VOCABULARY), 16)  # CLIP's projection, not MiniLM's
    assert "CLIP text tower (clip)" in out.with_suffix(".md").read_text()


def test_a_file_of_the_users_at_out_is_left_alone(tmp_path: Path) -> None:
    for name in ("m.pt", "m.md"):
        user = tmp_path / name
        user.write_text("my notes\n")
        done = pigi("train", "training/piginet.yaml", *_sets(tmp_path / "m.pt"))
        assert done.returncode == 2 and "not replacing it" in done.stderr
        assert user.read_text() == "my notes\n"
        user.unlink()


@pytest.mark.parametrize("damage", ["truncated", "foreign"])
def test_a_bad_checkpoint_stops_plan_and_score_in_one_line(tmp_path: Path, damage: str) -> None:
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"PK\x03\x04 half a zip" if damage == "truncated" else b"{}")
    task = str(REPO / "tasks" / "two_fridge_pick.yaml")
    out = tmp_path / "plan"
    for args in (
        ("plan", task, "--planner", "pigi", "--checkpoint", str(bad), "--out", str(out)),
        ("score", str(bad), task),
    ):
        done = pigi(*args)
        assert done.returncode == 2, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1 and str(bad) in done.stderr
        assert "Traceback" not in done.stderr and not out.exists()


def test_checkpoint_is_only_for_learned_planners(tmp_path: Path) -> None:
    task = str(REPO / "tasks" / "two_fridge_pick.yaml")
    done = pigi("plan", task, "--checkpoint", str(tmp_path / "m.pt"), "--out", str(tmp_path / "plan"))
    assert done.returncode == 2 and "--checkpoint is for the learned planners" in done.stderr
