"""Physics checks: objects must settle where the spec put them, without interpenetration."""

from dataclasses import dataclass

import numpy as np
import sapien

from pigi_sapien.world.builder import TIMESTEP, BuiltScene

PENETRATION = 0.005  # metres of initial overlap tolerated (meshes are convex approximations)
DRIFT = 0.02  # metres an object may move while settling


@dataclass(frozen=True)
class SettleReport:
    ok: bool
    reason: str
    max_drift: float
    steps: int


def initial_penetration(built: BuiltScene) -> tuple[str, str, float] | None:
    """The deepest contact between two different objects (not the robot's own links), if too deep."""
    built.scene.step()  # contacts are computed by a step; nothing has moved noticeably yet
    owner = {e.per_scene_id: name for name, entities in built.segments.items() for e in entities}
    worst: tuple[str, str, float] | None = None
    for contact in built.scene.get_contacts():
        a = owner.get(contact.bodies[0].entity.per_scene_id, "fetch")
        b = owner.get(contact.bodies[1].entity.per_scene_id, "fetch")
        if a.split(":")[0] == b.split(":")[0]:
            continue
        depth = -min(p.separation for p in contact.points) if contact.points else 0.0
        if depth > PENETRATION and (worst is None or depth > worst[2]):
            worst = (a, b, depth)
    return worst


def settle(built: BuiltScene, seconds: float = 1.0) -> SettleReport:
    """Step the scene up to `seconds` and check every dynamic object stayed put."""
    start = {name: np.array(actor.pose.p) for name, actor in built.actors.items()}
    overlap = initial_penetration(built)
    if overlap is not None:
        a, b, depth = overlap
        return SettleReport(False, f"{a} interpenetrates {b} by {depth * 1000:.0f} mm", 0.0, 1)
    steps = round(seconds / TIMESTEP)
    drift = 0.0
    for step in range(1, steps + 1):
        built.scene.step()
        if step % 24 == 0 or step == steps:
            moved = {n: float(np.linalg.norm(np.array(a.pose.p) - start[n])) for n, a in built.actors.items()}
            name, drift = max(moved.items(), key=lambda kv: kv[1], default=("", 0.0))
            if drift > DRIFT:
                z = built.actors[name].pose.p[2]
                verb = "fell" if z < start[name][2] - DRIFT else "moved"
                return SettleReport(False, f"{name} {verb} {drift * 100:.1f} cm while settling", drift, step)
            if step >= 48 and all(np.linalg.norm(b.linear_velocity) < 1e-3 for b in _bodies(built)):
                return SettleReport(True, "settled", drift, step)
    return SettleReport(True, "settled", drift, steps)


def _bodies(built: BuiltScene) -> list[sapien.physx.PhysxRigidDynamicComponent]:
    return [a.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent) for a in built.actors.values()]
