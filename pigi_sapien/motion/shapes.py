"""FCL shapes with world-frame bounding boxes, for a box-culled narrow phase.

mplib 0.1.1's PlanningWorld runs FCL's narrow phase on every robot-link/obstacle pair and every enabled
self-collision pair (161 for Fetch), ~0.5 ms per configuration in our kitchens. Culling the pairs whose
axis-aligned bounding boxes are apart first gives the same contacts (tests/motion/test_collision_world.py
checks this against mplib on random configurations) for a fraction of the cost. The boxes come from a
compiled forward kinematics (`robot_chain.py`) and are tested by compiled loops (`box_cull.py`): in numpy,
reading the shapes' poses back and testing their boxes was ~80 % of a check's time, per-call overhead on
arrays of a few rows (`scripts/bench_collisions.py` splits a check's time).

Boxes rather than spheres: a real fridge's hollow body is hundreds of thin wall pieces, whose bounding
spheres are as wide as the wall; with spheres, an arm reaching into one met ~70 pieces per check
(two_fridge_in_real), ~10 in a generated kitchen.
"""

from dataclasses import dataclass
from pathlib import Path

import mplib
import numpy as np
import sapien
from mplib.pymp.collision_detection import fcl

from pigi_sapien.motion.box_cull import obstacle_candidates, self_candidates, shape_boxes
from pigi_sapien.motion.robot_chain import link_frames, load_chain

REQUEST = fcl.CollisionRequest()


def collide(a: fcl.CollisionObject, b: fcl.CollisionObject) -> bool:
    return bool(fcl.collide(a, b, REQUEST).is_collision())


# Added to every half-extent, so that shapes that only touch are still handed to the narrow phase.
PAD = 1e-6


def local_box(geometry: fcl.CollisionGeometry) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half-extents, in the geometry's frame, of the axis-aligned box bounding it."""
    if isinstance(geometry, fcl.Box):
        return np.zeros(3), np.asarray(geometry.side, dtype=np.float64) / 2 + PAD
    vertices = np.asarray(geometry.get_vertices(), dtype=np.float64)  # type: ignore[attr-defined]  # Convex
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    return (low + high) / 2, (high - low) / 2 + PAD


def world_box(
    rotation: np.ndarray, translation: np.ndarray, centre: np.ndarray, half: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The world axis-aligned box bounding a local box (centre, half-extents) at a rigid transform."""
    return rotation @ centre + translation, np.abs(rotation) @ half


def overlap(centres: np.ndarray, halves: np.ndarray, centre: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Which of the boxes (n, 3), (n, 3) meet the box (centre, half)."""
    # ndarray methods, not np.all: the checks call this ~4 times each, where numpy's Python-level
    # reduction wrappers cost more than the arithmetic.
    return (np.abs(centres - centre) <= halves + half).all(axis=-1)


def pose_vector(pose: sapien.Pose) -> np.ndarray:
    """[x, y, z, qw, qx, qy, qz], the form fcl's set_transformation takes."""
    return np.asarray([*pose.p, *pose.q], dtype=np.float64)


@dataclass
class Obstacles:
    """Scene shapes: FCL objects, their owners' names and world-frame bounding boxes."""

    objects: list[fcl.CollisionObject]
    owners: list[str]
    centres: np.ndarray  # (n, 3)
    halves: np.ndarray  # (n, 3) half-extents

    @staticmethod
    def empty() -> "Obstacles":
        return Obstacles([], [], np.zeros((0, 3)), np.zeros((0, 3)))

    def near(self, centre: np.ndarray, half: np.ndarray) -> np.ndarray:
        """Indices of shapes whose boxes meet the given box."""
        return overlap(self.centres, self.halves, centre, half).nonzero()[0]


class RobotShapes:
    """The robot's collision shapes as mplib's model places them, with the self-collision pairs its SRDF leaves.

    Their boxes come from the URDF's chain (`robot_chain.py`) and the pair tests from `box_cull.py`, both
    compiled; FCL's narrow phase runs on the shapes mplib places, for the pairs those tests leave."""

    def __init__(self, robot: mplib.pymp.ArticulatedModel, urdf: Path) -> None:
        self.robot = robot
        model = robot.get_fcl_model()
        # Where mplib last placed them, which may be an earlier configuration: read them through `placed_objects()`.
        self.objects: list[fcl.CollisionObject] = list(model.get_collision_objects())
        self.links: list[str] = list(model.get_collision_link_names())
        boxes = [local_box(o.get_collision_geometry()) for o in self.objects]
        self.local_centres = np.array([c for c, _ in boxes]).reshape(-1, 3)
        self.local_halves = np.array([h for _, h in boxes]).reshape(-1, 3)
        self.pairs = np.array(model.get_collision_pairs(), dtype=np.int64).reshape(-1, 2)
        self.chain = load_chain(urdf, list(robot.get_user_joint_names()))
        self._link_index = {name: i for i, name in enumerate(self.chain.names)}
        self._shape_links = np.array([self._link_index[link] for link in self.links], dtype=np.int64)
        base = np.asarray(robot.get_base_pose(), dtype=np.float64)
        self._base = sapien.Pose(base[:3], base[3:]).to_transformation_matrix().astype(np.float64)
        self._frames = np.empty((len(self.chain.names), 4, 4))
        # Each shape's pose in its link's frame, from one placement (mplib's collision origins).
        q0 = np.zeros(len(robot.get_user_joint_names()))
        self.robot.set_qpos(q0, True)
        self._link_frames(q0)
        self._offsets = np.array(
            [
                np.linalg.inv(self._frames[link]) @ _matrix(o.get_rotation(), o.get_translation())
                for link, o in zip(self._shape_links, self.objects, strict=True)
            ]
        ).reshape(-1, 4, 4)
        self._q, self._placed = q0, True
        self.rotations = np.empty((len(self.objects), 3, 3))
        self.centres = np.empty((len(self.objects), 3))
        self.halves = np.empty((len(self.objects), 3))
        self._all = np.arange(len(self.objects), dtype=np.int64)
        self._shapes = (self._shape_links, self._offsets, self.local_centres, self.local_halves)

    def link_frame(self, link: str) -> np.ndarray:
        """The world frame of `link` at the last `place` (4 x 4), from the chain: for culling only."""
        return self._frames[self._link_index[link]]

    def _link_frames(self, q: np.ndarray) -> None:
        c = self.chain
        link_frames(q, self._base, c.parents, c.kinds, c.joints, c.axes, c.origins, self._frames)

    def place(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Put the shapes at configuration q (full, mplib order); their world boxes (centres, halves).

        mplib's model places the FCL objects only when a narrow-phase test first needs them (`placed_objects`):
        a check whose boxes meet nothing costs no `set_qpos`."""
        self._q = np.array(q, dtype=np.float64)  # a copy: callers reuse their arrays
        self._placed = False
        self._link_frames(self._q)
        shape_boxes(self._frames, *self._shapes, self.rotations, self.centres, self.halves)
        return self.centres, self.halves

    def placed_objects(self) -> list[fcl.CollisionObject]:
        """The FCL objects, placed by mplib's model at the last `place`'s configuration."""
        if not self._placed:
            self.robot.set_qpos(self._q, True)
            self._placed = True
        return self.objects

    def self_contacts(self) -> list[str]:
        """Links in collision with another link of the robot (at the last `place`), each once, in the order
        of the first pair (link, other) touching."""
        close = self_candidates(self.pairs, self.centres, self.halves).tolist()
        if not close:
            return []
        objects, links, collide_, request = self.placed_objects(), self.links, fcl.collide, REQUEST
        found: dict[str, None] = {}
        for i, j in close:
            if links[i] not in found and collide_(objects[i], objects[j], request).is_collision():
                found[links[i]] = None
        return list(found)

    def contacts(self, obstacles: Obstacles, only: np.ndarray | None = None) -> list[tuple[str, str]]:
        """(link, obstacle owner) for every robot link (or those of the shapes where `only` is true) touching
        an obstacle (at the last `place`), each pair once, in the order of the first shape pair touching."""
        shapes = self._all if only is None else np.flatnonzero(only)
        if not obstacles.objects or not len(shapes):
            return []
        close = obstacle_candidates(shapes, self.centres, self.halves, obstacles.centres, obstacles.halves).tolist()
        if not close:
            return []
        objects, links, owners, others = self.placed_objects(), self.links, obstacles.owners, obstacles.objects
        collide_, request = fcl.collide, REQUEST
        found: dict[tuple[str, str], None] = {}
        for i, k in close:
            key = (links[i], owners[k])
            # A pair already in contact needs no more of its shapes' tests.
            if key not in found and collide_(objects[i], others[k], request).is_collision():
                found[key] = None
        return list(found)


class RigidPieces:
    """Shapes fixed to one frame (the hand's, or held food's, in the gripper frame), culled against obstacles
    with the compiled box tests."""

    def __init__(self, local_poses: list[np.ndarray], local_centres: np.ndarray, local_halves: np.ndarray) -> None:
        n = len(local_poses)
        self.local_poses = np.array(local_poses, dtype=np.float64).reshape(n, 4, 4)
        self.local_centres = np.asarray(local_centres, dtype=np.float64).reshape(n, 3)
        self.local_halves = np.asarray(local_halves, dtype=np.float64).reshape(n, 3)
        self._index = np.arange(n, dtype=np.int64)
        self._links = np.zeros(n, dtype=np.int64)
        self._rotations, self._centres, self._halves = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3))

    def candidates(self, frame: np.ndarray, obstacles: Obstacles) -> np.ndarray:
        """(piece, obstacle) index pairs whose boxes meet, the pieces' frame at `frame` (4 x 4): in order."""
        if not len(self._index) or not obstacles.objects:
            return np.zeros((0, 2), dtype=np.int64)
        frames = np.asarray(frame, dtype=np.float64).reshape(1, 4, 4)
        shape_boxes(
            frames, self._links, self.local_poses, self.local_centres, self.local_halves,
            self._rotations, self._centres, self._halves,
        )  # fmt: skip
        return obstacle_candidates(self._index, self._centres, self._halves, obstacles.centres, obstacles.halves)


def _matrix(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rotation, translation
    return m
