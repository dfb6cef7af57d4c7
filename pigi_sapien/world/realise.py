"""Sampling a spec that passes the physics check: resample (next attempt) until it settles."""

import dataclasses
import logging
from dataclasses import dataclass, field

import sapien

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.world.builder import BuiltScene, build_scene
from pigi_sapien.world.physics import settle
from pigi_sapien.world.sampler import layout_spec
from pigi_sapien.world.spec import Pose, SceneSpec

log = logging.getLogger(__name__)


@dataclass
class Realised:
    spec: SceneSpec
    built: BuiltScene
    rejections: list[str] = field(default_factory=list)  # why earlier attempts were resampled


def realise(config: TaskConfig, seed: int) -> Realised:
    """The first attempt for this seed whose layout is valid and whose scene settles; same seed, same result."""
    rejections: list[str] = []
    attempt = 0
    while True:
        spec = layout_spec(config, seed, attempt, rejections)  # PigiError once the attempts run out
        built = build_scene(spec)
        report = settle(built, config.scene.settle_seconds)
        if report.ok:
            spec = settled_spec(spec, built)
            spec.meta["rejections"] = len(rejections)
            return Realised(spec, built, rejections)
        rejections.append(f"attempt {spec.attempt}: physics: {report.reason}")
        log.debug("seed %d attempt %d rejected: %s", seed, spec.attempt, report.reason)
        attempt = spec.attempt + 1


def settled_spec(spec: SceneSpec, built: BuiltScene) -> SceneSpec:
    """The spec with every dynamic object at the pose physics settled it in (rounded to 0.01 mm), and the
    built scene set to exactly those poses, so the problem's initial poses are where the objects rest
    and a scene rebuilt from the spec starts at rest."""
    objects = []
    for obj in spec.objects:
        actor = built.actors.get(obj.name)
        if actor is not None:
            pose = Pose(
                tuple(round(float(v), 5) for v in actor.pose.p),  # type: ignore[arg-type]
                tuple(round(float(v), 6) for v in actor.pose.q),  # type: ignore[arg-type]
            )
            actor.set_pose(sapien.Pose(list(pose.p), list(pose.q)))
            body = actor.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
            body.set_linear_velocity([0.0, 0.0, 0.0])
            body.set_angular_velocity([0.0, 0.0, 0.0])
            obj = dataclasses.replace(obj, pose=pose)
        objects.append(obj)
    settled = dataclasses.replace(spec, objects=tuple(objects), meta=dict(spec.meta))
    built.spec = settled
    return settled
