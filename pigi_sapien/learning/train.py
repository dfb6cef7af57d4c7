"""Training PIGINet: a 9:1 split by problem (never by skeleton), BCE with pos_weight = negatives /
positives, AdamW, early stopping on validation AUROC, the best epoch's weights kept.

Deterministic for a seed and a thread count on CPU: the split, the example order, the augmented views,
the initial-token shuffles and the identities all come from generators seeded by `TrainSettings.seed`.
"""

import copy
import logging
import random
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from pigi_sapien.domain.terms import Skeleton
from pigi_sapien.errors import ConfigError
from pigi_sapien.learning.batch import ProblemInputs, encode_batch
from pigi_sapien.learning.encoders import IMAGE_FEATURES
from pigi_sapien.learning.metrics import Metrics, evaluate
from pigi_sapien.learning.model import PIGINet
from pigi_sapien.learning.settings import ModelSettings, TrainSettings

log = logging.getLogger(__name__)


# Labels whose 0 may be wrong: refinement gave up for budget, hit the time cap, or (solutions mode) never ran.
DOUBTFUL = ("budget", "uncertain", "assumed")


@dataclass(frozen=True)
class TrainingProblem:
    inputs: ProblemInputs
    skeletons: tuple[Skeleton, ...]
    labels: tuple[int, ...]
    certainties: tuple[str, ...] = ()  # per skeleton, as the dataset records it ("bound", "refuted", ...)
    # Per skeleton, what refining it cost: the binder samples drawn, remembered prefixes included (so a cost
    # from scratch, whatever order the dataset was labelled in, and the same on any machine): the cost head's
    # target.
    costs: tuple[float, ...] = ()


@dataclass
class TrainingResult:
    model: PIGINet
    validation: Metrics
    best_epoch: int
    validation_certain: Metrics | None = None  # the same, without the 0 labels refinement gave up on
    # Both at `prior_threshold(pos_weight)` instead of 0.5: the decision the model's estimate of the
    # unweighted probability makes.
    validation_prior: Metrics | None = None
    validation_certain_prior: Metrics | None = None
    history: list[dict[str, Any]] = field(default_factory=list)
    seconds: float = 0.0
    stopped: str = ""  # "patience" or "epochs"
    train_problems: int = 0
    validation_problems: int = 0
    pos_weight: float = 1.0


def prior_threshold(pos_weight: float) -> float:
    """The score at which the model's estimate of P(feasible) is 1/2. Trained with pos_weight w, the BCE
    minimiser scores w·π / (w·π + 1 - π) for a true probability π, so π >= 1/2 exactly where the score is
    at least w / (1 + w): accuracy at 0.5 judges a decision skewed toward "feasible" by w."""
    return pos_weight / (1 + pos_weight)


def split_problems(
    problems: Sequence[TrainingProblem], fraction: float, seed: int
) -> tuple[list[TrainingProblem], list[TrainingProblem]]:
    """(train, validation): a seeded shuffle of whole problems; at least one problem in each when possible."""
    order = list(range(len(problems)))
    random.Random(seed).shuffle(order)
    held = 0
    if fraction > 0 and len(problems) > 1:
        held = min(max(round(len(problems) * fraction), 1), len(problems) - 1)
    validation = sorted(order[:held])
    training = sorted(order[held:])
    return [problems[i] for i in training], [problems[i] for i in validation]


Example = tuple[ProblemInputs, Skeleton, int, float]  # inputs, skeleton, label, refinement cost (nan: unknown)
COST_FLOOR = 1.0  # samples added before the log: a refutation before any sample (a shut door) is not free


def _examples(problems: Sequence[TrainingProblem], doubtful: bool = True) -> list[Example]:
    """Every (inputs, skeleton, label, cost); without `doubtful`, not the labels `DOUBTFUL` names."""
    return [
        (p.inputs, s, y, t)
        for p in problems
        for s, y, c, t in zip(p.skeletons, p.labels, _certainties(p), _costs(p), strict=True)
        if doubtful or c not in DOUBTFUL
    ]


def log_cost(costs: Sequence[float]) -> torch.Tensor:
    """The cost head's target: log(samples + COST_FLOOR); nan where the cost is unknown."""
    return torch.log(torch.tensor(list(costs), dtype=torch.float32) + COST_FLOOR)


def predict(model: PIGINet, items: Sequence[tuple[ProblemInputs, Skeleton]], batch: int = 256) -> np.ndarray:
    """Feasibility probabilities, deterministic (no shuffling, view 0)."""
    return predict_estimates(model, items, batch)[0]


def predict_estimates(
    model: PIGINet, items: Sequence[tuple[ProblemInputs, Skeleton]], batch: int = 256
) -> tuple[np.ndarray, np.ndarray | None]:
    """Feasibility probabilities and, with a cost head, expected refinement costs (None without one)."""
    probabilities, costs = [], []
    for start in range(0, len(items), batch):
        encoded = encode_batch(items[start : start + batch], model.settings, model.image_size)
        p, c = model.estimates(encoded)
        probabilities.append(p.numpy())
        if c is not None:
            costs.append(c.numpy())
    if not probabilities:
        return np.zeros(0), np.zeros(0) if model.cost is not None else None
    return np.concatenate(probabilities), np.concatenate(costs) if costs else None


def train(
    problems: Sequence[TrainingProblem],
    model_settings: ModelSettings,
    settings: TrainSettings,
    text_features: torch.Tensor | None,
    progress: bool = True,
) -> TrainingResult:
    # With more than one thread, the backward pass of the element gather (an accumulating index_put) adds
    # in a varying order unless torch is asked for its deterministic kernels (measured: weights differed by
    # 7e-5 after 3 epochs without it).
    was_deterministic = torch.are_deterministic_algorithms_enabled()
    torch.use_deterministic_algorithms(True)
    try:
        return _train(problems, model_settings, settings, text_features, progress)
    finally:
        torch.use_deterministic_algorithms(was_deterministic)


def _train(
    problems: Sequence[TrainingProblem],
    model_settings: ModelSettings,
    settings: TrainSettings,
    text_features: torch.Tensor | None,
    progress: bool,
) -> TrainingResult:
    torch.set_num_threads(settings.threads)
    torch.manual_seed(settings.seed)
    start = time.perf_counter()
    training, validation = split_problems(problems, settings.validation, settings.seed)
    examples = _examples(training, settings.train_on_doubtful)
    held = _examples(validation)
    if not examples:
        raise ValueError("no training examples")
    positives = sum(y for _, _, y, _ in examples)
    negatives = len(examples) - positives
    if not negatives and not settings.train_on_doubtful:
        raise ConfigError(
            "no 0 labels left to train on: every 0 is doubtful (budget, time cap, or first-solution labels); "
            "set training.train_on_doubtful=true to train on them"
        )
    pos_weight = negatives / positives if positives else 1.0
    model = PIGINet(model_settings, IMAGE_FEATURES, text_features)
    optimiser = torch.optim.AdamW(model.parameters(), lr=settings.learning_rate, weight_decay=settings.weight_decay)
    loss_fn = torch.nn.BCEWithLogitsLoss(pos_weight=torch.tensor(pos_weight))
    rng = random.Random(settings.seed)
    best: tuple[tuple[float, float], int, dict[str, torch.Tensor]] | None = None
    history: list[dict[str, Any]] = []
    stopped = "epochs"
    bar = tqdm(range(1, settings.epochs + 1), desc="epochs", unit="epoch", disable=not progress)
    for epoch in bar:
        t0 = time.perf_counter()
        model.train()
        order = list(range(len(examples)))
        rng.shuffle(order)
        total, seen = 0.0, 0
        for at in range(0, len(order), settings.batch):
            chosen = [examples[i] for i in order[at : at + settings.batch]]
            batch = encode_batch(
                [(p, s) for p, s, _, _ in chosen], model_settings, IMAGE_FEATURES, rng, [y for _, _, y, _ in chosen]
            )
            assert batch.labels is not None
            logits, predicted_cost = model.outputs(batch)
            loss = loss_fn(logits, batch.labels)
            if predicted_cost is not None and settings.cost_weight > 0:
                target = log_cost([t for *_, t in chosen])
                known = ~torch.isnan(target)
                if known.any():
                    loss = loss + settings.cost_weight * torch.mean((predicted_cost[known] - target[known]) ** 2)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(loss.detach()) * batch.size
            seen += batch.size
        judged = held or examples  # nothing held out (a tiny dataset): report the training set
        probabilities, costs = predict_estimates(model, [(p, s) for p, s, _, _ in judged])
        metrics = evaluate(probabilities, np.array([y for _, _, y, _ in judged]))
        record = {"epoch": epoch, "train_loss": total / seen, "seconds": time.perf_counter() - t0, **metrics.to_json()}
        if costs is not None:
            record["cost_error"] = cost_error(costs, [t for *_, t in judged])
        history.append(record)
        bar.set_postfix(loss=f"{total / seen:.3f}", auroc=f"{metrics.auroc:.3f}", acc=f"{metrics.accuracy:.3f}")
        log.info("epoch %d: train loss %.4f; validation %s", epoch, total / seen, metrics.line())
        quality = (metrics.auroc, -metrics.loss)  # AUROC first; ties (1.0 on easy data) go to the lower loss
        if best is None or quality > best[0]:
            best = (quality, epoch, copy.deepcopy(model.state_dict()))
        elif epoch - best[1] >= settings.patience:
            stopped = "patience"
            break
    assert best is not None
    model.load_state_dict(best[2])
    model.eval()
    final = history[best[1] - 1]
    final_metrics = _final_metrics(model, validation, prior_threshold(pos_weight))
    return TrainingResult(
        model=model,
        validation=Metrics(**{k: final[k] for k in Metrics.__dataclass_fields__}),
        best_epoch=best[1],
        history=history,
        seconds=time.perf_counter() - start,
        stopped=stopped,
        train_problems=len(training),
        validation_problems=len(validation),
        pos_weight=pos_weight,
        validation_certain=final_metrics[0],
        validation_prior=final_metrics[1],
        validation_certain_prior=final_metrics[2],
    )


def _final_metrics(
    model: PIGINet, problems: Sequence[TrainingProblem], threshold: float
) -> tuple[Metrics | None, Metrics | None, Metrics | None]:
    """The kept model's validation metrics on the certain labels (1s, and 0s refinement refuted) at 0.5,
    and on all and on the certain labels at `threshold`."""
    items = [(p, s, y, c) for p in problems for s, y, c in zip(p.skeletons, p.labels, _certainties(p), strict=True)]
    if not items:
        return None, None, None
    scores = predict(model, [(p.inputs, s) for p, s, _, _ in items])
    labels = np.array([y for _, _, y, _ in items])
    certain = np.array([c is not None and c not in DOUBTFUL for *_, c in items])
    if not certain.any():
        return None, evaluate(scores, labels, threshold), None
    return (
        evaluate(scores[certain], labels[certain]),
        evaluate(scores, labels, threshold),
        evaluate(scores[certain], labels[certain], threshold),
    )


def cost_error(predicted: np.ndarray, costs: Sequence[float]) -> float | None:
    """Root mean squared error of the predicted log cost, over the skeletons whose cost is known."""
    target = log_cost(costs).numpy()
    known = ~np.isnan(target)
    if not known.any():
        return None
    return float(np.sqrt(np.mean((np.log(predicted[known]) - target[known]) ** 2)))


def _costs(problem: TrainingProblem) -> tuple[float, ...]:
    """Per skeleton, its recorded refinement cost; nan throughout where the problem gives none."""
    if len(problem.costs) == len(problem.labels):
        return problem.costs
    return (float("nan"),) * len(problem.labels)


def _certainties(problem: TrainingProblem) -> tuple[str | None, ...]:
    """Per skeleton, its certainty; None throughout for a problem whose record gives none."""
    if len(problem.certainties) == len(problem.labels):
        return problem.certainties
    return (None,) * len(problem.labels)
