"""`pigi train CONFIG [--set key=value ...]`: PIGINet from labelled datasets into a checkpoint, with its
model card and training curves beside it."""

import argparse
import contextlib
import os
import shlex
from pathlib import Path
from typing import TYPE_CHECKING

from pigi_sapien.errors import PigiError

if TYPE_CHECKING:
    from pigi_sapien.learning.config import TrainConfig


def check_checkpoint_target(out: Path) -> None:
    """Refuse, before any work, to write over anything `pigi train` did not write itself."""
    from pigi_sapien.learning.card import card_path, curves_path, ours
    from pigi_sapien.learning.checkpoint import CheckpointError, load_checkpoint

    if out.suffix != ".pt":
        raise PigiError(f"out: {out}: a checkpoint's name ends in .pt")
    if out.exists():
        try:
            load_checkpoint(out)
        except CheckpointError:
            raise PigiError(f"out: {out} exists and is not a PIGINet checkpoint; not replacing it") from None
    for path in (card_path(out), curves_path(out)):
        if not ours(path):
            raise PigiError(f"out: {path} exists and was not written by pigi train; not replacing it")
    parent = out.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise PigiError(f"out: {out} cannot be created: {parent} is a file")


def make_checkpoint_folder(out: Path) -> list[Path]:
    """Create the checkpoint's folder and a test file in it (then remove the file), so that a path that
    cannot be written fails now, not after training: `os.access` says yes to root even where writing
    fails (/proc, a read-only mount). Returns the folders made, deepest first, for `remove_new_folders`."""
    made = [p for p in (out.parent, *out.parent.parents) if not p.exists()]
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        probe = out.with_name(f".{out.name}.probe-{os.getpid()}")
        with probe.open("wb") as f:
            f.write(b"pigi train")
        probe.unlink()
    except OSError as exc:
        remove_new_folders(made)
        raise PigiError(f"out: {out} cannot be written: {exc.strerror or exc}") from None
    return made


def remove_new_folders(made: list[Path]) -> None:
    for folder in made:
        with contextlib.suppress(OSError):
            folder.rmdir()  # only if still empty


def cmd_train(args: argparse.Namespace) -> int:
    from pigi_sapien.data.generate import code_version
    from pigi_sapien.data.integrity import open_verified
    from pigi_sapien.learning.config import load_train_config

    code = code_version()  # the code that trains: taken now, not after an hour of edits elsewhere
    config = load_train_config(Path(args.config), args.set)
    out = Path(config.out)
    check_checkpoint_target(out)
    for path in config.datasets:
        open_verified(path)  # every dataset is a whole pigi dataset before the work starts
    made = make_checkpoint_folder(out)
    try:
        return _train(args, config, out, code)
    except BaseException:
        remove_new_folders(made)  # nothing of a failed run is left, not even the folders it made
        raise


def _train(args: argparse.Namespace, config: "TrainConfig", out: Path, code: str) -> int:

    from pigi_sapien.data.training_set import load_training_problems
    from pigi_sapien.learning.card import write_card, write_curves
    from pigi_sapien.learning.checkpoint import save_checkpoint
    from pigi_sapien.learning.encoders import text_encoder_name, vocabulary_features
    from pigi_sapien.learning.model import parameter_count
    from pigi_sapien.learning.train import prior_threshold, train

    # the text encoder first: a bad CLIP folder fails before minutes of rendering
    text = vocabulary_features(config.text_encoder, config.clip) if config.model.text == "pretrained" else None
    images = config.model.objects in ("image", "both")
    problems, datasets = load_training_problems(config.datasets, config.training.views, images)
    result = train(problems, config.model, config.training, text)
    info = {
        "command": " ".join(
            shlex.quote(a) for a in ["pigi", "train", str(args.config), *(x for s in args.set for x in ("--set", s))]
        ),
        "config": str(args.config),
        "datasets": [d.to_json() for d in datasets],
        "model": config.model.to_json(),
        "training": config.training.to_json(),
        "validation": result.validation.to_json(),
        "validation_certain": result.validation_certain.to_json() if result.validation_certain else None,
        "validation_prior": result.validation_prior.to_json() if result.validation_prior else None,
        "validation_certain_prior": (
            result.validation_certain_prior.to_json() if result.validation_certain_prior else None
        ),
        "prior_threshold": prior_threshold(result.pos_weight),
        "best_epoch": result.best_epoch,
        "stopped": result.stopped,
        "history": result.history,
        "seconds": result.seconds,
        "train_problems": result.train_problems,
        "validation_problems": result.validation_problems,
        "pos_weight": result.pos_weight,
        "parameters": parameter_count(result.model),
        "text_encoder": text_encoder_name(config.text_encoder, config.clip) if text is not None else "one-hot words",
        "code": code,
    }
    save_checkpoint(out, result.model, info)
    card = write_card(out, info)
    curves = write_curves(out, result.history, result.best_epoch)
    print(f"{out}: validation {result.validation.line()} (epoch {result.best_epoch}, {result.seconds / 60:.1f} min)")
    threshold = prior_threshold(result.pos_weight)
    for name, metrics in (
        ("certain labels", result.validation_certain),
        (f"all labels at the prior threshold {threshold:.3f}", result.validation_prior),
        (f"certain labels at the prior threshold {threshold:.3f}", result.validation_certain_prior),
    ):
        if metrics is not None:
            print(f"  {name}: {metrics.line()}")
    print(f"model card {card}, curves {curves}")
    return 0


def cmd_score(args: argparse.Namespace) -> int:
    """`pigi score CHECKPOINT TASK --seed N`: a sampled problem's first k skeletons ranked by PIGINet."""
    import time

    from pigi_sapien.config.task import load_task
    from pigi_sapien.data.images import SpecScene
    from pigi_sapien.domain.extract import problem_from_spec
    from pigi_sapien.learning.scorer import PigiScorer
    from pigi_sapien.planners import create_scorer
    from pigi_sapien.planning.forbid_search import ForbidSearch
    from pigi_sapien.world.realise import realise

    config = load_task(Path(args.task))
    scorer = create_scorer("pigi", config.task, Path(args.checkpoint))  # a bad checkpoint fails before the scene
    assert isinstance(scorer, PigiScorer)
    spec = realise(config, args.seed).spec
    problem = problem_from_spec(spec)
    skeletons = ForbidSearch(problem).next_batch(args.k)
    start = time.perf_counter()
    bound = scorer.with_scene(SpecScene(spec.to_json()))
    assert isinstance(bound, PigiScorer)
    scores = bound.probabilities(problem, skeletons)
    seconds = time.perf_counter() - start
    print(f"problem {problem.name}: goal {' & '.join(str(g) for g in problem.goal)}; {len(skeletons)} skeletons")
    for rank, i in enumerate(sorted(range(len(skeletons)), key=lambda i: (-scores[i], i)), 1):
        print(f"{rank:4d}  {scores[i]:.3f}  [{len(skeletons[i]):2d}]  {skeletons[i].compact}")
    print(f"scored in {seconds:.2f} s (crops rendered and encoded on first use)")
    return 0
