"""Physics checks: objects must settle where the spec put them, without interpenetration."""

import math
from dataclasses import dataclass

import numpy as np
import sapien

from pigi_sapien.world.builder import TIMESTEP, BuiltScene

PENETRATION = 0.005  # metres of initial overlap tolerated (meshes are convex approximations)
DRIFT = 0.02  # metres an object may move while settling
# At rest: over the last quarter second of settling no loose object moves or turns more than this. (A
# window, not a speed: PhysX makes a near-sphere on a many-faceted hull rock in place, with brief speeds of
# centimetres per second, while it stays within a tenth of a millimetre; a rolling cucumber travels.)
REST_WINDOW = 0.25  # seconds
REST_MOVE = 0.001  # metres
REST_TURN = math.radians(3.0)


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
    """Step the scene for `seconds`: every loose object must stay put and end at rest (REST_*)."""
    start = {name: np.array(actor.pose.p) for name, actor in built.actors.items()}
    overlap = initial_penetration(built)
    if overlap is not None:
        a, b, depth = overlap
        return SettleReport(False, f"{a} interpenetrates {b} by {depth * 1000:.0f} mm", 0.0, 1)
    steps = round(seconds / TIMESTEP)
    quiet_from = max(0, steps - round(REST_WINDOW / TIMESTEP))
    window: dict[str, sapien.Pose] = {}
    drift = 0.0
    for step in range(1, steps + 1):
        built.scene.step()
        if step == quiet_from or (quiet_from == 0 and step == 1):
            window = {n: a.pose for n, a in built.actors.items()}
        if step % 12 == 0 or step == steps:
            moved = {n: float(np.linalg.norm(np.array(a.pose.p) - start[n])) for n, a in built.actors.items()}
            name, drift = max(moved.items(), key=lambda kv: kv[1], default=("", 0.0))
            if drift > DRIFT:
                z = built.actors[name].pose.p[2]
                verb = "fell" if z < start[name][2] - DRIFT else "moved"
                return SettleReport(False, f"{name} {verb} {drift * 100:.1f} cm while settling", drift, step)
            moving = _moving(built, window) if window and step > quiet_from else None
            if moving is not None:
                return SettleReport(False, f"{moving} after {step * TIMESTEP:.2f} s", drift, step)
    return SettleReport(True, "settled", drift, steps)


def _moving(built: BuiltScene, since: dict[str, sapien.Pose]) -> str | None:
    """Which loose object moved or turned more than REST_MOVE / REST_TURN since `since`, if any."""
    for name, actor in built.actors.items():
        body = actor.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
        if body.kinematic or name not in since:
            continue
        moved = float(np.linalg.norm(np.asarray(actor.pose.p) - since[name].p))
        turned = 2 * math.acos(min(1.0, abs(float(np.dot(actor.pose.q, since[name].q)))))
        if moved > REST_MOVE or turned > REST_TURN:
            return f"{name} still moving ({moved * 1000:.1f} mm, {math.degrees(turned):.1f} deg in {REST_WINDOW:g} s)"
    return None
