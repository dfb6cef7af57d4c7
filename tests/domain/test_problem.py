from pathlib import Path

import pytest

from pigi_sapien.assets.catalog import entry_geometry, find_entry, resolve_root
from pigi_sapien.config.task import load_task
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.domain.kitchen import check_goal
from pigi_sapien.domain.problem import DomainError, Problem
from pigi_sapien.world.sampler import layout_spec
from tests.domain.builders import L, one_door_problem


def test_json_round_trip() -> None:
    p = one_door_problem()
    assert Problem.from_json(p.to_json()) == p


def test_goal_naming_a_missing_object_is_a_clear_error() -> None:
    with pytest.raises(DomainError, match="unknown object 'banana9'"):
        one_door_problem((L("Holding", "banana9"),))


def test_goal_of_the_wrong_kind_is_a_clear_error() -> None:
    with pytest.raises(DomainError, match="not a space"):
        check_goal(one_door_problem((L("In", "tomato1", "table1"),)))
    with pytest.raises(DomainError, match="only Holding, In, On"):
        check_goal(one_door_problem((L("Closed", "fridge1:door1"),)))


def test_extraction_from_a_scene_spec(task_path: Path) -> None:
    spec = layout_spec(load_task(task_path), 1)
    problem = problem_from_spec(spec)
    names = {o.name for o in problem.objects}
    assert spec.goal.object in names
    foods = [o for o in spec.objects if o.kind == "food"]
    for index, food in enumerate(foods):
        symbol = f"p{index}"
        assert L("AtPose", food.name, symbol) in problem.init
        assert problem.value(symbol)[:3] == pytest.approx(food.pose.p)
        assert L("Supported", food.name, symbol, food.support or "") in problem.init
    for fridge in (o for o in spec.objects if o.kind == "fridge"):
        for door, angle in fridge.doors:
            name = f"{fridge.name}:{door}"
            assert L("IsJoint", name, fridge.name) in problem.init
            (symbol,) = [a[1] for a in problem.holds("AtPosition") if a[0] == name]
            assert problem.value(symbol)[0] == pytest.approx(angle)
            closed = L("Closed", name) in problem.init
            assert closed == (abs(angle - problem.value(symbol)[3]) < 1e-6)
    assert problem.value("q0")[:3] == pytest.approx(spec.robot.base)
    assert Problem.from_json(problem.to_json()) == problem
    # Door blocking is not symbolic: nothing relates doors to foods.
    door_names = {o.name for o in problem.objects if o.kind == "door"}
    food_names = {o.name for o in problem.objects if o.kind == "food"}
    for lit in problem.init:
        assert not (set(lit.args) & door_names and set(lit.args) & food_names)


@pytest.mark.parametrize("task", ["two_fridge_in", "two_fridge_in_real"])
def test_a_door_has_a_handle_exactly_where_the_model_has_one(task: str, request: pytest.FixtureRequest) -> None:
    """`HasHandle` comes from the handle found when the model was prepared (`assets/handles.py`): the generated
    fridges' doors all have one; among the shared real fridges MiniFridge/11709's have none."""
    if task.endswith("_real"):
        request.getfixturevalue("shared_partnet")  # skips without ../shared/partnet_mobility
    seen: dict[str, bool] = {}
    for seed in range(12):
        spec = layout_spec(load_task(Path(f"tasks/{task}.yaml")), seed)
        problem = problem_from_spec(spec)
        handled = {d for (d,) in problem.holds("HasHandle")}
        for obj in spec.objects:
            if obj.kind != "fridge":
                continue
            for door in entry_geometry(find_entry(resolve_root(obj.model.root), obj.model.key)).doors:
                has = f"{obj.name}:{door.name}" in handled
                assert has == bool(door.handle_part), f"{obj.model.key} {door.name}"
                seen[obj.model.key] = seen.get(obj.model.key, False) or has
    if task == "two_fridge_in":
        assert all(seen.values())
    else:
        assert seen.get("MiniFridge/11709") is False and seen.get("MiniFridge/10797") is True
