"""FCL shapes with world-frame bounding boxes, for a box-culled narrow phase.

mplib 0.1.1's PlanningWorld runs FCL's narrow phase on every robot-link/obstacle pair and every enabled
self-collision pair (161 for Fetch), ~0.5 ms per configuration in our kitchens. Culling the pairs whose
axis-aligned bounding boxes are apart first gives the same contacts (tests/motion/test_collision_world.py
checks this against mplib on random configurations) for a fraction of the cost.

Boxes rather than spheres: a real fridge's hollow body is hundreds of thin wall pieces, whose bounding
spheres are as wide as the wall; with spheres, an arm reaching into one met ~70 pieces per check
(two_fridge_in_real), ~10 in a generated kitchen.
"""

from dataclasses import dataclass

import mplib
import numpy as np
import sapien
from mplib.pymp.collision_detection import fcl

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


def world_boxes(
    objects: list[fcl.CollisionObject], local_centres: np.ndarray, local_halves: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """World-frame boxes (centres, half-extents) bounding objects at their current transforms."""
    rotations = np.array([o.get_rotation() for o in objects])
    translations = np.array([o.get_translation() for o in objects])
    centres = np.einsum("nij,nj->ni", rotations, local_centres) + translations
    return centres, np.einsum("nij,nj->ni", np.abs(rotations), local_halves)


class RobotShapes:
    """The robot's collision shapes as mplib's model places them, with the self-collision pairs its SRDF leaves."""

    def __init__(self, robot: mplib.pymp.ArticulatedModel) -> None:
        self.robot = robot
        model = robot.get_fcl_model()
        self.objects: list[fcl.CollisionObject] = list(model.get_collision_objects())
        self.links: list[str] = list(model.get_collision_link_names())
        boxes = [local_box(o.get_collision_geometry()) for o in self.objects]
        self.local_centres = np.array([c for c, _ in boxes])
        self.local_halves = np.array([h for _, h in boxes])
        self.pairs = np.array(model.get_collision_pairs(), dtype=np.int64).reshape(-1, 2)

    def place(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Put the shapes at configuration q (full, mplib order); their world boxes (centres, halves)."""
        self.robot.set_qpos(np.asarray(q, dtype=np.float64), True)
        return world_boxes(self.objects, self.local_centres, self.local_halves)

    def self_contacts(self, boxes: tuple[np.ndarray, np.ndarray]) -> list[str]:
        """Links in collision with another link of the robot (at the last `place`)."""
        centres, halves = boxes
        a, b = self.pairs[:, 0], self.pairs[:, 1]
        close = overlap(centres[a], halves[a], centres[b], halves[b])
        return [self.links[i] for i, j in self.pairs[close] if collide(self.objects[i], self.objects[j])]

    def contacts(
        self, boxes: tuple[np.ndarray, np.ndarray], obstacles: Obstacles, only: np.ndarray | None = None
    ) -> list[tuple[str, str]]:
        """(link, obstacle owner) for every robot shape (or those where `only` is true) touching an
        obstacle (at the last `place`)."""
        centres, halves = boxes
        links = np.arange(len(self.objects)) if only is None else np.flatnonzero(only)
        if not obstacles.objects or not len(links):
            return []
        # Obstacles near the robot as a whole first: most of a kitchen is far from the arm.
        low = (centres[links] - halves[links]).min(axis=0)
        high = (centres[links] + halves[links]).max(axis=0)
        near = obstacles.near((low + high) / 2, (high - low) / 2)
        if not len(near):
            return []
        close = (
            np.abs(centres[links, None, :] - obstacles.centres[None, near, :])
            <= halves[links, None, :] + obstacles.halves[None, near, :]
        ).all(axis=2)
        return [
            (self.links[links[i]], obstacles.owners[near[k]])
            for i, k in zip(*np.nonzero(close), strict=True)
            if collide(self.objects[links[i]], obstacles.objects[near[k]])
        ]
