from pathlib import Path

import pytest
import torch

from pigi_sapien.learning.batch import ProblemInputs, encode_batch
from pigi_sapien.learning.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from pigi_sapien.learning.encoders import IMAGE_FEATURES
from pigi_sapien.learning.model import PIGINet
from pigi_sapien.learning.settings import ModelSettings
from tests.learning.helpers import problem, skeletons


@pytest.fixture
def saved(tmp_path: Path) -> tuple[Path, PIGINet]:
    torch.manual_seed(0)
    net = PIGINet(ModelSettings(text="onehot", objects="name", width=32, feedforward=64), IMAGE_FEATURES, None).eval()
    path = tmp_path / "m.pt"
    save_checkpoint(path, net, {"validation": {"auroc": 0.5}})
    return path, net


def test_round_trip_scores_identically(saved: tuple[Path, PIGINet]) -> None:
    path, net = saved
    loaded = load_checkpoint(path)
    p = problem()
    items = [(ProblemInputs(p), s) for s in skeletons(p)]
    batch = encode_batch(items, net.settings, IMAGE_FEATURES)
    assert torch.equal(net.probabilities(batch), loaded.model.probabilities(batch))
    assert loaded.settings == net.settings and loaded.info["validation"]["auroc"] == 0.5


def _fails(path: Path, fragment: str) -> None:
    with pytest.raises(CheckpointError) as info:
        load_checkpoint(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message and fragment in message
    assert info.value.exit_code == 2


def test_damaged_or_foreign_files_give_one_line(saved: tuple[Path, PIGINet], tmp_path: Path) -> None:
    path, _ = saved
    data = path.read_bytes()
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(data[: len(data) // 2])
    _fails(truncated, "truncated or corrupt")
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a checkpoint at all")
    _fails(garbage, "truncated or corrupt")
    foreign = tmp_path / "foreign.pt"
    torch.save({"weights": torch.zeros(3)}, foreign)
    _fails(foreign, "not a PIGINet checkpoint")
    _fails(tmp_path / "missing.pt", "not found")


def test_weights_that_do_not_fit_the_settings(saved: tuple[Path, PIGINet], tmp_path: Path) -> None:
    path, _ = saved
    payload = torch.load(path, weights_only=True)
    payload["model"]["width"] = 64
    payload["model"]["feedforward"] = 128
    mismatched = tmp_path / "mismatched.pt"
    torch.save(payload, mismatched)
    _fails(mismatched, "do not match")
    payload = torch.load(path, weights_only=True)
    payload["vocabulary"] = ["move"]
    other = tmp_path / "other.pt"
    torch.save(payload, other)
    _fails(other, "vocabulary")
