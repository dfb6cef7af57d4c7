"""Whether a scene's goal holds in the simulator's state, read from poses, velocities and contacts alone
(not from what a plan says it did): the ManiSkill environments' `evaluate()` and `pigi execute` use it.

- `holding(food)`: both fingers touch the food and nothing but the robot does (it is off its support).
- `in(food, fridge:space)`: the food's centre lies inside the compartment's box, the food rests (slower
  than REST_SPEED), and no finger touches it (it was let go).
- `on(food, table)`: the food's centre lies over the table's top, its lowest point within SUPPORT_GAP of
  the top, at rest and let go.
Doors may be as they are: the goal says nothing about them.
"""

from dataclasses import dataclass

import numpy as np
import sapien

from pigi_sapien.assets.catalog import entry_geometry, find_entry, resolve_root
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.builder import BuiltScene, robot_links, to_sapien
from pigi_sapien.world.crops import entity_points
from pigi_sapien.world.spec import GoalSpec

REST_SPEED = 0.02  # m/s: slower than this, the food rests
SUPPORT_GAP = 0.02  # metres between a table's top and the lowest point of food resting on it
INSIDE_TOLERANCE = 0.01  # metres the food's centre may lie outside a compartment's box (its walls' thickness)
TOUCH = 0.001  # metres: shapes closer than this touch


@dataclass(frozen=True)
class GoalState:
    holds: bool
    reason: str  # what holds, or what does not


def touching(built: BuiltScene, name: str) -> set[str]:
    """What touches object `name` now: other objects by name, robot links by their link name."""
    own = {e.per_scene_id for e in built.segments[name]}
    owner = {e.per_scene_id: other for other, entities in built.segments.items() for e in entities}
    robot = {link.entity.per_scene_id: name for name, link in robot_links(built.robot).items()}
    out: set[str] = set()
    for contact in built.scene.get_contacts():
        a, b = (body.entity.per_scene_id for body in contact.bodies)
        if (a in own) == (b in own) or not any(p.separation < TOUCH for p in contact.points):
            continue
        other = b if a in own else a
        if other in owner:
            out.add(owner[other].split(":")[0])  # a door counts as its fridge
        elif other in robot:
            out.add(robot[other])
    return out


def goal_state(built: BuiltScene, goal: GoalSpec) -> GoalState:
    food = built.actors[goal.object]
    points = np.concatenate([entity_points(e) for e in built.segments[goal.object]])
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) / 2
    contacts = touching(built, goal.object)
    finger_names = set(FETCH.gripper.finger_links)
    fingers = contacts & finger_names
    others = {c for c in contacts if c in built.segments}
    body = food.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
    speed = float(np.linalg.norm(body.linear_velocity))
    if goal.kind == "holding":
        if fingers != finger_names:
            return GoalState(False, f"{goal.object} is not between both fingers (touching: {_names(contacts)})")
        if others:
            return GoalState(False, f"{goal.object} is held but still touches {_names(others)}")
        return GoalState(True, f"{goal.object} held by both fingers, touching nothing else")
    if fingers:
        return GoalState(False, f"{goal.object} still touches the gripper ({_names(fingers)})")
    if speed > REST_SPEED:
        return GoalState(False, f"{goal.object} is still moving ({speed * 100:.1f} cm/s)")
    assert goal.target is not None
    owner, _, region = goal.target.partition(":")
    obj = built.spec.object(owner)
    geometry = entry_geometry(find_entry(resolve_root(obj.model.root), obj.model.key))
    local = np.asarray((to_sapien(obj.pose).inv() * sapien.Pose(centre)).p)
    if goal.kind == "in":
        space = next(s for s in geometry.spaces if s.name == region)
        below = np.array(space.box.lo) - INSIDE_TOLERANCE - local
        above = local - np.array(space.box.hi) - INSIDE_TOLERANCE
        outside = float(max(below.max(), above.max()))
        if outside > 0:
            return GoalState(False, f"{goal.object}'s centre is {outside * 100:.1f} cm outside {goal.target}")
        return GoalState(True, f"{goal.object} rests inside {goal.target}")
    top = geometry.surfaces[0]
    over = top.lo[0] <= local[0] <= top.hi[0] and top.lo[1] <= local[1] <= top.hi[1]
    height = float(lo[2] - (to_sapien(obj.pose) * sapien.Pose([0.0, 0.0, top.z])).p[2])
    if not over:
        return GoalState(False, f"{goal.object} is not over {goal.target}'s top")
    if abs(height) > SUPPORT_GAP:
        return GoalState(False, f"{goal.object}'s bottom is {height * 100:.1f} cm from {goal.target}'s top")
    return GoalState(True, f"{goal.object} rests on {goal.target}")


def _names(names: set[str]) -> str:
    return ", ".join(sorted(names)) or "nothing"
