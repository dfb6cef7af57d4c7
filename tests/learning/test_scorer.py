from pathlib import Path

import numpy as np
import pytest
import torch
from PIL import Image

from pigi_sapien.errors import PigiError
from pigi_sapien.learning import scorer as scorer_module
from pigi_sapien.learning.checkpoint import save_checkpoint
from pigi_sapien.learning.encoders import IMAGE_FEATURES
from pigi_sapien.learning.model import PIGINet
from pigi_sapien.learning.scorer import PigiScorer, has_shipped_checkpoint, shipped_checkpoint
from pigi_sapien.learning.settings import ModelSettings
from pigi_sapien.planning.scorers import BaselineScorer, SceneScorer, select
from tests.learning.helpers import problem, skeletons


def _checkpoint(path: Path, objects: str) -> Path:
    torch.manual_seed(0)
    settings = ModelSettings(text="onehot", objects=objects, width=32, feedforward=64)  # type: ignore[arg-type]
    save_checkpoint(path, PIGINet(settings, IMAGE_FEATURES, None), {})
    return path


class FolderScene:
    """A SceneView over crop files in a folder."""

    def __init__(self, folder: Path, names: list[str]) -> None:
        self.folder = folder
        rng = np.random.default_rng(0)
        for name in names:
            image = np.zeros((64, 64, 3), np.uint8)
            image[10:50, 10:50] = rng.integers(0, 256, 3)
            Image.fromarray(image).save(folder / f"{name.replace(':', '__')}.png")
        self.names = names

    @property
    def key(self) -> str:
        return f"test-{self.folder.name}"

    def crops(self) -> dict[str, Path]:
        return {n: self.folder / f"{n.replace(':', '__')}.png" for n in self.names}

    def windows(self) -> dict[str, tuple[float, float, float, float]]:
        return {n: (0.1 * i % 1, 0.2, 0.1 * i % 1 + 0.1, 0.3) for i, n in enumerate(self.names)}


def test_pigi_scores_are_probabilities_and_pigi01_binarises(tmp_path: Path) -> None:
    path = _checkpoint(tmp_path / "m.pt", "name")
    p = problem()
    batch = skeletons(p)
    pigi = PigiScorer.load(path)
    scores = pigi.score(p, batch)
    assert pigi.name == "pigi" and all(0 < s < 1 for s in scores) and len(set(scores)) > 1
    binary = PigiScorer.load(path, accept=float(np.median(scores)))
    assert binary.name == "pigi01"
    assert binary.score(p, batch) == [1.0 if s >= np.median(scores) else 0.0 for s in scores]
    assert select(scores, "none")[0] == int(np.argmax(scores))


def test_a_scorer_that_looks_needs_the_scene(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PIGI_CACHE_DIR", str(tmp_path / "cache"))
    path = _checkpoint(tmp_path / "m.pt", "image")
    p = problem()
    pigi = PigiScorer.load(path)
    assert isinstance(pigi, SceneScorer) and not isinstance(BaselineScorer(), SceneScorer)
    with pytest.raises(PigiError, match="bind the scorer to a scene"):
        pigi.score(p, skeletons(p))
    (tmp_path / "crops").mkdir()
    scene = FolderScene(tmp_path / "crops", [o.name for o in p.objects])
    bound = pigi.with_scene(scene)
    scores = bound.score(p, skeletons(p))
    assert len(scores) == len(skeletons(p)) and bound.score(p, skeletons(p)) == scores


def test_shipped_checkpoint_per_task_then_split_then_all(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(scorer_module, "CHECKPOINTS_DIR", tmp_path)
    with pytest.raises(PigiError, match="no shipped PIGINet checkpoint"):
        shipped_checkpoint("two_fridge_in_real")
    assert not has_shipped_checkpoint("two_fridge_in")
    for name in ("all", "two_fridge_in"):
        (tmp_path / name).mkdir()
        _checkpoint(tmp_path / name / "piginet.pt", "name")
    assert shipped_checkpoint("two_fridge_in_real") == tmp_path / "two_fridge_in" / "piginet.pt"
    assert shipped_checkpoint("one_fridge_table_in_stapler") == tmp_path / "all" / "piginet.pt"
    assert has_shipped_checkpoint("two_fridge_in")
