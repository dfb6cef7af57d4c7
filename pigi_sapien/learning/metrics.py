"""Validation metrics of a binary feasibility predictor: accuracy, precision, recall and F1 at a
threshold, AUROC (the Mann-Whitney statistic, ties counted half) and expected calibration error."""

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class Metrics:
    count: int
    positives: int
    loss: float  # mean unweighted binary cross-entropy
    accuracy: float
    precision: float
    recall: float
    f1: float
    auroc: float
    calibration_error: float

    def to_json(self) -> dict[str, float | int]:
        return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in asdict(self).items()}

    def line(self) -> str:
        return (
            f"acc {self.accuracy:.3f}  prec {self.precision:.3f}  rec {self.recall:.3f}  F1 {self.f1:.3f}  "
            f"AUROC {self.auroc:.3f}  ECE {self.calibration_error:.3f}  loss {self.loss:.3f}"
        )


def auroc(scores: np.ndarray, labels: np.ndarray) -> float:
    """Probability that a random positive scores above a random negative (ties count half); 0.5 when
    one class is missing."""
    scores, labels = np.asarray(scores, float), np.asarray(labels).astype(bool)
    positives, negatives = int(labels.sum()), int((~labels).sum())
    if positives == 0 or negatives == 0:
        return 0.5
    order = np.argsort(scores, kind="mergesort")
    ranks = np.empty(len(scores))
    sorted_scores = scores[order]
    start = 0
    while start < len(scores):  # average ranks over ties
        end = start
        while end + 1 < len(scores) and sorted_scores[end + 1] == sorted_scores[start]:
            end += 1
        ranks[order[start : end + 1]] = (start + end) / 2 + 1
        start = end + 1
    return float((ranks[labels].sum() - positives * (positives + 1) / 2) / (positives * negatives))


def calibration_error(probabilities: np.ndarray, labels: np.ndarray, bins: int = 10) -> float:
    """Expected calibration error over equal-width probability bins."""
    p, y = np.asarray(probabilities, float), np.asarray(labels, float)
    if len(p) == 0:
        return 0.0
    index = np.minimum((p * bins).astype(int), bins - 1)
    total = 0.0
    for b in range(bins):
        inside = index == b
        if inside.any():
            total += inside.sum() * abs(p[inside].mean() - y[inside].mean())
    return float(total / len(p))


def evaluate(probabilities: np.ndarray, labels: np.ndarray, threshold: float = 0.5) -> Metrics:
    p, y = np.asarray(probabilities, float), np.asarray(labels).astype(int)
    predicted = p >= threshold
    tp = int((predicted & (y == 1)).sum())
    fp = int((predicted & (y == 0)).sum())
    fn = int((~predicted & (y == 1)).sum())
    clipped = np.clip(p, 1e-7, 1 - 1e-7)
    loss = float(-(y * np.log(clipped) + (1 - y) * np.log(1 - clipped)).mean()) if len(p) else 0.0
    precision = tp / (tp + fp) if tp + fp else 0.0
    recall = tp / (tp + fn) if tp + fn else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    return Metrics(
        count=len(p),
        positives=int(y.sum()),
        loss=loss,
        accuracy=float((predicted == (y == 1)).mean()) if len(p) else 0.0,
        precision=precision,
        recall=recall,
        f1=f1,
        auroc=auroc(p, y),
        calibration_error=calibration_error(p, y),
    )
