"""FCL shapes with bounding spheres, for a sphere-culled narrow phase.

mplib 0.1.1's PlanningWorld runs FCL's narrow phase on every robot-link/obstacle pair and every enabled
self-collision pair (161 for Fetch), ~0.5 ms per configuration in our kitchens. Culling the pairs whose
bounding spheres are apart first gives the same contacts (tests/motion/test_collision_world.py checks
this against mplib on random configurations) in ~0.18 ms.
"""

from dataclasses import dataclass

import mplib
import numpy as np
import sapien
from mplib.pymp.collision_detection import fcl

REQUEST = fcl.CollisionRequest()


def collide(a: fcl.CollisionObject, b: fcl.CollisionObject) -> bool:
    return bool(fcl.collide(a, b, REQUEST).is_collision())


def local_sphere(geometry: fcl.CollisionGeometry) -> tuple[np.ndarray, float]:
    """Centre (in the geometry's frame) and radius of a sphere bounding the geometry."""
    geometry.computeLocalAABB()
    return np.asarray(geometry.aabb_center, dtype=np.float64), float(geometry.aabb_radius)


def pose_vector(pose: sapien.Pose) -> np.ndarray:
    """[x, y, z, qw, qx, qy, qz], the form fcl's set_transformation takes."""
    return np.asarray([*pose.p, *pose.q], dtype=np.float64)


@dataclass
class Obstacles:
    """Scene shapes: FCL objects, their owners' names and world-frame bounding spheres."""

    objects: list[fcl.CollisionObject]
    owners: list[str]
    centres: np.ndarray  # (n, 3)
    radii: np.ndarray  # (n,)

    @staticmethod
    def empty() -> "Obstacles":
        return Obstacles([], [], np.zeros((0, 3)), np.zeros(0))

    def near(self, centre: np.ndarray, radius: float) -> np.ndarray:
        """Indices of shapes whose spheres meet the given sphere."""
        if not self.objects:
            return np.zeros(0, dtype=np.int64)
        return np.flatnonzero(np.linalg.norm(self.centres - centre, axis=1) < self.radii + radius)


def world_spheres(objects: list[fcl.CollisionObject], local_centres: np.ndarray) -> np.ndarray:
    """World-frame centres of the bounding spheres of objects at their current transforms."""
    return np.array([o.get_rotation() @ c + o.get_translation() for o, c in zip(objects, local_centres, strict=True)])


class RobotShapes:
    """The robot's collision shapes as mplib's model places them, with the self-collision pairs its SRDF leaves."""

    def __init__(self, robot: mplib.pymp.ArticulatedModel) -> None:
        self.robot = robot
        model = robot.get_fcl_model()
        self.objects: list[fcl.CollisionObject] = list(model.get_collision_objects())
        self.links: list[str] = list(model.get_collision_link_names())
        spheres = [local_sphere(o.get_collision_geometry()) for o in self.objects]
        self.local_centres = np.array([c for c, _ in spheres])
        self.radii = np.array([r for _, r in spheres])
        self.pairs = np.array(model.get_collision_pairs(), dtype=np.int64).reshape(-1, 2)

    def place(self, q: np.ndarray) -> np.ndarray:
        """Put the shapes at configuration q (full, mplib order); their world sphere centres."""
        self.robot.set_qpos(np.asarray(q, dtype=np.float64), True)
        return world_spheres(self.objects, self.local_centres)

    def self_contacts(self, centres: np.ndarray) -> list[str]:
        """Links in collision with another link of the robot (at the last `place`)."""
        a, b = self.pairs[:, 0], self.pairs[:, 1]
        close = np.linalg.norm(centres[a] - centres[b], axis=1) < self.radii[a] + self.radii[b]
        return [self.links[i] for i, j in self.pairs[close] if collide(self.objects[i], self.objects[j])]

    def contacts(
        self, centres: np.ndarray, obstacles: Obstacles, only: np.ndarray | None = None
    ) -> list[tuple[str, str]]:
        """(link, obstacle owner) for every robot shape (or those where `only` is true) touching an
        obstacle (at the last `place`)."""
        if not obstacles.objects:
            return []
        gaps = np.linalg.norm(centres[:, None, :] - obstacles.centres[None, :, :], axis=2)
        close = gaps < self.radii[:, None] + obstacles.radii[None, :]
        if only is not None:
            close &= only[:, None]
        return [
            (self.links[i], obstacles.owners[k])
            for i, k in zip(*np.nonzero(close), strict=True)
            if collide(self.objects[i], obstacles.objects[k])
        ]
