import math
from pathlib import Path

import pytest

from pigi_sapien.config.task import load_task
from pigi_sapien.errors import AssetError, ConfigError, PigiError, SceneError
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.sampler import layout_spec, object_geometry, sample_spec
from pigi_sapien.world.spec import SceneSpec


def test_same_seed_same_spec_and_json_round_trip(task_path: Path) -> None:
    config = load_task(task_path)
    for seed in range(4):
        spec = layout_spec(config, seed)
        assert layout_spec(config, seed) == spec
        assert SceneSpec.from_json(spec.to_json()) == spec
    assert layout_spec(config, 0) != layout_spec(config, 1)


def test_layout_follows_the_task(task_path: Path) -> None:
    config = load_task(task_path)
    for seed in range(6):
        spec = layout_spec(config, seed)
        names = {o.name for o in spec.objects}
        fridges = [o for o in spec.objects if o.kind == "fridge"]
        assert len(fridges) == len(config.scene.fridge_tables)
        assert all(f.support in names for f in fridges)
        goal = spec.goal
        assert goal.kind == config.goal.kind
        start = spec.object(goal.object).support or ""
        assert start.startswith("fridge") == (config.goal.start == "fridge")
        if goal.kind == "in":
            assert goal.target is not None and goal.target != start
            if config.goal.target == "other_fridge":
                assert goal.target.split(":")[0] != start.split(":")[0]


def test_doors_closed_about_half_the_time() -> None:
    config = load_task(Path("tasks/two_fridge_in.yaml"))
    closed = total = 0
    for seed in range(40):
        spec = layout_spec(config, seed)
        for fridge in (o for o in spec.objects if o.kind == "fridge"):
            for _, value in fridge.doors:
                total += 1
                closed += value == 0.0
    assert 0.3 < closed / total < 0.7


def test_unknown_model_id_is_an_asset_error(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text("task: t\ngoal: {kind: holding}\nassets: {fridges: {models: [Fridge/nope]}}\n")
    with pytest.raises(AssetError, match="unknown model id 'Fridge/nope'"):
        sample_spec(load_task(path), 0)


def test_real_fridges_from_the_dataset(shared_partnet: Path, tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(
        f"task: t\ngoal: {{kind: holding}}\nassets: {{fridges: {{root: '{shared_partnet}', "
        "models: [MiniFridge/10797, MiniFridge/11231]}}\n"
    )
    spec = layout_spec(load_task(path), 3)
    fridge = next(o for o in spec.objects if o.kind == "fridge")
    assert fridge.model.key.startswith("MiniFridge/")


def test_food_that_does_not_fit_is_never_dropped(tmp_path: Path) -> None:
    """Every spec holds exactly the food asked for; an attempt where it does not fit is resampled."""
    config = load_task(Path("tasks/two_fridge_in.yaml"))
    resampled = 0
    for seed in range(30):
        spec = layout_spec(config, seed)
        resampled += spec.attempt > 0
        for fridge in (o for o in spec.objects if o.kind == "fridge"):
            held = [o for o in spec.objects if (o.support or "").startswith(f"{fridge.name}:")]
            lo, hi = config.scene.foods_per_fridge
            assert lo <= len(held) <= hi
    path = tmp_path / "crowded.yaml"
    path.write_text("task: t\ngoal: {kind: holding}\nscene: {foods_per_fridge: [40, 40]}\n")
    with pytest.raises(SceneError, match=r"fits only \d+ of the 40 foods asked"):
        sample_spec(load_task(path), 0)
    with pytest.raises(PigiError, match="no valid scene in 20 attempts"):
        layout_spec(load_task(path), 0)


def test_full_size_fridges_stand_on_the_floor(shared_partnet: Path, tmp_path: Path) -> None:
    """A task says where each fridge stands; a full-size fridge is never put on a table."""
    pool = f"assets: {{fridges: {{root: '{shared_partnet}', models: [Fridge/11846, MiniFridge/10797]}}}}\n"
    path = tmp_path / "t.yaml"
    path.write_text("task: t\ngoal: {kind: holding}\nscene: {tables: 2, fridge_tables: [1], floor_fridges: 1}\n" + pool)
    spec = layout_spec(load_task(path), 0)
    fridges = {o.model.key: o for o in spec.objects if o.kind == "fridge"}
    assert fridges["Fridge/11846"].support is None and fridges["MiniFridge/10797"].support == "table1"
    bottom = fridges["Fridge/11846"].pose.p[2] + object_geometry(fridges["Fridge/11846"]).bounds.lo[2]
    assert abs(bottom) < 0.01  # on the floor
    only_full = tmp_path / "full.yaml"
    only_full.write_text(
        f"task: t\ngoal: {{kind: holding}}\nassets: {{fridges: {{root: '{shared_partnet}', models: [Fridge/11846]}}}}\n"
    )
    with pytest.raises(ConfigError, match="only full-size fridges"):
        layout_spec(load_task(only_full), 0)


@pytest.mark.parametrize("models", [None, "MiniFridge/11709"])
def test_goals_are_where_the_hand_can_reach(models: str | None, shared_partnet: Path, tmp_path: Path) -> None:
    """Real fridges hold drawers, low shelves and doors without handles: a goal's space is never one of
    those, unless its door already stands open out of the way (only problems a Fetch could solve are
    sampled). MiniFridge/11709's three doors have no handle."""
    config = load_task(Path("tasks/one_fridge_table_in_real.yaml"))
    if models is not None:
        task = tmp_path / "t.yaml"
        text = Path("tasks/one_fridge_table_in_real.yaml").read_text()
        task.write_text(
            text.replace("{root: ../shared/partnet_mobility}", f"{{root: '{shared_partnet}', models: [{models}]}}")
        )
        config = load_task(task)
        assert config.assets.fridges.models == [models]
    for seed in range(12 if models is None else 6):
        spec = layout_spec(config, seed)
        fridge_name, space_name = (spec.goal.target or "").split(":")
        fridge = spec.object(fridge_name)
        geometry = object_geometry(fridge)
        space = next(s for s in geometry.spaces if s.name == space_name)
        food = object_geometry(spec.object(spec.goal.object))
        assert space.reach_height >= FETCH.hand_room and space.holds((food.rest_bounds or food.bounds).size)
        angles = dict(fridge.doors)
        doors = [d for d in geometry.doors if d.name in space.doors]
        # A door without a handle must be turned so far that it covers at most half its width seen from the front.
        way_in = [d.handle_part or math.cos(abs(angles[d.name] - d.closed)) <= 0.5 + 1e-9 for d in doors]
        assert any(way_in), f"seed {seed}: no way in"
