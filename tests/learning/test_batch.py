import random

import numpy as np
import torch

from pigi_sapien.learning.batch import PAD_PART, encode_batch
from pigi_sapien.learning.settings import ModelSettings
from pigi_sapien.learning.tokens import tokenize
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
