"""Initial scenes are at rest: the spec records where physics settled each object, and a scene rebuilt
from the spec stays there (issue: a cucumber used to roll 12 cm in 2 s of an untouched scene)."""

import math

import numpy as np
import pytest
import sapien

from pigi_sapien.config.task import load_task
from pigi_sapien.world.builder import TIMESTEP, build_scene
from pigi_sapien.world.physics import settle
from pigi_sapien.world.realise import realise
from pigi_sapien.world.spec import SceneSpec


def _angle(a: sapien.Pose, b: sapien.Pose) -> float:
    dot = abs(float(np.dot(a.q, b.q)))
    return 2 * math.acos(min(1.0, dot))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_rebuilt_scene_stays_at_rest_for_two_seconds(task_path, seed: int) -> None:  # type: ignore[no-untyped-def]
    spec = realise(load_task(task_path), seed).spec
    fresh = build_scene(SceneSpec.from_json(spec.to_json()))
    start = {name: actor.pose for name, actor in fresh.actors.items()}
    for obj in spec.objects:
        if obj.name in start:  # the spec's pose is the settled one
            assert np.allclose(start[obj.name].p, obj.pose.p, atol=1e-6)
    for _ in range(round(2.0 / TIMESTEP)):
        fresh.scene.step()
    for name, actor in fresh.actors.items():
        moved = float(np.linalg.norm(np.asarray(actor.pose.p) - start[name].p))
        assert moved < 0.002, f"{name} moved {moved * 1000:.1f} mm"
        assert _angle(actor.pose, start[name]) < math.radians(2), f"{name} turned"


def test_a_rolling_object_is_not_at_rest(task_path) -> None:  # type: ignore[no-untyped-def]
    spec = realise(load_task(task_path), 0).spec
    built = build_scene(spec)
    food = next(iter(built.actors.values()))
    body = food.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
    body.set_linear_velocity([0.0, 0.0, 0.6])  # tossed up 1.8 cm: it bounces within the 2 cm drift check
    report = settle(built, 0.3)
    assert not report.ok and "still moving" in report.reason
