"""Sampling a spec that passes the physics check: resample (next attempt) until it settles."""

import logging
from dataclasses import dataclass, field

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.world.builder import BuiltScene, build_scene
from pigi_sapien.world.physics import settle
from pigi_sapien.world.sampler import layout_spec
from pigi_sapien.world.spec import SceneSpec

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
            spec.meta["rejections"] = len(rejections)
            return Realised(spec, built, rejections)
        rejections.append(f"attempt {spec.attempt}: physics: {report.reason}")
        log.debug("seed %d attempt %d rejected: %s", seed, spec.attempt, report.reason)
        attempt = spec.attempt + 1
