"""PIGINet checkpoints: the weights with everything needed to use and to judge them (settings, the
vocabulary and image encoder they were trained with, metrics, the datasets' digests).

Saved atomically; loaded with `weights_only=True` (no pickled code runs). A file that is missing,
truncated, not a PIGINet checkpoint, from another format version or encoder, or whose weights do not
fit its settings raises `CheckpointError` with one line naming the file and the fault.
"""

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

from pigi_sapien.errors import PigiError
from pigi_sapien.learning.encoders import IMAGE_ENCODER, IMAGE_FEATURES
from pigi_sapien.learning.model import PIGINet
from pigi_sapien.learning.phrases import VOCABULARY
from pigi_sapien.learning.settings import ModelSettings

FORMAT = "pigi-piginet"
VERSION = 1


class CheckpointError(PigiError):
    """A checkpoint cannot be used (exit 2): the message names the file and what is wrong."""


@dataclass
class Checkpoint:
    model: PIGINet
    info: dict[str, Any]  # metrics, datasets, training settings, history, ...

    @property
    def settings(self) -> ModelSettings:
        return self.model.settings

    @property
    def tasks(self) -> frozenset[str]:
        """The tasks of the datasets it was trained on (its model card's data table)."""
        return frozenset(str(d.get("task", "")) for d in self.info.get("datasets", []) if isinstance(d, dict))


def save_checkpoint(path: Path, model: PIGINet, info: dict[str, Any]) -> None:
    payload = {
        "format": FORMAT,
        "version": VERSION,
        "model": model.settings.to_json(),
        "image_encoder": IMAGE_ENCODER,
        "image_features": model.image_size,
        "vocabulary": list(VOCABULARY),
        "state": {k: v.detach().clone() for k, v in model.state_dict().items()},
        "info": info,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:  # written whole beside the target, then renamed over it: a reader never sees half a checkpoint
        torch.save(payload, staging)
        os.replace(staging, path)
    except BaseException:
        staging.unlink(missing_ok=True)
        raise


def load_checkpoint(path: Path) -> Checkpoint:
    if not path.is_file():
        raise CheckpointError(f"{path}: checkpoint not found" if not path.exists() else f"{path}: not a file")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many kinds for a damaged file: all mean the same to the user
        raise CheckpointError(
            f"{path}: not a readable checkpoint (truncated or corrupt: {type(exc).__name__})"
        ) from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not a PIGINet checkpoint")
    if payload.get("version") != VERSION:
        raise CheckpointError(f"{path}: checkpoint format version {payload.get('version')}, this pigi reads {VERSION}")
    if payload.get("image_encoder") != IMAGE_ENCODER or payload.get("image_features") != IMAGE_FEATURES:
        raise CheckpointError(
            f"{path}: trained with image encoder {payload.get('image_encoder')!r}, not {IMAGE_ENCODER!r}"
        )
    if tuple(payload.get("vocabulary", ())) != VOCABULARY:
        raise CheckpointError(f"{path}: trained on another domain vocabulary")
    try:
        # A checkpoint saved before the cost head existed has none (its settings do not name it).
        settings = ModelSettings.from_json({"cost_head": False, **payload["model"]})
        state = payload["state"]
        text = state.get("text_features") if settings.text == "pretrained" else None
        model = PIGINet(settings, IMAGE_FEATURES, text)
        model.load_state_dict(state)
    except (PigiError, KeyError, TypeError, ValueError, RuntimeError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise CheckpointError(f"{path}: weights do not match the checkpoint's settings ({first})") from None
    model.eval()
    return Checkpoint(model, dict(payload.get("info", {})))
