"""`pigi train`'s YAML config, validated into typed settings (errors name the field):

    datasets: [datasets/two_fridge_in/train]      # one or more `pigi generate` datasets
    out: checkpoints/two_fridge_in/piginet.pt      # the checkpoint; its model card and curves go beside it
    model: {objects: both, values: all, ...}       # learning.settings.ModelSettings
    training: {epochs: 40, seed: 0, ...}           # learning.settings.TrainSettings
    text_encoder: minilm                           # or clip, with
    clip: /path/to/a/local/clip-checkpoint         # a Hugging Face CLIP folder (config.json, weights, tokenizer)

`--set key=value` overrides any field before validation (`--set model.values=none`, `--set
training.seed=3`); values are read as YAML scalars.
"""

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, model_validator

from pigi_sapien.config.loading import load_yaml_model, validate_model
from pigi_sapien.errors import ConfigError
from pigi_sapien.learning.settings import ModelSettings, TrainSettings


class TrainConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    datasets: list[str] = Field(min_length=1)
    out: str
    model: ModelSettings = ModelSettings()
    training: TrainSettings = TrainSettings()
    # Where the phrase features come from (`model.text: pretrained`): MiniLM, or the text tower of a local
    # CLIP checkpoint (the folder `clip`), for users who have one. Only training reads them.
    text_encoder: Literal["minilm", "clip"] = "minilm"
    clip: str | None = None

    @model_validator(mode="after")
    def _clip_folder(self) -> "TrainConfig":
        if self.text_encoder == "clip" and self.model.text == "pretrained":
            if self.clip is None:
                raise ValueError("text_encoder clip needs clip: the folder of a local CLIP checkpoint")
            if not (Path(self.clip) / "config.json").is_file():
                raise ValueError(f"clip: {self.clip} is not a CLIP checkpoint folder (no config.json)")
        return self


def apply_overrides(data: dict[str, Any], overrides: Sequence[str]) -> dict[str, Any]:
    out: dict[str, Any] = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
    for item in overrides:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise ConfigError(f"--set {item!r}: expected key=value, e.g. training.epochs=5")
        try:
            value = yaml.safe_load(raw) if raw else ""
        except yaml.YAMLError:
            raise ConfigError(f"--set {item!r}: the value is not a YAML scalar") from None
        target = out
        *parents, leaf = key.split(".")
        for part in parents:
            child = target.get(part)
            if child is None:
                child = target[part] = {}
            if not isinstance(child, dict):
                raise ConfigError(f"--set {item!r}: {part!r} is not a section")
            target = child
        target[leaf] = value
    return out


def load_train_config(path: Path, overrides: Sequence[str] = ()) -> TrainConfig:
    base = load_yaml_model(path, _Raw).data
    data = apply_overrides(base, overrides)
    try:
        return validate_model(data, TrainConfig, str(path))
    except ConfigError as exc:  # the settings' own checks name the field but not the file
        message = str(exc)
        raise ConfigError(message if message.startswith(str(path)) else f"{path}: {message}") from None


class _Raw(BaseModel):
    """The file as a mapping, before overrides (validation happens after them)."""

    model_config = ConfigDict(extra="allow")

    @property
    def data(self) -> dict[str, Any]:
        return dict(self.model_extra or {})
