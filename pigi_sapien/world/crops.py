"""Segmented per-object crops, as PIGINet's image tokens use them.

Each object (a food item, a table, a fridge body, each fridge door separately) gets one square crop:
around its visible pixels, with every pixel that is not the object set to the background colour. An
object the camera cannot see gets a background-only crop at the place it would appear (the paper's
treatment of occlusion), so occluded objects look alike and the learner needs other cues.

A fridge's compartment (a space: air, not a body) gets the unmasked picture around where its box
appears: a shut door in front of it, or its inside when the door stands open, is what the crop shows.
"""

from dataclasses import dataclass

import numpy as np
import sapien
from PIL import Image

from pigi_sapien.world.builder import BuiltScene, to_sapien
from pigi_sapien.world.camera import Picture

BACKGROUND = (0, 0, 0)
PAD = 0.1


@dataclass(frozen=True)
class Crop:
    name: str
    image: np.ndarray  # S x S x 3 uint8
    visible_pixels: int
    window: tuple[int, int, int, int]  # u0, v0, u1, v1 in the scene picture


def shape_points(entity: sapien.Entity, local: bool = False) -> list[np.ndarray]:
    """The vertices of each of an entity's collision shapes (boxes as their corners), one array per shape,
    in the world frame or, with `local`, in the entity's own frame."""
    points = []
    for component in entity.components:
        if not isinstance(component, sapien.physx.PhysxRigidBaseComponent):
            continue
        for shape in component.get_collision_shapes():
            shape_pose = shape.get_local_pose().to_transformation_matrix()
            if isinstance(shape, sapien.physx.PhysxCollisionShapeConvexMesh):
                v = np.asarray(shape.get_vertices()) * np.asarray(shape.get_scale())
            elif isinstance(shape, sapien.physx.PhysxCollisionShapeBox):
                h = np.asarray(shape.get_half_size())
                v = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
            else:
                continue
            frame = shape_pose if local else entity.pose.to_transformation_matrix() @ shape_pose
            points.append(v @ frame[:3, :3].T + frame[:3, 3])
    return points


def visual_triangles(entity: sapien.Entity) -> np.ndarray:
    """The triangles (n, 3, 3) of an entity's visual meshes, in the world frame: the surface a camera (and
    a finger) meets, which a convex collision piece may cut inside by a few millimetres."""
    body = entity.find_component_by_type(sapien.render.RenderBodyComponent)
    if body is None:
        return np.zeros((0, 3, 3))
    pose = entity.pose.to_transformation_matrix()
    out = []
    for shape in body.render_shapes:
        frame = pose @ shape.local_pose.to_transformation_matrix()
        scale = np.asarray(shape.scale) if hasattr(shape, "scale") else np.ones(3)
        for part in shape.parts:
            v = (np.asarray(part.vertices, dtype=np.float64) * scale) @ frame[:3, :3].T + frame[:3, 3]
            out.append(v[np.asarray(part.triangles, dtype=np.int64)])
    return np.concatenate(out) if out else np.zeros((0, 3, 3))


def entity_points(entity: sapien.Entity, local: bool = False) -> np.ndarray:
    """Vertices of an entity's collision shapes (boxes as their corners), in the world frame or,
    with `local`, in the entity's own frame."""
    points = shape_points(entity, local)
    return np.concatenate(points) if points else np.zeros((0, 3))


def _square(u0: float, v0: float, u1: float, v1: float, w: int, h: int) -> tuple[int, int, int, int]:
    side = max(u1 - u0, v1 - v0) * (1 + 2 * PAD) + 4
    cu, cv = (u0 + u1) / 2, (v0 + v1) / 2
    a = [round(cu - side / 2), round(cv - side / 2), round(cu + side / 2), round(cv + side / 2)]
    a[0], a[1] = max(a[0], 0), max(a[1], 0)
    a[2], a[3] = min(a[2], w), min(a[3], h)
    if a[2] <= a[0] or a[3] <= a[1]:
        return (0, 0, w, h)
    return (a[0], a[1], a[2], a[3])


def object_crops(built: BuiltScene, picture: Picture, size: int) -> list[Crop]:
    h, w = picture.segmentation.shape
    crops = []
    for name, entities in built.segments.items():
        ids = [e.per_scene_id for e in entities]
        mask = np.isin(picture.segmentation, ids)
        count = int(mask.sum())
        if count:
            vs, us = np.nonzero(mask)
            window = _square(us.min(), vs.min(), us.max() + 1, vs.max() + 1, w, h)
        else:
            pts = np.concatenate([entity_points(e) for e in entities])
            uv = picture.project(pts) if len(pts) else np.zeros((0, 2))
            uv = uv[~np.isnan(uv).any(axis=1)]
            if len(uv):
                (u0, v0), (u1, v1) = uv.min(axis=0), uv.max(axis=0)
                window = _square(float(u0), float(v0), float(u1), float(v1), w, h)
            else:
                window = (0, 0, w, h)
        u0, v0, u1, v1 = window
        patch = np.where(mask[v0:v1, u0:u1, None], picture.rgb[v0:v1, u0:u1], np.array(BACKGROUND, np.uint8))
        image = np.asarray(Image.fromarray(patch.astype(np.uint8)).resize((size, size), Image.Resampling.BILINEAR))
        crops.append(Crop(name, image, count, window))
    return crops


def space_crops(built: BuiltScene, picture: Picture, size: int) -> list[Crop]:
    """One crop per fridge compartment (`fridge1:space2`), unmasked, around its box's projection."""
    from pigi_sapien.world.framing import box_corners
    from pigi_sapien.world.sampler import object_geometry

    h, w = picture.segmentation.shape
    crops = []
    for obj in built.spec.objects:
        if obj.kind != "fridge":
            continue
        fridge_ids = [e.per_scene_id for n, v in built.segments.items() if n.split(":")[0] == obj.name for e in v]
        root = to_sapien(obj.pose).to_transformation_matrix()
        for space in object_geometry(obj).spaces:
            corners = box_corners(np.array(space.box.lo), np.array(space.box.hi)) @ root[:3, :3].T + root[:3, 3]
            uv = picture.project(corners)
            uv = uv[~np.isnan(uv).any(axis=1)]
            window = (0, 0, w, h)
            if len(uv):
                (u0, v0), (u1, v1) = uv.min(axis=0), uv.max(axis=0)
                window = _square(float(u0), float(v0), float(u1), float(v1), w, h)
            u0, v0, u1, v1 = window
            patch = picture.rgb[v0:v1, u0:u1].astype(np.uint8)
            image = np.asarray(Image.fromarray(patch).resize((size, size), Image.Resampling.BILINEAR))
            shown = int(np.isin(picture.segmentation[v0:v1, u0:u1], fridge_ids).sum())  # the fridge's pixels there
            crops.append(Crop(f"{obj.name}:{space.name}", image, shown, window))
    return crops


def segmentation_image(built: BuiltScene, picture: Picture) -> np.ndarray:
    """A colour per object (doors apart from their fridge), for people to look at."""
    rng = np.random.default_rng(0)
    out = np.zeros((*picture.segmentation.shape, 3), np.uint8)
    for _name, entities in sorted(built.segments.items()):
        colour = rng.integers(40, 256, 3).astype(np.uint8)
        out[np.isin(picture.segmentation, [e.per_scene_id for e in entities])] = colour
    return out
