from dataclasses import replace

import numpy as np
import torch

from pigi_sapien.domain.terms import Skeleton
from pigi_sapien.learning.batch import ProblemInputs
from pigi_sapien.learning.settings import ModelSettings, TrainSettings
from pigi_sapien.learning.train import (
    TrainingProblem,
    _examples,
    predict,
    predict_estimates,
    prior_threshold,
    split_problems,
    train,
)
from tests.learning.helpers import inputs, problem, skeletons

SETTINGS = ModelSettings(objects="name", text="onehot", width=32, feedforward=64, dropout=0.0)


def _rule(door_open: bool, skeleton: Skeleton) -> int:
    """A geometry-free stand-in for feasibility that needs the later actions: the first position (always
    `move`) sees them only through the goal and initial tokens."""
    return int(any(a.name == "pull_open" for a in skeleton.actions))


def tiny() -> list[TrainingProblem]:
    out = []
    for door_open in (False, True):
        p = problem(door_open)
        batch = skeletons(p, 16)
        out.append(TrainingProblem(ProblemInputs(p), tuple(batch), tuple(_rule(door_open, s) for s in batch)))
    return out


def test_a_tiny_dataset_is_learned_to_near_zero_loss() -> None:
    problems = tiny()
    assert {y for p in problems for y in p.labels} == {0, 1}
    result = train(
        problems,
        SETTINGS,
        TrainSettings(epochs=60, batch=4, learning_rate=1e-3, validation=0.0, patience=60, threads=1),
        None,
        progress=False,
    )
    items = [(p.inputs, s) for p in problems for s in p.skeletons]
    labels = [y for p in problems for y in p.labels]
    probabilities = predict(result.model, items)
    assert result.validation.accuracy == 1.0
    assert result.history[-1]["loss"] < 0.05
    assert all(abs(p - y) < 0.2 for p, y in zip(probabilities, labels, strict=True))


def test_training_is_deterministic_for_a_seed() -> None:
    """On two threads too: the image path and identities are in use, and every accumulating backward."""
    from dataclasses import replace

    from tests.learning.helpers import inputs

    problems = [replace(p, inputs=inputs(p.inputs.problem, size=1280)) for p in tiny()]
    model = replace(SETTINGS, objects="both")
    settings = TrainSettings(epochs=3, validation=0.0, threads=2, batch=8)
    a = train(problems, model, settings, None, progress=False).model.state_dict()
    b = train(problems, model, settings, None, progress=False).model.state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)
    c = train(problems, model, replace(settings, seed=1), None, progress=False)
    assert not all(torch.equal(a[k], v) for k, v in c.model.state_dict().items())


def test_split_is_by_problem() -> None:
    problems = tiny() * 10
    training, validation = split_problems(problems, 0.1, 0)
    assert len(validation) == 2 and len(training) == 18
    assert split_problems(problems, 0.1, 0) == (training, validation)
    assert split_problems(problems, 0.0, 0)[1] == []


def test_certain_metrics_leave_out_the_zeros_refinement_gave_up_on() -> None:
    from dataclasses import replace

    problems = [
        replace(
            p,
            certainties=tuple(
                "budget" if y == 0 and i % 2 else ("bound" if y else "refuted") for i, y in enumerate(p.labels)
            ),
        )
        for p in tiny()
    ]
    result = train(problems, SETTINGS, TrainSettings(epochs=1, validation=0.5, threads=1), None, progress=False)
    held = problems[1] if result.validation.count == len(problems[1].labels) else problems[0]
    doubtful = sum(c == "budget" for c in held.certainties)
    assert doubtful and result.validation_certain is not None
    assert result.validation_certain.count == result.validation.count - doubtful
    # the same labels at the prior-corrected threshold: the scores are the kept model's
    assert result.validation_prior is not None and result.validation_certain_prior is not None
    assert result.validation_prior.count == result.validation.count
    assert result.validation_certain_prior.count == result.validation_certain.count
    assert abs(result.validation_prior.auroc - result.validation.auroc) < 1e-6  # the history rounds to 6 places
    scores = predict(result.model, [(held.inputs, s) for s in held.skeletons])
    at = prior_threshold(result.pos_weight)
    assert result.validation_prior.accuracy == np.mean((scores >= at) == np.array(held.labels, bool))


def test_prior_threshold_is_where_the_weighted_loss_minimiser_says_one_half() -> None:
    """With pos_weight w, the score minimising the weighted BCE of a skeleton feasible with probability 1/2
    is w / (1 + w) (found here by brute force over a grid, not by the formula)."""
    grid = np.linspace(1e-4, 1 - 1e-4, 200001)
    for w in (1.0, 2.4, 4.133):
        loss = -(w * 0.5 * np.log(grid) + 0.5 * np.log(1 - grid))
        assert abs(grid[np.argmin(loss)] - prior_threshold(w)) < 1e-4


def test_doubtful_zeros_are_left_out_of_training_unless_asked_for() -> None:
    p = problem()
    found = skeletons(p)[:4]
    labelled = TrainingProblem(inputs(p), tuple(found), (1, 0, 0, 0), ("bound", "refuted", "budget", "uncertain"))
    assert [y for _, _, y, _ in _examples([labelled], doubtful=True)] == [1, 0, 0, 0]
    kept = _examples([labelled], doubtful=False)
    assert [s for _, s, _, _ in kept] == found[:2]
    # Since the cost head a budget failure is a failure to the planner too: trained on by default.
    assert TrainSettings().train_on_doubtful


def test_the_cost_head_learns_which_skeletons_are_expensive_to_refine() -> None:
    """Costs that depend on the skeleton (no sample for those without a pull, 40 with one): the trained
    head ranks them so, and the feasibility head still learns its labels. Without costs the head has no
    target and training still runs."""
    problems = [
        TrainingProblem(p.inputs, p.skeletons, p.labels, costs=tuple(40.0 if y else 0.0 for y in p.labels))
        for p in tiny()
    ]
    settings = TrainSettings(epochs=60, batch=4, learning_rate=1e-3, validation=0.0, patience=60, threads=1)
    result = train(problems, SETTINGS, settings, None, progress=False)
    items = [(p.inputs, s) for p in problems for s in p.skeletons]
    labels = np.array([y for p in problems for y in p.labels])
    probabilities, costs = predict_estimates(result.model, items)
    assert costs is not None and result.history[-1]["cost_error"] < 0.5
    assert np.all((probabilities > 0.5) == (labels == 1))
    assert costs[labels == 1].min() > 5 * costs[labels == 0].max()
    assert np.allclose(costs[labels == 1], 41.0, rtol=0.5) and result.validation.accuracy == 1.0
    unknown = train(tiny(), SETTINGS, replace(settings, epochs=2), None, progress=False)
    assert unknown.history[-1]["cost_error"] is None and len(unknown.history) == 2
    without = train(problems, replace(SETTINGS, cost_head=False), replace(settings, epochs=2), None, progress=False)
    assert predict_estimates(without.model, items)[1] is None and "cost_error" not in without.history[-1]
