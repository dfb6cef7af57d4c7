"""Geometry decides: the same pick fails behind a closed door and binds once the door is open."""

from pathlib import Path

import numpy as np
import pytest
import sapien

from pigi_sapien.config.task import load_task
from pigi_sapien.motion.collision_world import CollisionWorld, hand_height
from pigi_sapien.motion.pick import FLOOR_CLEARANCE, LIFT, GraspPlan, _usable_first, plan_grasp
from pigi_sapien.motion.results import Failure
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.crops import entity_points
from pigi_sapien.world.realise import Realised, realise
from pigi_sapien.world.sampler import object_geometry


def _closed_fridge_scene(seed: int) -> Realised:
    config = load_task(Path("tasks/one_fridge_table_pick.yaml"))
    scene = config.scene.model_copy(update={"door_closed_probability": 1.0})
    return realise(config.model_copy(update={"scene": scene}), seed)


def _open_doors(realised: Realised, world: CollisionWorld) -> None:
    fridge = realised.built.articulations["fridge1"]
    geometry = object_geometry(realised.spec.object("fridge1"))
    names = [j.name for j in fridge.active_joints]
    q = fridge.get_qpos()
    for door in geometry.doors:
        q[names.index(door.joint)] = door.open_limit
    fridge.set_qpos(q)
    world.sync_object("fridge1")


@pytest.mark.parametrize("seed", [0, 2])
def test_closed_door_blocks_the_pick_and_open_door_frees_it(seed: int) -> None:
    realised = _closed_fridge_scene(seed)
    world = CollisionWorld(realised.built)
    food = realised.spec.goal.object
    region = realised.spec.object(food).support or ""
    assert region.startswith("fridge1:")
    q = world.from_sapien(realised.built.robot.get_qpos())
    blocked = plan_grasp(world, realised.built, food, region, q, np.random.default_rng(0))
    assert isinstance(blocked, Failure)
    assert blocked.reason.startswith("collision with fridge1:door"), blocked
    _open_doors(realised, world)
    freed = plan_grasp(world, realised.built, food, region, q, np.random.default_rng(0))
    assert isinstance(freed, GraspPlan), freed
    # The grasp really is at the food, and the configuration touches nothing but it.
    assert np.linalg.norm(np.asarray(world.end_effector_pose(freed.grasp_q).p) - freed.grasp_world.p) < 0.01
    assert world.collisions(freed.base_q) == []
    assert {c.obstacle for c in world.collisions(freed.grasp_q)} <= {food}


def test_collision_world_names_the_obstacle() -> None:
    realised = _closed_fridge_scene(0)
    world = CollisionWorld(realised.built)
    q = world.from_sapien(realised.built.robot.get_qpos())
    assert world.collisions(q) == []
    table = realised.spec.object("table1").pose.p
    q[world.index("root_x_axis_joint")], q[world.index("root_y_axis_joint")] = table[0], table[1]
    assert "table1" in {c.obstacle for c in world.collisions(q)}


def test_hand_room_is_the_hand_with_its_clearance_and_lift() -> None:
    assert hand_height() == pytest.approx(0.104, abs=0.001)  # Fetch's wrist hull, 10.4 cm across
    assert pytest.approx(hand_height() + FLOOR_CLEARANCE + LIFT, abs=0.001) == FETCH.hand_room


def test_a_grasp_for_any_floor_keeps_the_hand_above_the_food() -> None:
    """On a table the first grasp found is level and low; the hand it puts below the food's bottom would
    hit any floor the food is set down on. A grasp raised clear of it is offered and tried first."""
    realised = _closed_fridge_scene(0)
    world = CollisionWorld(realised.built)
    food = next(
        o.name for o in realised.spec.objects if o.kind == "food" and not (o.support or "").startswith("fridge")
    )
    points = np.concatenate([entity_points(e) for e in realised.built.segments[food]])
    q = world.from_sapien(realised.built.robot.get_qpos())
    plan = plan_grasp(
        world, realised.built, food, realised.spec.object(food).support or "", q, np.random.default_rng(0)
    )
    assert isinstance(plan, GraspPlan), plan
    assert world.hand_lowest(plan.grasp_world) >= float(points[:, 2].min()) + FLOOR_CLEARANCE - 1e-6


def test_flat_food_on_a_deep_floor_is_taken_from_above(shared_partnet: Path, tmp_path: Path) -> None:
    """Butter (3.5 cm tall) on the floor of a full-size fridge's compartment, 20 cm behind its front: no
    level or pitched hand fits under the wrist there, so the pick grasps from above, its fingertips raised
    clear of the floor (Fridge/11846 stands on the floor; its compartment is 0.85 m tall)."""
    task = tmp_path / "t.yaml"
    task.write_text(
        "task: t\ngoal: {kind: holding, start: fridge}\n"
        "scene: {fridge_tables: [], floor_fridges: 1, foods_per_fridge: [1, 1], foods_per_table: [0, 0]}\n"
        f"assets: {{fridges: {{root: '{shared_partnet}', models: [Fridge/11846]}}, foods: {{models: [Food/butter]}}}}\n"
    )
    realised = realise(load_task(task), 0)
    world = CollisionWorld(realised.built)
    fridge = realised.built.articulations["fridge1"]
    names = [j.name for j in fridge.active_joints]
    q = fridge.get_qpos()
    for door in object_geometry(realised.spec.object("fridge1")).doors:
        q[names.index(door.joint)] = door.closed + 1.5 * np.sign(door.open_limit - door.closed)
    fridge.set_qpos(q)
    world.sync_object("fridge1")
    food = realised.spec.goal.object
    bottom = float(np.concatenate([entity_points(e) for e in realised.built.segments[food]])[:, 2].min())
    q = world.from_sapien(realised.built.robot.get_qpos())
    for seed in range(4):
        plan = plan_grasp(world, realised.built, food, "fridge1:space1", q, np.random.default_rng(seed))
        assert isinstance(plan, GraspPlan), plan
        approach = plan.grasp_world.to_transformation_matrix()[:3, 0]
        assert approach[2] < -0.9, f"not from above: approach {approach}"
        assert world.hand_lowest(plan.grasp_world, 0.05) >= bottom + FLOOR_CLEARANCE - 1e-3


def test_grasps_the_next_action_can_use_come_first_each_judged_when_reached() -> None:
    """The lookahead solves IK, so `plan_grasp` judges a grasp only when its turn comes."""
    grasps = [(sapien.Pose([float(i), 0.0, 0.0]), 0.0, 0.01) for i in range(5)]
    judged: list[float] = []

    def usable(grasp: tuple[sapien.Pose, float, float]) -> bool:
        judged.append(float(grasp[0].p[0]))
        return judged[-1] in (1.0, 3.0)

    ordered = _usable_first(grasps, usable)
    assert float(next(ordered)[0].p[0]) == 1.0 and judged == [0.0, 1.0]
    assert [float(g[0].p[0]) for g in ordered] == [3.0, 0.0, 2.0, 4.0] and len(judged) == 5
