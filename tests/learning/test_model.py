import dataclasses

import numpy as np
import torch

from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Action, Skeleton
from pigi_sapien.learning.batch import ProblemInputs, encode_batch
from pigi_sapien.learning.model import PIGINet, attention_block
from pigi_sapien.learning.settings import ModelSettings
from pigi_sapien.learning.tokens import GOAL, INIT, PLAN
from tests.learning.helpers import inputs, problem, skeletons


def model(**changes: object) -> PIGINet:
    torch.manual_seed(0)
    net = PIGINet(ModelSettings(text="onehot", dropout=0.0, **changes), 16, None)  # type: ignore[arg-type]
    return net.eval()


def score(net: PIGINet, source: ProblemInputs, skeleton: Skeleton) -> float:
    return float(net.probabilities(encode_batch([(source, skeleton)], net.settings, 16))[0])


def test_mask_blocks_only_later_actions() -> None:
    part = torch.tensor([[PLAN, PLAN, PLAN, GOAL, INIT, INIT]])
    position = torch.tensor([[0, 1, 2, 0, 0, 0]])
    blocked = attention_block(part, position)[0]
    for i in range(6):
        for j in range(6):
            assert bool(blocked[i, j]) == (i < 3 and j < 3 and j > i)


def _with_later_action_changed(skeleton: Skeleton) -> Skeleton:
    last = skeleton.actions[-1]
    other = "fridge1:space1" if last.objects[-1] != "fridge1:space1" else "table1"
    return Skeleton((*skeleton.actions[:-1], Action(last.name, (last.objects[0], other), last.values)))


def _plan_and_a_later_change() -> tuple[ProblemInputs, Skeleton, Skeleton]:
    p = problem()
    s = next(s for s in skeletons(p) if len(s) >= 4 and s.actions[-1].name == "place")
    return inputs(p), s, _with_later_action_changed(s)


def test_first_position_sees_later_actions_only_through_goal_and_init() -> None:
    source, s, changed = _plan_and_a_later_change()
    one = model(layers=1, readout="first")
    assert score(one, source, s) == score(one, source, changed)  # one layer: action 0 attends to no later action
    two = model(layers=2, readout="first")
    assert score(two, source, s) != score(two, source, changed)  # two: goal/init tokens carry it forward


def test_padding_does_not_change_a_score() -> None:
    p = problem()
    source = inputs(p)
    net = model()
    batch = skeletons(p)
    together = net.probabilities(encode_batch([(source, s) for s in batch], net.settings, 16)).numpy()
    alone = [score(net, source, s) for s in batch]
    assert np.allclose(together, alone, atol=1e-5)


def _changed_numbers(p: Problem) -> Problem:
    values = tuple((s, tuple(x + 0.5 for x in v)) for s, v in p.values)
    return dataclasses.replace(p, values=values)


def test_value_switch_none_ignores_numbers_and_all_reads_them() -> None:
    p = problem()
    s = skeletons(p)[3]
    moved = _changed_numbers(p)
    blind = model(values="none")
    assert score(blind, inputs(p), s) == score(blind, inputs(moved), s)
    seeing = model(values="all")
    assert score(seeing, inputs(p), s) != score(seeing, inputs(moved), s)


def test_object_switch_name_ignores_images_and_image_reads_them() -> None:
    p = problem()
    s = skeletons(p)[3]
    names_only = model(objects="name")
    assert score(names_only, inputs(p, seed=0), s) == score(names_only, inputs(p, seed=1), s)
    images = model(objects="image")
    assert score(images, inputs(p, seed=0), s) != score(images, inputs(p, seed=1), s)
    # an image-only model does not read the identities; a names-only one does
    for net, reads in ((images, False), (names_only, True)):
        batch = encode_batch([(inputs(p), s)], net.settings, 16)
        before = net.probabilities(batch)
        batch.identities = batch.identities.flip(0)
        assert torch.equal(before, net.probabilities(batch)) != reads


def test_text_switch_selects_the_word_features() -> None:
    onehot = model()
    assert torch.equal(onehot.text_features, torch.eye(onehot.text_features.shape[0]))
    features = torch.randn(onehot.text_features.shape[0], 8)
    pretrained = PIGINet(ModelSettings(text="pretrained"), 16, features)
    assert torch.equal(pretrained.text_features, features)


def test_last_action_readout_sees_the_whole_plan_in_one_layer() -> None:
    source, s, changed = _plan_and_a_later_change()
    one = model(layers=1, readout="last_action")
    assert score(one, source, s) != score(one, source, changed)
    shorter = Skeleton(s.actions[:-2])  # and it reads each sequence's own last action, whatever the padding
    batch = encode_batch([(source, s), (source, shorter)], one.settings, 16)
    alone = encode_batch([(source, shorter)], one.settings, 16)
    assert torch.allclose(one.probabilities(batch)[1], one.probabilities(alone)[0], atol=1e-6)


def test_place_and_parent_switches_change_only_their_part() -> None:
    p = problem()
    s = skeletons(p)[3]
    here = {o.name: (0.1, 0.1, 0.2, 0.2) for o in p.objects}
    there = {o.name: (0.6, 0.5, 0.9, 0.8) for o in p.objects}
    features = inputs(p).features
    for places in (True, False):
        net = model(objects="image", places=places)
        moved = score(net, ProblemInputs(p, features, here), s) != score(net, ProblemInputs(p, features, there), s)
        assert moved == places
    for parents in (True, False):
        net = model(objects="name", parents=parents)
        batch = encode_batch([(inputs(p), s)], net.settings, 16)
        before = net.probabilities(batch)
        batch.parents = torch.full_like(batch.parents, net.settings.identities)
        assert bool(torch.equal(before, net.probabilities(batch))) != parents


def test_scoring_runs_the_last_layer_for_the_read_position_only_with_the_same_numbers() -> None:
    p = problem()
    source = inputs(p)
    for readout in ("last_action", "first"):
        for layers in (1, 3):
            net = model(layers=layers, readout=readout)
            batch = encode_batch([(source, s) for s in skeletons(p)], net.settings, 16)
            with torch.no_grad():
                scored = net.eval()(batch)  # the read-position-only last layer
                whole = net.train()(batch)  # every position through every layer (dropout is 0 here)
            assert torch.allclose(scored, whole, atol=1e-5), (readout, layers)
