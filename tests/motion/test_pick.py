"""Geometry decides: the same pick fails behind a closed door and binds once the door is open."""

from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.config.task import load_task
from pigi_sapien.motion.collision_world import CollisionWorld
from pigi_sapien.motion.pick import GraspPlan, plan_grasp
from pigi_sapien.motion.results import Failure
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
