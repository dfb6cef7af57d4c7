from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.assets.catalog import entry_geometry, find_entry
from pigi_sapien.config.task import load_task
from pigi_sapien.paths import PARTNET_ASSETS_DIR
from pigi_sapien.world.builder import build_scene
from pigi_sapien.world.physics import settle
from pigi_sapien.world.realise import realise
from pigi_sapien.world.sampler import layout_spec
from pigi_sapien.world.spec import ModelRef, ObjectSpec, Pose


def test_build_and_settle_every_task(task_path: Path) -> None:
    config = load_task(task_path)
    realised = realise(config, 0)
    built = realised.built
    assert set(built.actors) == {o.name for o in realised.spec.objects if o.kind == "food"}
    fridges = [o for o in realised.spec.objects if o.kind == "fridge"]
    for fridge in fridges:
        art = built.articulations[fridge.name]
        assert np.allclose(sorted(art.get_qpos()), sorted(v for _, v in fridge.doors), atol=1e-4)
    # After settling, food is where the spec put it (within the drift tolerance).
    for food in (o for o in realised.spec.objects if o.kind == "food"):
        assert np.linalg.norm(np.array(built.actors[food.name].pose.p) - food.pose.p) < 0.02


def test_food_inside_a_real_fridge_settles(shared_partnet: Path, tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(
        f"task: t\ngoal: {{kind: holding}}\nscene: {{foods_per_fridge: [1, 1], foods_per_table: [0, 0]}}\n"
        f"assets: {{fridges: {{root: '{shared_partnet}', models: [MiniFridge/10797]}}}}\n"
    )
    realised = realise(load_task(path), 0)
    assert realised.spec.goal.object in realised.built.actors


def test_physics_rejects_interpenetration() -> None:
    config = load_task(Path("tasks/one_fridge_table_pick.yaml"))
    spec = layout_spec(config, 0)
    food = next(o for o in spec.objects if o.kind == "food")
    table = next(o for o in spec.objects if o.kind == "table")
    # A second copy of the food sunk halfway into the table top.
    sunk = ObjectSpec("sunk1", "food", food.model, Pose((table.pose.p[0], 0.0, 0.45)), table.name)
    bad = type(spec)(spec.task, spec.seed, (*spec.objects, sunk), spec.robot, spec.goal, spec.camera)
    report = settle(build_scene(bad))
    assert not report.ok and "sunk1" in report.reason


def test_physics_rejects_a_falling_object() -> None:
    config = load_task(Path("tasks/one_fridge_table_pick.yaml"))
    spec = layout_spec(config, 0)
    food = next(o for o in spec.objects if o.kind == "food")
    floating = ObjectSpec("floating1", "food", food.model, Pose((5.0, 5.0, 0.6)))
    bad = type(spec)(spec.task, spec.seed, (*spec.objects, floating), spec.robot, spec.goal, spec.camera)
    report = settle(build_scene(bad))
    assert not report.ok and "floating1 fell" in report.reason


@pytest.mark.parametrize("key", ["Food/tomato", "Food/cucumber"])
def test_food_models_build_as_dynamic_actors(key: str) -> None:
    config = load_task(Path("tasks/one_fridge_table_pick.yaml"))
    spec = layout_spec(config, 1)
    geometry = entry_geometry(find_entry(PARTNET_ASSETS_DIR, key))
    assert geometry.rest_bounds is not None
    resting = Pose.resting(9.0, 9.0, 0.001 - geometry.rest_bounds.lo[2], 0.3, geometry.rest)
    extra = ObjectSpec("probe1", "food", ModelRef("partnet_assets", key), resting)
    built = build_scene(type(spec)(spec.task, 1, (*spec.objects, extra), spec.robot, spec.goal, spec.camera))
    assert settle(built).ok  # placed on its stable face, it comes to rest
    tipped = ObjectSpec("probe1", "food", ModelRef("partnet_assets", key), Pose((9.0, 9.0, 0.03), (0.92, 0.39, 0, 0)))
    built = build_scene(type(spec)(spec.task, 1, (*spec.objects, tipped), spec.robot, spec.goal, spec.camera))
    assert not settle(built).ok  # dropped tilted, it is still rolling or tipping at the end
