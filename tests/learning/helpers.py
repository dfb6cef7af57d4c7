"""Hand-built problems and skeletons for the learning tests (no simulator, no pretrained encoders)."""

import numpy as np

from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton
from pigi_sapien.learning.batch import ProblemInputs
from pigi_sapien.planning.forbid_search import ForbidSearch
from tests.domain.builders import L, one_door_problem


def problem(door_open: bool = False) -> Problem:
    return one_door_problem(goal=(L("In", "cheese1", "fridge1:space1"),), door_open=door_open, cheese=True)


def skeletons(p: Problem, k: int = 12) -> list[Skeleton]:
    return ForbidSearch(p, max_length=12).next_batch(k)


def inputs(p: Problem, size: int = 16, seed: int = 0) -> ProblemInputs:
    """Random 'crop features' (2 views) per object, so image paths are exercised without an encoder."""
    rng = np.random.default_rng(seed)
    return ProblemInputs(p, {o.name: rng.normal(size=(2, size)).astype(np.float32) for o in p.objects})
