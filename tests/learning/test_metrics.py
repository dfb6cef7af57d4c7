import numpy as np
import pytest
from sklearn import metrics as sk

from pigi_sapien.learning.metrics import auroc, calibration_error, evaluate


@pytest.mark.parametrize("seed", range(5))
def test_against_scikit_learn(seed: int) -> None:
    rng = np.random.default_rng(seed)
    labels = rng.integers(0, 2, 200)
    scores = np.round(np.clip(labels * 0.3 + rng.normal(0.4, 0.25, 200), 0, 1), 1)  # many ties
    assert auroc(scores, labels) == pytest.approx(sk.roc_auc_score(labels, scores))
    m = evaluate(scores, labels)
    predicted = scores >= 0.5
    assert m.accuracy == pytest.approx(sk.accuracy_score(labels, predicted))
    assert m.precision == pytest.approx(sk.precision_score(labels, predicted, zero_division=0))
    assert m.recall == pytest.approx(sk.recall_score(labels, predicted))
    assert m.f1 == pytest.approx(sk.f1_score(labels, predicted))
    assert m.loss == pytest.approx(sk.log_loss(labels, np.clip(scores, 1e-7, 1 - 1e-7)))


def test_calibration_error_by_hand() -> None:
    # bin [0.1, 0.2): mean 0.1, accuracy 0; bin [0.9, 1]: mean 0.9, accuracy 1/2
    p = np.array([0.1, 0.1, 0.9, 0.9])
    y = np.array([0, 0, 1, 0])
    assert calibration_error(p, y) == pytest.approx((2 * 0.1 + 2 * 0.4) / 4)
    assert auroc(np.array([0.2, 0.3]), np.array([1, 1])) == 0.5
