"""How a loose object (food, a stapler) rests on a flat surface: the stable face of its collision hull.

A model's own frame need not be a resting orientation: a cucumber modelled as a prism lying on an edge,
or a scanned potato, tips or rolls once physics starts. The sampler places each such object on a stable
face of the convex hull of its collision pieces (the shapes PhysX simulates), centre of mass from the
pieces at uniform density, so the problem's initial poses are already at rest. Among the stable faces the
one needing the least tilt from the model frame is chosen, which keeps a model's intended 'up'.
"""

import math

import numpy as np
import trimesh

from pigi_sapien.assets.partnet import PartNetModel

Quat = tuple[float, float, float, float]  # w, x, y, z
IDENTITY: Quat = (1.0, 0.0, 0.0, 0.0)
TILT_TOLERANCE = math.radians(0.5)  # a face this close to flat already rests as modelled


def resting_rotation(model: PartNetModel) -> tuple[Quat, np.ndarray]:
    """The rotation (in the model frame) onto its least-tilted stable face, and the rotated points' bounds
    (2, 3) in model units: the object at rest, before any yaw."""
    # Each link's convex hull in the model frame: the shapes PhysX simulates are hulls of its parts.
    pieces = [model.links_mesh([link], {}).convex_hull for link in model.all_links() if model.link_meshes[link]]
    if not pieces:
        return IDENTITY, np.zeros((2, 3))
    points = np.concatenate([p.vertices for p in pieces])
    hull = trimesh.Trimesh(points).convex_hull
    volumes = np.array([abs(p.volume) for p in pieces])
    if volumes.sum() <= 0:
        return IDENTITY, np.stack([points.min(axis=0), points.max(axis=0)])
    centre = (np.array([p.center_mass for p in pieces]) * volumes[:, None]).sum(axis=0) / volumes.sum()
    transforms, probabilities = trimesh.poses.compute_stable_poses(hull, center_mass=centre, n_samples=1)
    best_tilt, best_down = math.inf, np.array([0.0, 0.0, -1.0])
    for transform, probability in zip(transforms, probabilities, strict=True):
        if probability <= 0:
            continue
        down = transform[:3, :3].T @ np.array([0.0, 0.0, -1.0])  # the model-frame direction that points down
        tilt = math.acos(float(np.clip(-down[2], -1.0, 1.0)))
        if tilt < best_tilt - 1e-9:
            best_tilt, best_down = tilt, down
    if best_tilt <= TILT_TOLERANCE or math.isinf(best_tilt):
        return IDENTITY, np.stack([points.min(axis=0), points.max(axis=0)])
    rotation = _rotation_between(best_down, np.array([0.0, 0.0, -1.0]))
    rotated = points @ rotation.T
    return _quat(rotation), np.stack([rotated.min(axis=0), rotated.max(axis=0)])


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector a to unit vector b (Rodrigues)."""
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    axis = np.cross(a, b)
    s, c = float(np.linalg.norm(axis)), float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        ortho = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        return trimesh.transformations.rotation_matrix(math.pi, ortho)[:3, :3]
    k = axis / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def _quat(r: np.ndarray) -> Quat:
    from transforms3d.quaternions import mat2quat

    w, x, y, z = (float(v) for v in mat2quat(r))
    return (w, x, y, z)
