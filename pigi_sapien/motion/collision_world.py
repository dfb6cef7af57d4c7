"""Fetch's planning model (mplib) kept in sync with a SAPIEN scene, with every body a named obstacle.

Each collision shape of every scene object is an FCL object owned by its object's name, so a collision
can be reported as "collision with fridge1:door1". Doors are synced at their current angles. Checks run
FCL's narrow phase on the pairs whose bounding boxes meet (`shapes.py`), with mplib's model placing
the robot's shapes and its SRDF choosing the self-collision pairs.

A held object leaves the obstacles and is checked shape by shape at the pose forward kinematics gives
it. (mplib 0.1.1 checks its own "attached tool" only against point clouds, never against named
objects, PlanningWorld::collideWithOthers, so that could not be used.)
"""

import time
from dataclasses import dataclass, field
from functools import lru_cache

import mplib
import numpy as np
import sapien
from mplib.pymp.collision_detection import fcl

from pigi_sapien.motion.box_cull import obstacle_candidates
from pigi_sapien.motion.shapes import Obstacles, RigidPieces, RobotShapes, collide, local_box, pose_vector, world_box
from pigi_sapien.robot.fetch import fetch_files
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.builder import BuiltScene


@lru_cache(maxsize=1)
def _planner() -> mplib.Planner:
    """One planner per process: building it parses the robot (about 3 s)."""
    files = fetch_files()
    return mplib.Planner(urdf=str(files.planning_urdf), srdf=str(files.srdf), move_group=FETCH.end_effector)


def robot_shapes(planner: mplib.Planner) -> RobotShapes:
    return RobotShapes(planner.robot, fetch_files().planning_urdf)


@dataclass(frozen=True)
class _Piece:
    """One collision shape of a scene entity, in the entity's frame."""

    geometry: fcl.CollisionGeometry
    local_pose: sapien.Pose
    centre: np.ndarray  # bounding-box centre in the shape's frame
    half: np.ndarray  # and its half-extents

    def box(self, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The world box bounding this shape were its frame at `frame` (4 x 4)."""
        return world_box(frame[:3, :3], frame[:3, 3], self.centre, self.half)


def _pieces(entity: sapien.Entity) -> list[_Piece]:
    out: list[_Piece] = []
    for component in entity.components:
        if not isinstance(component, sapien.physx.PhysxRigidBaseComponent):
            continue
        for shape in component.get_collision_shapes():
            geometry: fcl.CollisionGeometry
            if isinstance(shape, sapien.physx.PhysxCollisionShapeConvexMesh):
                vertices = (np.asarray(shape.get_vertices()) * np.asarray(shape.get_scale())).astype(np.float64)
                faces = np.asarray(shape.get_triangles()).astype(np.int32)
                geometry = fcl.Convex(vertices, faces)
            elif isinstance(shape, sapien.physx.PhysxCollisionShapeBox):
                geometry = fcl.Box(2 * np.asarray(shape.get_half_size(), dtype=np.float64))
            else:
                continue
            centre, half = local_box(geometry)
            out.append(_Piece(geometry, shape.get_local_pose(), centre, half))
    return out


@dataclass(frozen=True)
class Collision:
    robot_link: str
    obstacle: str  # scene object name ("fridge1:door1"), "self", or "held:<food>"


@dataclass
class _Placed:
    """A piece at its current world pose."""

    object: fcl.CollisionObject
    centre: np.ndarray  # world bounding box
    half: np.ndarray


def _place(piece: _Piece, pose: sapien.Pose) -> _Placed:
    world = pose * piece.local_pose
    centre, half = piece.box(world.to_transformation_matrix())
    return _Placed(fcl.CollisionObject(piece.geometry, world.p, world.q), centre, half)


def _hand_model(
    planner: mplib.Planner, robot: RobotShapes, q: np.ndarray
) -> list[tuple[str, _Piece, fcl.CollisionObject]]:
    """The hand's shapes at configuration q as pieces in the gripper frame (link, piece, a movable FCL object)."""
    robot.place(q)
    objects = robot.placed_objects()
    model = planner.pinocchio_model
    model.compute_forward_kinematics(np.asarray(q, dtype=np.float64))
    gripper = model.get_link_pose(planner.move_group_link_id)
    to_gripper = sapien.Pose(gripper[:3], gripper[3:]).inv().to_transformation_matrix()
    out = []
    shapes = zip(robot.links, objects, robot.local_centres, robot.local_halves, strict=True)
    for link, obj, centre, half in shapes:
        if link in FETCH.hand_links:
            m = np.eye(4)
            m[:3, :3], m[:3, 3] = obj.get_rotation(), obj.get_translation()
            piece = _Piece(obj.get_collision_geometry(), sapien.Pose(to_gripper @ m), centre, half)
            out.append((link, piece, fcl.CollisionObject(piece.geometry, np.zeros(3), np.array([1.0, 0, 0, 0]))))
    return out


def _vertices(hand: list[tuple[str, _Piece, fcl.CollisionObject]]) -> np.ndarray:
    clouds = []
    for _, piece, _ in hand:
        m = piece.local_pose.to_transformation_matrix()
        vertices = np.asarray(piece.geometry.get_vertices())  # type: ignore[attr-defined]  # Fetch's hand: convex hulls
        clouds.append(vertices @ m[:3, :3].T + m[:3, 3])
    return np.concatenate(clouds)


@lru_cache(maxsize=1)
def hand_height() -> float:
    """How tall Fetch's hand is, wrist included, held level (metres): what a compartment must clear."""
    planner = _planner()
    robot = robot_shapes(planner)
    z = _vertices(_hand_model(planner, robot, np.zeros(len(planner.user_joint_names))))[:, 2]
    return float(z.max() - z.min())


def _ignored(name: str, ignore: tuple[str, ...]) -> bool:
    return any(name.startswith(i) for i in ignore)


@dataclass
class CheckLog:
    """What the checks met since the log was started: SAMPLE-PLAN's conflict set for a failed binding."""

    touched: set[str] = field(default_factory=set)  # scene objects any check found in contact
    # Moves from where earlier actions left the robot that found no path, as binders count them
    # (`paths.open_and_move`, a place's move, `pull._push_on`).
    failed_moves: int = 0


class OutOfTime(Exception):
    """A check was asked for after `CollisionWorld.deadline`: refinement stops wherever it is."""


class CollisionWorld:
    def __init__(self, built: BuiltScene) -> None:
        self.built = built
        # perf_counter() time after which every check raises OutOfTime. Every binder, IK and motion planner
        # checks collisions often (sub-millisecond each), so this stops refinement within moments of it.
        self.deadline: float | None = None
        self.log = CheckLog()
        self.planner = _planner()
        self.robot = robot_shapes(self.planner)
        self.joint_names: list[str] = list(self.planner.user_joint_names)
        sapien_names = [j.name for j in built.robot.active_joints]
        self._to_mplib = np.array([sapien_names.index(n) for n in self.joint_names])
        # Geometry is built once per entity; syncing only moves it.
        self._pieces = {name: [_pieces(e) for e in entities] for name, entities in built.segments.items()}
        self._local_boxes = {
            (name, i): (
                np.array([p.centre for p in pieces], dtype=np.float64).reshape(-1, 3),
                np.array([p.half for p in pieces], dtype=np.float64).reshape(-1, 3),
            )
            for name, entity_pieces in self._pieces.items()
            for i, pieces in enumerate(entity_pieces)
        }
        self._placed: dict[str, list[_Placed]] = {}
        self._groups: dict[str, Obstacles] = {}  # per object
        # Each entity's pieces as last placed, with the pose (p, q) they were placed at.
        self._entity_cache: dict[tuple[str, int], tuple[tuple[float, ...], list[_Placed]]] = {}
        self.obstacles = Obstacles.empty()
        self.held: str | None = None
        self._held: list[tuple[_Piece, fcl.CollisionObject, np.ndarray]] = []  # piece, object, pose in gripper
        self._held_pieces = RigidPieces([], np.zeros((0, 3)), np.zeros((0, 3)))
        # The hand's shapes by finger opening (0.1 mm): (link, FCL object, pose in the gripper frame), for culling.
        self._hand_pieces: dict[int, tuple[list[tuple[str, fcl.CollisionObject, np.ndarray]], RigidPieces]] = {}
        self._q0 = self.from_sapien(built.robot.get_qpos())
        self._hands: dict[int, list[tuple[str, _Piece, fcl.CollisionObject]]] = {}  # by finger opening, 0.1 mm
        self._hand_vertices: dict[int, np.ndarray] = {}  # the hand's hull vertices in the gripper frame, likewise
        self._body = np.array([link in FETCH.body_links for link in self.robot.links])
        self._mobile_base = np.array([link in FETCH.mobile_base_links for link in self.robot.links])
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
        """Copy the current poses (and door angles) of some or all scene objects into the checker."""
        for name in names if names is not None else list(self.built.segments):
            self._placed.pop(name, None)
            if name == self.held:
                continue
            entities = enumerate(self.built.segments[name])
            placed = [p for i, entity in entities for p in self._place_entity(name, i, entity)]
            self._placed[name] = placed
            self._groups[name] = Obstacles(
                [p.object for p in placed],
                [name] * len(placed),
                np.array([p.centre for p in placed]).reshape(-1, 3),
                np.array([p.half for p in placed]).reshape(-1, 3),
            )
        groups = [self._groups[name] for name in self._placed]
        self.obstacles = Obstacles(
            [o for g in groups for o in g.objects],
            [owner for g in groups for owner in g.owners],
            np.concatenate([g.centres for g in groups]) if groups else np.zeros((0, 3)),
            np.concatenate([g.halves for g in groups]) if groups else np.zeros((0, 3)),
        )

    def _place_entity(self, name: str, index: int, entity: sapien.Entity) -> list[_Placed]:
        """An entity's pieces at its pose, placed anew only when it moved: a door's swing re-syncs its
        fridge, whose body (hundreds of pieces for a real fridge's hollow shell) stays where it was."""
        pose = entity.pose
        key = (*pose.p, *pose.q)
        cached = self._entity_cache.get((name, index))
        if cached is not None and cached[0] == key:
            return cached[1]
        pieces = self._pieces[name][index]
        if not pieces:
            placed: list[_Placed] = []
        else:
            # `_place`'s boxes for every piece at once: the same products (a stacked matmul), to the last bit.
            worlds = [pose * piece.local_pose for piece in pieces]
            frames = np.array([w.to_transformation_matrix() for w in worlds], dtype=np.float64)
            rotations, translations = frames[:, :3, :3], frames[:, :3, 3]
            local_centres, local_halves = self._local_boxes[(name, index)]
            centres = (rotations @ local_centres[:, :, None])[:, :, 0] + translations
            halves = (np.abs(rotations) @ local_halves[:, :, None])[:, :, 0]
            placed = [
                _Placed(fcl.CollisionObject(piece.geometry, w.p, w.q), c, h)
                for piece, w, c, h in zip(pieces, worlds, centres, halves, strict=True)
            ]
        self._entity_cache[(name, index)] = (key, placed)
        return placed

    def sync_object(self, name: str) -> None:
        """Re-sync an object and, for a fridge part, every segment of that fridge."""
        base = name.split(":")[0]
        self.sync([n for n in self.built.segments if n.split(":")[0] == base])

    def attach(self, food: str, grasp_in_object: sapien.Pose) -> None:
        """Hold `food`: it leaves the obstacles and moves with the gripper (`grasp_in_object` fixed)."""
        self.held = food
        self.sync([food])
        world_to_gripper = (self.built.actors[food].pose * grasp_in_object).inv()
        self._held = []
        for entity, pieces in zip(self.built.segments[food], self._pieces[food], strict=True):
            for piece in pieces:
                in_gripper = (world_to_gripper * entity.pose * piece.local_pose).to_transformation_matrix()
                self._held.append((piece, _place(piece, entity.pose).object, in_gripper))
        self._held_pieces = RigidPieces(
            [m for _, _, m in self._held],
            np.array([p.centre for p, _, _ in self._held]),
            np.array([p.half for p, _, _ in self._held]),
        )

    def detach(self) -> None:
        food, self.held = self.held, None
        self._held = []
        self._held_pieces = RigidPieces([], np.zeros((0, 3)), np.zeros((0, 3)))
        if food is not None:
            self.sync([food])

    # --- checks ---------------------------------------------------------------------------------------
    def _check_time(self) -> None:
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise OutOfTime

    def collisions(self, q: np.ndarray, ignore: tuple[str, ...] = (), ignore_held: bool = False) -> list[Collision]:
        """Every contact of the robot (and what it holds) at q (mplib order), grouped by scene object.

        Obstacles whose names start with an entry of `ignore` do not count; with `ignore_held`, contacts
        of the held object do not count either (it may touch its support while being lifted)."""
        self._check_time()
        self.robot.place(q)
        found = {(link, "self"): Collision(link, "self") for link in self.robot.self_contacts()}
        for link, owner in self.robot.contacts(self.obstacles):
            if not _ignored(owner, ignore):
                found[(link, owner)] = Collision(link, owner)
        if self.held is not None and not ignore_held:
            for collision in self._held_collisions(q):
                if not _ignored(collision.obstacle, ignore):
                    found[(collision.robot_link, collision.obstacle)] = collision
        self.log.touched.update(owner for _, owner in found if owner != "self")
        return list(found.values())

    def is_free(self, q: np.ndarray) -> bool:
        """`not self.collisions(q)`, logging the same objects as touched, for less: the held food's pairs are
        tested only for objects the robot does not already touch, and the robot's self pairs only where nothing
        else touches it. Motion planning asks this of nearly every configuration."""
        self._check_time()
        self.robot.place(q)
        owners = {owner for _, owner in self.robot.contacts(self.obstacles)}
        if self.held is not None:
            owners.update(c.obstacle for c in self._held_collisions(q, owners))
        if owners:
            self.log.touched.update(owners)
            return False
        return not self.robot.self_contacts()

    def body_collisions(self, q: np.ndarray, base_only: bool = False) -> list[str]:
        """Scene objects the robot's body (base, torso, head; not the arm) touches at q: a base sample
        that fails this needs no IK. With `base_only`, those the wheeled base alone touches."""
        self._check_time()
        self.robot.place(q)
        links = self._mobile_base if base_only else self._body
        owners = sorted({owner for _, owner in self.robot.contacts(self.obstacles, links)})
        self.log.touched.update(owners)
        return owners

    def object_collisions(self, name: str) -> list[str]:
        """Other scene objects that object `name` (e.g. a door being swung) intersects now.

        Parts of the same fridge are skipped: a door always touches its own body at the hinge."""
        self._check_time()
        family = name.split(":")[0]
        hits: set[str] = set()
        group = self._groups.get(name) if name in self._placed else None
        if group is None or not group.objects or not self.obstacles.objects:
            return []
        # Every (piece, obstacle) pair whose boxes meet, pieces in order, obstacles in order within each: the
        # order a loop over the pieces would test them in. A real door has ~60 pieces.
        close = obstacle_candidates(
            np.arange(len(group.objects)), group.centres, group.halves, self.obstacles.centres, self.obstacles.halves
        )
        owners, others = self.obstacles.owners, self.obstacles.objects
        for i, k in close.tolist():
            owner = owners[k]
            if owner.split(":")[0] == family or owner in hits:
                continue
            if collide(group.objects[i], others[k]):
                hits.add(owner)
        self.log.touched.update(hits)
        return sorted(hits)

    def _held_collisions(self, q: np.ndarray, known: set[str] | None = None) -> list[Collision]:
        """Contacts of the held food at q (the robot placed at q): pairs culled at the chain's gripper frame,
        the food's FCL shapes then placed, for the pairs left, where mplib's model puts the gripper. Objects
        in `known` are not tested (nor reported): `is_free` has found them already."""
        close = self._held_pieces.candidates(self.robot.link_frame(FETCH.end_effector), self.obstacles)
        if not len(close):
            return []
        gripper = self.end_effector_pose(q).to_transformation_matrix()
        hits: set[str] = set()
        skip = known if known is not None else set()
        placed = -1
        for p, k in close.tolist():
            _, obj, in_gripper = self._held[p]
            owner = self.obstacles.owners[k]
            if owner in hits or owner in skip:
                continue
            if p != placed:
                obj.set_transformation(pose_vector(sapien.Pose(gripper @ in_gripper)))
                placed = p
            if collide(obj, self.obstacles.objects[k]):
                hits.add(owner)
        return [Collision(f"held:{self.held}", owner) for owner in sorted(hits)]

    def _hand_model(self, q: np.ndarray) -> list[tuple[str, _Piece, fcl.CollisionObject]]:
        return _hand_model(self.planner, self.robot, q)

    def _hand_at(self, fingers: float) -> list[tuple[str, _Piece, fcl.CollisionObject]]:
        key = round(fingers * 1e4)
        if key not in self._hands:
            q = self._q0.copy()
            for name in FETCH.group("gripper"):
                q[self.index(name)] = key / 1e4
            self._hands[key] = self._hand_model(q)
        return self._hands[key]

    def _hand_points(self, fingers: float) -> np.ndarray:
        key = round(fingers * 1e4)
        if key not in self._hand_vertices:
            self._hand_vertices[key] = _vertices(self._hand_at(fingers))
        return self._hand_vertices[key]

    def hand_lowest(self, gripper: sapien.Pose, fingers: float = 0.0) -> float:
        """World height of the hand's lowest point were the gripper at `gripper` (fingers at `fingers`)."""
        m = gripper.to_transformation_matrix()
        return float((self._hand_points(fingers) @ m[2, :3] + m[2, 3]).min())

    def hand_collisions(
        self, gripper: sapien.Pose, ignore: tuple[str, ...] = (), held: bool = True, fingers: float = 0.0
    ) -> list[Collision]:
        """Contacts of the hand alone, its fingers at joint value `fingers` (and, with `held`, the food it
        holds) were the gripper at `gripper`.

        Any arm configuration putting the gripper there has these contacts too, so a grasp or placement
        that fails this check is rejected before IK, whatever the base and arm."""
        self._check_time()
        frame = gripper.to_transformation_matrix()
        key = round(fingers * 1e4)
        if key not in self._hand_pieces:
            hand = self._hand_at(fingers)
            locals_ = [piece.local_pose.to_transformation_matrix() for _, piece, _ in hand]
            members = [(link, obj, local) for (link, _, obj), local in zip(hand, locals_, strict=True)]
            pieces = RigidPieces(
                locals_, np.array([p.centre for _, p, _ in hand]), np.array([p.half for _, p, _ in hand])
            )
            self._hand_pieces[key] = (members, pieces)
        groups = [self._hand_pieces[key]]
        if held and self.held is not None:
            groups.append(([(f"held:{self.held}", obj, local) for _, obj, local in self._held], self._held_pieces))
        found: dict[tuple[str, str], Collision] = {}
        for members, pieces in groups:
            placed = -1
            for p, k in pieces.candidates(frame, self.obstacles):
                link, obj, local = members[p]
                owner = self.obstacles.owners[k]
                if (link, owner) in found or _ignored(owner, ignore):
                    continue
                if p != placed:
                    obj.set_transformation(pose_vector(sapien.Pose(frame @ local)))
                    placed = p
                if collide(obj, self.obstacles.objects[k]):
                    found[(link, owner)] = Collision(link, owner)
        self.log.touched.update(owner for _, owner in found)
        return list(found.values())

    def end_effector_pose(self, q: np.ndarray) -> sapien.Pose:
        model = self.planner.pinocchio_model
        model.compute_forward_kinematics(np.asarray(q, dtype=np.float64))
        pose = model.get_link_pose(self.planner.move_group_link_id)
        return sapien.Pose(pose[:3], pose[3:])
