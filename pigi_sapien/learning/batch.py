"""From (problem, skeleton) pairs to the tensors PIGINet reads.

A batch holds one table of element rows (each distinct object of each problem in the batch, each
distinct known value, one row per kind of free parameter) and, per token, the indices of its elements
in that table, so that 100 skeletons of one problem encode the problem's 17 crops once, not 100 times.
Padding indices point at an all-zero row.
"""

import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import torch

from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton, is_free
from pigi_sapien.learning.phrases import word_index
from pigi_sapien.learning.settings import ModelSettings
from pigi_sapien.learning.tokens import Token, tokenize, value_kind
from pigi_sapien.learning.values import VECTOR_SIZE, free_index, value_vector

PAD_PART = 3  # `part` of padding positions (plan, goal, init are 0, 1, 2)


@dataclass(frozen=True)
class ProblemInputs:
    """A problem and its objects' crop features: object name -> (views, feature size) array, view 0 the
    unaugmented crop, and where each crop sits in the scene picture (u0, v0, u1, v1, each 0..1). Both may
    be None for models that do not look at images."""

    problem: Problem
    features: dict[str, np.ndarray] | None = None
    windows: Mapping[str, tuple[float, float, float, float]] | None = None


@dataclass
class Batch:
    image_features: torch.Tensor  # (objects, F) float
    identities: torch.Tensor  # (objects,) long: identity-table rows
    parents: torch.Tensor  # (objects,) long: the identity row of the object's parent (a door's fridge), or
    # `identities` (one past the table) for objects without a parent
    windows: torch.Tensor  # (objects, 4) float: the crop's place in the picture
    value_vectors: torch.Tensor  # (values, VECTOR_SIZE) float; zero rows for free kinds
    value_free: torch.Tensor  # (values,) long: free kind index, -1 for known values
    words: torch.Tensor  # (B, T) long: vocabulary index of each token's word
    elements: torch.Tensor  # (B, T, M) long: rows of cat(objects, values, zero row)
    counts: torch.Tensor  # (B, T) float: elements per token
    part: torch.Tensor  # (B, T) long
    position: torch.Tensor  # (B, T) long: action index of plan tokens
    labels: torch.Tensor | None = None  # (B,) float

    @property
    def size(self) -> int:
        return int(self.words.shape[0])


def encode_batch(
    items: Sequence[tuple[ProblemInputs, Skeleton]],
    settings: ModelSettings,
    feature_size: int,
    rng: random.Random | None = None,
    labels: Sequence[int] | None = None,
) -> Batch:
    """Tensors for `items`. With `rng` (training) the initial tokens are shuffled, a random crop view is
    drawn per object and identities are assigned at random; without it (scoring) everything is fixed:
    the stable order of initial tokens, view 0, identities in object order."""
    object_rows: dict[tuple[int, str], int] = {}
    image_rows: list[np.ndarray] = []
    identity_rows: list[int] = []
    parent_rows: list[int] = []
    window_rows: list[tuple[float, float, float, float]] = []
    value_rows: dict[tuple[int, str], int] = {}
    vectors: list[np.ndarray] = []
    free: list[int] = []
    identity_of: dict[int, dict[str, int]] = {}
    sequences: list[tuple[Token, ...]] = []
    for inputs, skeleton in items:
        sequences.append(tokenize(inputs.problem, skeleton, settings, rng))
    length = max(len(s) for s in sequences)
    most = max(max(len(t.objects) + len(t.values) for t in s) for s in sequences) or 1
    words = np.zeros((len(items), length), np.int64)
    part = np.full((len(items), length), PAD_PART, np.int64)
    position = np.zeros((len(items), length), np.int64)
    raw_elements: list[list[list[tuple[str, int, str]]]] = []
    for b, ((inputs, _), sequence) in enumerate(zip(items, sequences, strict=True)):
        key = id(inputs)
        if key not in identity_of:
            identity_of[key] = _identities(inputs.problem, settings, rng)
        rows: list[list[tuple[str, int, str]]] = []
        for t, token in enumerate(sequence):
            words[b, t] = word_index(token.word)
            part[b, t] = token.part
            position[b, t] = token.index
            row: list[tuple[str, int, str]] = []
            for name in token.objects:
                if (key, name) not in object_rows:
                    object_rows[(key, name)] = len(image_rows)
                    image_rows.append(_features(inputs, name, feature_size, rng))
                    identity_rows.append(identity_of[key][name])
                    parent = inputs.problem.object(name).parent
                    parent_rows.append(identity_of[key][parent] if parent is not None else settings.identities)
                    window_rows.append(inputs.windows[name] if inputs.windows is not None else (0.0, 0.0, 0.0, 0.0))
                row.append(("o", object_rows[(key, name)], name))
            for symbol in token.values:
                vkey = (-1, value_kind(symbol)) if is_free(symbol) else (key, symbol)
                if vkey not in value_rows:
                    value_rows[vkey] = len(vectors)
                    if is_free(symbol):
                        vectors.append(np.zeros(VECTOR_SIZE, np.float32))
                        free.append(free_index(value_kind(symbol)))
                    else:
                        vectors.append(value_vector(symbol[0], inputs.problem.value(symbol)))
                        free.append(-1)
                row.append(("v", value_rows[vkey], symbol))
            rows.append(row)
        raw_elements.append(rows)
    n_objects, n_values = len(image_rows), len(vectors)
    pad = n_objects + n_values
    elements = np.full((len(items), length, most), pad, np.int64)
    counts = np.zeros((len(items), length), np.float32)
    for b, rows in enumerate(raw_elements):
        for t, row in enumerate(rows):
            for m, (kind, index, _) in enumerate(row):
                elements[b, t, m] = index if kind == "o" else n_objects + index
            counts[b, t] = len(row)
    return Batch(
        image_features=torch.from_numpy(
            np.stack(image_rows) if image_rows else np.zeros((0, feature_size), np.float32)
        ),
        identities=torch.tensor(identity_rows, dtype=torch.long),
        parents=torch.tensor(parent_rows, dtype=torch.long),
        windows=torch.tensor(window_rows, dtype=torch.float32).reshape(-1, 4),
        value_vectors=torch.from_numpy(np.stack(vectors) if vectors else np.zeros((0, VECTOR_SIZE), np.float32)),
        value_free=torch.tensor(free, dtype=torch.long),
        words=torch.from_numpy(words),
        elements=torch.from_numpy(elements),
        counts=torch.from_numpy(counts),
        part=torch.from_numpy(part),
        position=torch.from_numpy(position),
        labels=None if labels is None else torch.tensor(list(labels), dtype=torch.float32),
    )


def _identities(problem: Problem, settings: ModelSettings, rng: random.Random | None) -> dict[str, int]:
    """Identity rows per object: a random draw in training (so no identity means a particular object),
    object order when scoring."""
    names = [o.name for o in problem.objects]
    if len(names) > settings.identities:
        raise ValueError(f"{problem.name}: {len(names)} objects, more than model.identities = {settings.identities}")
    slots = list(range(settings.identities))
    if rng is not None:
        rng.shuffle(slots)
    return dict(zip(names, slots, strict=False))


def _features(inputs: ProblemInputs, name: str, size: int, rng: random.Random | None) -> np.ndarray:
    if inputs.features is None:
        return np.zeros(size, np.float32)
    views = inputs.features[name]
    view = rng.randrange(len(views)) if rng is not None else 0
    return np.asarray(views[view], np.float32)
