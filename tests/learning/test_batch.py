import random

import numpy as np
import torch

from pigi_sapien.domain.terms import is_free
from pigi_sapien.learning.batch import PAD_PART, ProblemInputs, encode_batch
from pigi_sapien.learning.phrases import word_index
from pigi_sapien.learning.settings import ModelSettings
from pigi_sapien.learning.tokens import tokenize, value_kind
from pigi_sapien.learning.values import free_index, value_vector
from tests.learning.helpers import inputs, problem, skeletons


def test_one_problem_encodes_its_objects_once() -> None:
    p = problem()
    source = inputs(p)
    items = [(source, s) for s in skeletons(p)]
    batch = encode_batch(items, ModelSettings(max_tokens=64), 16)
    mentioned = {o for s in skeletons(p) for t in tokenize(p, s, ModelSettings(max_tokens=64)) for o in t.objects}
    assert batch.image_features.shape == (len(mentioned), 16)
    assert batch.size == len(items)
    # elements index cat(objects, values, zero row); padding points at the zero row
    pad = batch.image_features.shape[0] + batch.value_vectors.shape[0]
    assert int(batch.elements.max()) == pad
    assert torch.all(batch.elements[batch.part == PAD_PART] == pad)
    counted = (batch.elements != pad).sum(dim=2).float()
    assert torch.equal(counted, batch.counts)


def test_scoring_uses_view_zero_and_object_order() -> None:
    p = problem()
    source = inputs(p)
    batch = encode_batch([(source, skeletons(p)[0])], ModelSettings(), 16)
    assert source.features is not None
    first = np.stack([source.features[o][0] for o in source.features])
    for row in batch.image_features.numpy():
        assert any(np.allclose(row, f) for f in first)
    names = [o.name for o in p.objects]
    assert set(batch.identities.tolist()) <= set(range(len(names)))
    drawn = encode_batch([(source, skeletons(p)[0])], ModelSettings(), 16, random.Random(1))
    assert not torch.equal(drawn.identities, batch.identities)


def test_parts_carry_their_parents_identity_and_crops_their_place() -> None:
    p = problem()
    windows = {o.name: (0.1, 0.2, 0.3, 0.4) for o in p.objects}
    source = ProblemInputs(p, inputs(p).features, windows)
    settings = ModelSettings(max_tokens=64)
    batch = encode_batch([(source, s) for s in skeletons(p)], settings, 16)
    rows = {}
    for s in skeletons(p):
        for t in tokenize(p, s, settings):
            rows.update(dict.fromkeys(t.objects))
    identity = dict(zip([o.name for o in p.objects], range(len(p.objects)), strict=False))
    assert set(batch.identities.tolist()) == {identity[n] for n in rows}
    for row, parent in zip(batch.identities.tolist(), batch.parents.tolist(), strict=True):
        name = p.objects[row].name
        expected = identity[p.object(name).parent] if p.object(name).parent else settings.identities  # type: ignore[index]
        assert parent == expected
    assert torch.allclose(batch.windows, torch.tensor([0.1, 0.2, 0.3, 0.4]).expand_as(batch.windows))


def test_each_item_reads_the_tokens_tokenize_gives_it() -> None:
    """Shared goal, initial and action tokens are resolved once per problem: two problems in one batch
    still each read their own tokens, their own objects and values, in tokenize's order."""
    settings = ModelSettings(max_tokens=20)
    shut, open_ = problem(), problem(door_open=True)
    sources = {id(p): inputs(p, seed=i) for i, p in enumerate((shut, open_))}
    items = [(sources[id(p)], s) for p in (shut, open_) for s in skeletons(p, 6)]
    batch = encode_batch(items, settings, 16)
    n_objects = batch.image_features.shape[0]
    for b, (source, skeleton) in enumerate(items):
        tokens = tokenize(source.problem, skeleton, settings)
        assert int((batch.part[b] != PAD_PART).sum()) == len(tokens)
        for t, token in enumerate(tokens):
            assert batch.words[b, t] == word_index(token.word) and batch.part[b, t] == token.part
            assert batch.position[b, t] == token.index and batch.counts[b, t] == len(token.objects) + len(token.values)
            rows = batch.elements[b, t, : len(token.objects) + len(token.values)].tolist()
            for name, row in zip(token.objects, rows, strict=False):
                assert source.features is not None
                assert np.array_equal(batch.image_features[row].numpy(), source.features[name][0])
            for symbol, row in zip(token.values, rows[len(token.objects) :], strict=True):
                vector = batch.value_vectors[row - n_objects].numpy()
                if is_free(symbol):
                    assert batch.value_free[row - n_objects] == free_index(value_kind(symbol))
                else:
                    assert np.array_equal(vector, value_vector(symbol[0], source.problem.value(symbol)))
