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
from pigi_sapien.learning.tokens import Token, context_tokens, init_room, plan_token, value_kind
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
    the stable order of initial tokens, view 0, identities in object order.

    Scoring a problem's skeletons, every sequence shares the problem's goal and initial tokens: those are
    built and resolved to element rows once per problem (most of the encoding time of a batch of 100)."""
    # The initial tokens' shuffles first, item by item, then the problems' identities and crop views as
    # tokens first mention them: the order of the training draws.
    contexts: dict[int, tuple[tuple[Token, ...], tuple[Token, ...]]] = {}
    item_contexts = []
    for inputs, _ in items:
        if rng is not None:
            item_contexts.append(context_tokens(inputs.problem, settings, rng))
            continue
        if id(inputs) not in contexts:
            contexts[id(inputs)] = context_tokens(inputs.problem, settings)
        item_contexts.append(contexts[id(inputs)])
    table = _ElementTable(settings, feature_size, rng)
    # Rows of tokens that recur: an action at a plan index (skeletons of a problem share prefixes and
    # actions) and, when scoring, a problem's goal and initial tokens (the same objects in every item).
    resolved: dict[tuple[int, int, object], _Row] = {}
    sequences: list[list[_Row]] = []
    for (inputs, skeleton), (goal, init) in zip(items, item_contexts, strict=True):
        table.add_problem(inputs)
        rows = []
        for i, action in enumerate(skeleton.actions):
            key: tuple[int, int, object] = (id(inputs), i, action)
            if key not in resolved:
                resolved[key] = _row(table, inputs, plan_token(i, action, settings))
            rows.append(resolved[key])
        for token in (*goal, *init[: init_room(len(rows), len(goal), settings)]):
            if rng is not None:
                rows.append(_row(table, inputs, token))
                continue
            key = (id(inputs), -1, id(token))  # kept alive by `contexts`, so the id is the token's
            if key not in resolved:
                resolved[key] = _row(table, inputs, token)
            rows.append(resolved[key])
        sequences.append(rows)
    length = max(len(s) for s in sequences)
    most = max(len(r[3]) for s in sequences for r in s) or 1
    words = np.zeros((len(items), length), np.int64)
    part = np.full((len(items), length), PAD_PART, np.int64)
    position = np.zeros((len(items), length), np.int64)
    elements = np.full((len(items), length, most), _UNSET, np.int64)
    counts = np.zeros((len(items), length), np.float32)
    flat = [r for s in sequences for r in s]
    b_index = np.repeat(np.arange(len(items)), [len(s) for s in sequences])
    t_index = np.concatenate([np.arange(len(s)) for s in sequences])
    words[b_index, t_index] = [r[0] for r in flat]
    part[b_index, t_index] = [r[1] for r in flat]
    position[b_index, t_index] = [r[2] for r in flat]
    counts[b_index, t_index] = [len(r[3]) for r in flat]
    elements[b_index, t_index] = [r[3] + (_UNSET,) * (most - len(r[3])) for r in flat]
    # Object rows come first in the element table, then value rows (stored as -1 - row), then the zero row.
    n_objects, n_values = len(table.image_rows), len(table.vectors)
    elements = np.where(
        elements == _UNSET, n_objects + n_values, np.where(elements < 0, n_objects - 1 - elements, elements)
    )
    return Batch(
        image_features=torch.from_numpy(
            np.stack(table.image_rows) if table.image_rows else np.zeros((0, feature_size), np.float32)
        ),
        identities=torch.tensor(table.identity_rows, dtype=torch.long),
        parents=torch.tensor(table.parent_rows, dtype=torch.long),
        windows=torch.tensor(table.window_rows, dtype=torch.float32).reshape(-1, 4),
        value_vectors=torch.from_numpy(
            np.stack(table.vectors) if table.vectors else np.zeros((0, VECTOR_SIZE), np.float32)
        ),
        value_free=torch.tensor(table.free, dtype=torch.long),
        words=torch.from_numpy(words),
        elements=torch.from_numpy(elements),
        counts=torch.from_numpy(counts),
        part=torch.from_numpy(part),
        position=torch.from_numpy(position),
        labels=None if labels is None else torch.tensor(list(labels), dtype=torch.float32),
    )


_UNSET = np.iinfo(np.int64).min  # an element slot no token fills: padding
_Row = tuple[int, int, int, tuple[int, ...]]  # a token's word index, part, position and element rows


def _row(table: "_ElementTable", inputs: ProblemInputs, token: Token) -> _Row:
    return word_index(token.word), token.part, token.index, table.rows(inputs, token)


class _ElementTable:
    """The rows of one batch's element table, added as tokens first mention them: each object of each
    problem (its crop features, identity, parent identity, window) and each known value or free kind."""

    def __init__(self, settings: ModelSettings, feature_size: int, rng: random.Random | None) -> None:
        self.settings, self.feature_size, self.rng = settings, feature_size, rng
        self.image_rows: list[np.ndarray] = []
        self.identity_rows: list[int] = []
        self.parent_rows: list[int] = []
        self.window_rows: list[tuple[float, float, float, float]] = []
        self.vectors: list[np.ndarray] = []
        self.free: list[int] = []
        self._objects: dict[tuple[int, str], int] = {}
        self._values: dict[tuple[int, str], int] = {}
        self._identities: dict[int, dict[str, int]] = {}

    def add_problem(self, inputs: ProblemInputs) -> None:
        """Draw the problem's identities (before any of its crop views: the training draws' order)."""
        if id(inputs) not in self._identities:
            self._identities[id(inputs)] = _identities(inputs.problem, self.settings, self.rng)

    def rows(self, inputs: ProblemInputs, token: Token) -> tuple[int, ...]:
        """The token's elements: object rows as they are, value row r as -1 - r (objects come first)."""
        return (*(self._object(inputs, n) for n in token.objects), *(-1 - self._value(inputs, v) for v in token.values))

    def _object(self, inputs: ProblemInputs, name: str) -> int:
        key = (id(inputs), name)
        if key not in self._objects:
            identity = self._identities[id(inputs)]
            self._objects[key] = len(self.image_rows)
            self.image_rows.append(_features(inputs, name, self.feature_size, self.rng))
            self.identity_rows.append(identity[name])
            parent = inputs.problem.object(name).parent
            self.parent_rows.append(identity[parent] if parent is not None else self.settings.identities)
            self.window_rows.append(inputs.windows[name] if inputs.windows is not None else (0.0, 0.0, 0.0, 0.0))
        return self._objects[key]

    def _value(self, inputs: ProblemInputs, symbol: str) -> int:
        key = (-1, value_kind(symbol)) if is_free(symbol) else (id(inputs), symbol)
        if key not in self._values:
            self._values[key] = len(self.vectors)
            if is_free(symbol):
                self.vectors.append(np.zeros(VECTOR_SIZE, np.float32))
                self.free.append(free_index(value_kind(symbol)))
            else:
                self.vectors.append(value_vector(symbol[0], inputs.problem.value(symbol)))
                self.free.append(-1)
        return self._values[key]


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
