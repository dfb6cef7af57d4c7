"""A trained model's card (Markdown: data, config, seed, validation metrics, training time, the command
that made it) and its training curves (PNG), written beside the checkpoint. Both carry a mark so that
`pigi train` replaces only files it wrote itself."""

import json
import math
import os
from pathlib import Path
from typing import Any

CARD_MARK = "<!-- written by pigi train -->"
PNG_MARK = "pigi train"


def card_path(checkpoint: Path) -> Path:
    return checkpoint.with_suffix(".md")


def curves_path(checkpoint: Path) -> Path:
    return checkpoint.with_suffix(".png")


def ours(path: Path) -> bool:
    """Whether an existing card or curves file was written by `pigi train` (absent files count as ours)."""
    if not path.exists():
        return True
    if not path.is_file():
        return False
    if path.suffix == ".md":
        with path.open("rb") as f:
            return f.readline().decode(errors="replace").strip() == CARD_MARK
    try:
        from PIL import Image

        with Image.open(path) as image:
            return bool(image.info.get("Software") == PNG_MARK)
    except OSError:
        return False


def _write(path: Path, data: bytes) -> None:
    staging = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        staging.write_bytes(data)
        os.replace(staging, path)
    except BaseException:
        staging.unlink(missing_ok=True)
        raise


def write_card(checkpoint: Path, info: dict[str, Any]) -> Path:
    v = info["validation"]
    rows = "\n".join(
        "| "
        + " | ".join([d["path"], d["task"], str(d["problems"]), str(d["skeletons"]), str(d["positives"])])
        + f" | `{d['label_digest'][:12]}` |"
        for d in info["datasets"]
    )
    keys = ("accuracy", "precision", "recall", "f1", "auroc", "calibration_error", "loss")
    threshold = info.get("prior_threshold")
    rows_of_metrics = [
        ("all", "0.5", v),
        ("certain", "0.5", info.get("validation_certain")),
        ("all", f"{threshold:.3f} (prior)" if threshold is not None else "", info.get("validation_prior")),
        ("certain", f"{threshold:.3f} (prior)" if threshold is not None else "", info.get("validation_certain_prior")),
    ]
    scores = "\n".join(
        f"| {labels} | {at} | " + " | ".join(f"{m[k]:.3f}" for k in keys) + f" | {m['count']} | {m['positives']} |"
        for labels, at, m in rows_of_metrics
        if m
    )
    kept = info["history"][info["best_epoch"] - 1] if info.get("history") else {}
    cost = kept.get("cost_error")
    cost_line = (
        f"\nCost head: validation error of the predicted log binder samples of refinement {cost:.3f} (RMSE; a "
        f"factor of {math.exp(cost):.2f}) at the kept epoch; the planner orders by probability over this cost.\n"
        if cost is not None
        else ""
    )
    text = f"""{CARD_MARK}
# PIGINet: `{checkpoint.name}`

Feasibility predictor for plan skeletons (the paper's section 4), trained by:

    {info["command"]}

## Data
| dataset | task | problems | skeletons | feasible | label digest |
|---|---|---|---|---|---|
{rows}

Split by problem, seed {info["training"]["seed"]}: {info["train_problems"]} problems for training,
{info["validation_problems"]} for validation; pos_weight = negatives / positives = {info["pos_weight"]:.3f}.

## Validation (best epoch {info["best_epoch"]} of {len(info["history"])}, stopped by {info["stopped"]})
"certain" leaves out the 0 labels refinement gave up on for budget rather than refuted; "prior" is the score
w / (1 + w) at which the model's estimate of the unweighted probability is 1/2 (w = pos_weight). AUROC,
calibration error and loss do not depend on the threshold.

| labels | threshold | accuracy | precision | recall | F1 | AUROC | calibration error | loss | skeletons | feasible |
|---|---|---|---|---|---|---|---|---|---|---|
{scores}
{cost_line}
Training took {info["seconds"] / 60:.1f} minutes on {info["training"]["threads"]} CPU threads; code {info["code"]};
{info["parameters"]:,} parameters; phrase features from {info.get("text_encoder", "all-MiniLM-L6-v2")}.
Curves: `{curves_path(checkpoint).name}`.

## Settings
```json
{json.dumps({"model": info["model"], "training": info["training"]}, indent=1, sort_keys=True)}
```
"""
    path = card_path(checkpoint)
    _write(path, text.encode())
    return path


def write_curves(checkpoint: Path, history: list[dict[str, Any]], best_epoch: int | None = None) -> Path:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image, PngImagePlugin

    epochs = [h["epoch"] for h in history]
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.4))
    left.plot(epochs, [h["train_loss"] for h in history], label="train loss (weighted BCE + cost)")
    left.plot(epochs, [h["loss"] for h in history], label="validation loss (BCE)")
    if any(h.get("cost_error") is not None for h in history):
        left.plot(epochs, [h.get("cost_error") for h in history], label="validation cost error (log samples)")
    left.set_xlabel("epoch")
    left.legend()
    for key in ("accuracy", "auroc", "f1"):
        right.plot(epochs, [h[key] for h in history], label=f"validation {key}")
    right.set_xlabel("epoch")
    right.set_ylim(0, 1)
    if best_epoch is not None:
        for axis in (left, right):
            axis.axvline(best_epoch, color="grey", linestyle=":", label=None)
        right.annotate(f" kept: epoch {best_epoch}", (best_epoch, 0.02), color="grey")
    right.legend(loc="center right")
    fig.suptitle(checkpoint.name)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=90)
    plt.close(fig)
    buffer.seek(0)
    meta = PngImagePlugin.PngInfo()
    meta.add_text("Software", PNG_MARK)
    out = io.BytesIO()
    Image.open(buffer).save(out, format="png", pnginfo=meta)
    path = curves_path(checkpoint)
    _write(path, out.getvalue())
    return path
