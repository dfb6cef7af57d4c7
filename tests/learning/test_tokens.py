import random

import pytest

from pigi_sapien.learning.settings import ModelSettings
from pigi_sapien.learning.tokens import GOAL, INIT, PLAN, tokenize, value_kind
from tests.learning.helpers import problem, skeletons


def test_order_is_plan_goal_init_with_action_indices() -> None:
    p = problem()
    skeleton = skeletons(p)[-1]
    tokens = tokenize(p, skeleton, ModelSettings(max_tokens=64))
    parts = [t.part for t in tokens]
    n = len(skeleton)
    assert parts[:n] == [PLAN] * n and parts[n] == GOAL and set(parts[n + 1 :]) == {INIT}
    assert [t.index for t in tokens[:n]] == list(range(n))
    assert [t.word for t in tokens[:n]] == [a.name for a in skeleton.actions]
    assert tokens[n].word == "In" and tokens[n].objects == ("cheese1", "fridge1:space1")


def test_dropped_predicates_and_values_split_from_objects() -> None:
    p = problem()
    init = [t for t in tokenize(p, skeletons(p)[0], ModelSettings(max_tokens=64)) if t.part == INIT]
    words = {t.word for t in init}
    assert not words & set(ModelSettings().dropped_predicates)
    at_pose = next(t for t in init if t.word == "AtPose" and t.objects == ("tomato1",))
    assert at_pose.values == ("p0",)
    assert len(init) == sum(lit.predicate not in ModelSettings().dropped_predicates for lit in p.init)


def test_truncation_keeps_plan_and_goal_and_cuts_init() -> None:
    p = problem()
    long = max(skeletons(p), key=len)
    for limit in (4, 10, 16):
        tokens = tokenize(p, long, ModelSettings(max_tokens=limit))
        kept_init = [t for t in tokens if t.part == INIT]
        assert len([t for t in tokens if t.part == PLAN]) == len(long)
        assert len([t for t in tokens if t.part == GOAL]) == 1
        assert len(kept_init) == max(limit - len(long) - 1, 0)


def test_shuffle_is_random_in_training_and_fixed_when_scoring() -> None:
    p = problem()
    s = skeletons(p)[0]
    settings = ModelSettings(max_tokens=10)
    fixed = tokenize(p, s, settings)
    assert all(tokenize(p, s, settings) == fixed for _ in range(3))
    drawn = {tokenize(p, s, settings, random.Random(seed)) for seed in range(20)}
    assert len(drawn) > 5  # different subsets and orders of the initial literals
    full = set(tokenize(p, s, ModelSettings(max_tokens=64)))
    assert all(set(t) <= full for t in drawn)


@pytest.mark.parametrize(
    ("switch", "gone"),
    [({"values": "none"}, "pagqt"), ({"values": "no_poses"}, "p"), ({"values": "no_angles"}, "a")],
)
def test_value_switches_remove_those_values_and_nothing_else(switch: dict[str, str], gone: str) -> None:
    p = problem()
    s = max(skeletons(p), key=len)
    full = tokenize(p, s, ModelSettings(max_tokens=64))
    ablated = tokenize(p, s, ModelSettings(max_tokens=64, **switch))  # type: ignore[arg-type]
    assert len(full) == len(ablated)
    for a, b in zip(full, ablated, strict=True):
        assert (a.part, a.index, a.word, a.objects) == (b.part, b.index, b.word, b.objects)
        assert b.values == tuple(v for v in a.values if value_kind(v) not in gone)
    assert any(value_kind(v) in gone for t in full for v in t.values)


def test_without_init_only_plan_and_goal_remain() -> None:
    p = problem()
    s = skeletons(p)[0]
    full = tokenize(p, s, ModelSettings(max_tokens=64))
    ablated = tokenize(p, s, ModelSettings(max_tokens=64, init=False))
    assert ablated == tuple(t for t in full if t.part != INIT)


def test_parent_predicates_are_left_out_only_while_parent_embeddings_carry_them() -> None:
    p = problem()
    s = skeletons(p)[0]

    def words(**switch: object) -> set[str]:
        return {t.word for t in tokenize(p, s, ModelSettings(max_tokens=64, **switch)) if t.part == INIT}  # type: ignore[arg-type]

    assert {"IsJoint", "IsSpaceOf"} & {lit.predicate for lit in p.init} == {"IsJoint", "IsSpaceOf"}
    assert not words() & {"IsJoint", "IsSpaceOf"}
    assert {"IsJoint", "IsSpaceOf"} <= words(parents=False)
    assert {"IsJoint", "IsSpaceOf"} <= words(objects="image")  # no identities, so no parent embedding
