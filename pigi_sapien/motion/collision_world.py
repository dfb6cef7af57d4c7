"""Fetch's planning model (mplib) kept in sync with a SAPIEN scene, with every body a named obstacle.

Each collision shape of every scene object becomes an FCL object named `<object>/<i>`, so a collision
can be reported as "collision with fridge1:door1". Doors are synced at their current angles.

A held object leaves the obstacles and is checked here, shape by shape with FCL, at the pose forward
kinematics gives it: mplib 0.1.1 checks its own "attached tool" only against point clouds, never
against named objects (PlanningWorld::collideWithOthers), so it cannot be used for this.
"""

from dataclasses import dataclass
from functools import lru_cache

import mplib
import numpy as np
import sapien
from mplib.pymp.collision_detection import fcl

from pigi_sapien.robot.fetch import END_EFFECTOR, fetch_files
from pigi_sapien.world.builder import BuiltScene


@lru_cache(maxsize=1)
def _planner() -> mplib.Planner:
    """One planner per process: building it parses the robot (about 3 s)."""
    files = fetch_files()
    return mplib.Planner(urdf=str(files.planning_urdf), srdf=str(files.srdf), move_group=END_EFFECTOR)


def _geometries(entity: sapien.Entity) -> list[tuple[fcl.CollisionGeometry, sapien.Pose]]:
    out: list[tuple[fcl.CollisionGeometry, sapien.Pose]] = []
    for component in entity.components:
        if not isinstance(component, sapien.physx.PhysxRigidBaseComponent):
            continue
        for shape in component.get_collision_shapes():
            pose = entity.pose * shape.get_local_pose()
            if isinstance(shape, sapien.physx.PhysxCollisionShapeConvexMesh):
                vertices = (np.asarray(shape.get_vertices()) * np.asarray(shape.get_scale())).astype(np.float64)
                faces = np.asarray(shape.get_triangles()).astype(np.int32)
                out.append((fcl.Convex(vertices, faces), pose))
            elif isinstance(shape, sapien.physx.PhysxCollisionShapeBox):
                out.append((fcl.Box(2 * np.asarray(shape.get_half_size(), dtype=np.float64)), pose))
    return out


@dataclass(frozen=True)
class Collision:
    robot_link: str
    obstacle: str  # scene object name ("fridge1:door1"), "self", or "held:<food>"


class CollisionWorld:
    def __init__(self, built: BuiltScene) -> None:
        self.built = built
        self.planner = _planner()
        self.world = self.planner.planning_world
        for name in list(self.world.get_normal_object_names()):
            self.world.remove_normal_object(name)
        self.joint_names: list[str] = list(self.planner.user_joint_names)
        sapien_names = [j.name for j in built.robot.active_joints]
        self._to_mplib = np.array([sapien_names.index(n) for n in self.joint_names])
        self._shape_names: dict[str, list[str]] = {}
        self._objects: dict[str, list[fcl.CollisionObject]] = {}
        self.held: str | None = None
        self._held_shapes: list[tuple[fcl.CollisionObject, np.ndarray]] = []  # object, pose in gripper (4x4)
        self.sync()

    # --- joint orders ---------------------------------------------------------------------------------
    def from_sapien(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(q)[self._to_mplib]

    def to_sapien(self, q: np.ndarray) -> np.ndarray:
        out = np.zeros(len(q))
        out[self._to_mplib] = q
        return out

    def index(self, joint: str) -> int:
        return self.joint_names.index(joint)

    # --- obstacles ------------------------------------------------------------------------------------
    def sync(self, names: list[str] | None = None) -> None:
        """Copy the current poses (and door angles) of some or all scene objects into the planner."""
        for name in names if names is not None else list(self.built.segments):
            for old in self._shape_names.pop(name, []):
                self.world.remove_normal_object(old)
            self._objects.pop(name, None)
            if name == self.held:
                continue
            shapes: list[str] = []
            objects: list[fcl.CollisionObject] = []
            for entity in self.built.segments[name]:
                for geometry, pose in _geometries(entity):
                    shape_name = f"{name}/{len(shapes)}"
                    obj = fcl.CollisionObject(geometry, pose.p, pose.q)
                    self.world.set_normal_object(shape_name, obj)
                    shapes.append(shape_name)
                    objects.append(obj)
            self._shape_names[name] = shapes
            self._objects[name] = objects

    def sync_object(self, name: str) -> None:
        """Re-sync an object and, for a fridge part, every segment of that fridge."""
        base = name.split(":")[0]
        self.sync([n for n in self.built.segments if n.split(":")[0] == base])

    def attach(self, food: str, grasp_in_object: sapien.Pose) -> None:
        """Hold `food`: it leaves the obstacles and moves with the gripper (`grasp_in_object` fixed)."""
        self.held = food
        self.sync([food])
        gripper_in_world = self.built.actors[food].pose * grasp_in_object
        world_to_gripper = gripper_in_world.inv()
        self._held_shapes = [
            (fcl.CollisionObject(geometry, pose.p, pose.q), (world_to_gripper * pose).to_transformation_matrix())
            for entity in self.built.segments[food]
            for geometry, pose in _geometries(entity)
        ]

    def detach(self) -> None:
        food, self.held = self.held, None
        self._held_shapes = []
        if food is not None:
            self.sync([food])

    # --- checks ---------------------------------------------------------------------------------------
    def collisions(self, q: np.ndarray, ignore: tuple[str, ...] = (), ignore_held: bool = False) -> list[Collision]:
        """Every contact of the robot (and what it holds) at q (mplib order), grouped by scene object.

        Obstacles whose names start with an entry of `ignore` do not count; with `ignore_held`, contacts
        of the held object do not count either (it may touch its support while being lifted)."""
        self.world.set_qpos_all(np.asarray(q, dtype=np.float64)[self.planner.move_group_joint_indices])
        self.planner.robot.set_qpos(np.asarray(q, dtype=np.float64), True)
        found: dict[tuple[str, str], Collision] = {}
        for result in self.world.collide_full():
            if result.collision_type == "self":
                key = (result.link_name1, "self")
            else:
                other = result.object_name2 or result.link_name2
                key = (result.link_name1, other.split("/")[0] if other else "unknown")
            if not any(key[1].startswith(i) for i in ignore):
                found[key] = Collision(*key)
        if self.held is not None and not ignore_held:
            for collision in self._held_collisions(q):
                if not any(collision.obstacle.startswith(i) for i in ignore):
                    found[(collision.robot_link, collision.obstacle)] = collision
        return list(found.values())

    def object_collisions(self, name: str) -> list[str]:
        """Other scene objects that object `name` (e.g. a door being swung) intersects now.

        Parts of the same fridge are skipped: a door always touches its own body at the hinge."""
        request = fcl.CollisionRequest()
        mine = self._objects.get(name, [])
        family = name.split(":")[0]
        return [
            other
            for other, objects in self._objects.items()
            if other.split(":")[0] != family
            and any(fcl.collide(a, b, request).is_collision() for a in mine for b in objects)
        ]

    def _held_collisions(self, q: np.ndarray) -> list[Collision]:
        gripper = self.end_effector_pose(q).to_transformation_matrix()
        request = fcl.CollisionRequest()
        hits: list[Collision] = []
        for obj, in_gripper in self._held_shapes:
            m = gripper @ in_gripper
            obj.set_transformation(np.asarray([*m[:3, 3], *sapien.Pose(m).q], dtype=np.float64))
        for name, objects in self._objects.items():
            if any(fcl.collide(h, o, request).is_collision() for h, _ in self._held_shapes for o in objects):
                hits.append(Collision(f"held:{self.held}", name))
        return hits

    def end_effector_pose(self, q: np.ndarray) -> sapien.Pose:
        model = self.planner.pinocchio_model
        model.compute_forward_kinematics(np.asarray(q, dtype=np.float64))
        pose = model.get_link_pose(self.planner.move_group_link_id)
        return sapien.Pose(pose[:3], pose[3:])
