"""Derived geometry of one model: scale, doors with handle points, interior spaces, support surfaces.

Everything is derived from meshes and joint axes (not from per-dataset conventions: a PartNet fridge's
root joint rotates the whole model), and expressed in the model's root frame, already scaled to metres.
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import trimesh

from pigi_sapien.assets.fridge_size import class_of_height, classify, roomier
from pigi_sapien.assets.handles import HandleFinding, find_handle
from pigi_sapien.assets.kinds import DEFAULT_SIZE, SizeRule, kind_of
from pigi_sapien.assets.partnet import PartNetModel
from pigi_sapien.assets.resting import resting_rotation
from pigi_sapien.assets.seams import overlapping_links
from pigi_sapien.assets.spaces import find_compartments, placed_pieces
from pigi_sapien.errors import AssetError

Vec3 = tuple[float, float, float]


def _vec(v: np.ndarray) -> Vec3:
    return (float(v[0]), float(v[1]), float(v[2]))


@dataclass(frozen=True)
class Box:
    lo: Vec3
    hi: Vec3

    @property
    def size(self) -> np.ndarray:
        return np.array(self.hi) - np.array(self.lo)

    @property
    def center(self) -> np.ndarray:
        return (np.array(self.hi) + np.array(self.lo)) / 2

    def iou(self, other: "Box") -> float:
        lo = np.maximum(self.lo, other.lo)
        hi = np.minimum(self.hi, other.hi)
        inter = float(np.prod(np.clip(hi - lo, 0, None)))
        union = float(np.prod(self.size) + np.prod(other.size)) - inter
        return inter / union if union > 0 else 0.0


@dataclass(frozen=True)
class Door:
    name: str  # "door1", "door2", ... in hinge order along the front
    link: str
    joint: str
    hinge_point: Vec3
    hinge_axis: Vec3
    lower: float
    upper: float
    closed: float  # the joint value at which the door is shut
    open_sign: int  # +1 if increasing the joint value swings the door outward
    handle: Vec3  # grasp point on the handle, door closed
    handle_part: str = ""  # the mesh part that is the handle; "" when it has none a gripper could hold
    handle_note: str = ""  # how the handle was found, or why there is none (`assets/handles.py`)
    handle_box: Box | None = None  # across the door: what the handle covers; along it: surface to top

    @property
    def open_limit(self) -> float:
        return self.upper if self.open_sign > 0 else self.lower

    def handle_lever(self) -> np.ndarray:
        """The handle's offset from the hinge axis, square to it (model frame, door shut): its length is the
        handle's distance from the hinge, its direction points from the hinge towards the free edge."""
        out = np.array(self.handle) - np.array(self.hinge_point)
        axis = np.array(self.hinge_axis)
        return np.asarray(out - (out @ axis) * axis)


PLACE_MARGIN = 0.01  # metres a placed object keeps from a space's walls
HEADROOM = 0.02  # metres a placed object keeps under a space's top


@dataclass(frozen=True)
class Space:
    """An interior volume where objects can be contained (a fridge compartment)."""

    name: str
    link: str
    box: Box
    doors: tuple[str, ...]  # doors in front of it
    opening: float = 0.0  # metres: the tallest clear way in through its front (a lip or panel lowers it)

    @property
    def reach_height(self) -> float:
        """How tall a hand may be to reach in and set something down: the space's height or its opening."""
        return min(float(self.box.size[2]), self.opening)

    def holds(self, size: np.ndarray) -> bool:
        """Whether an object of this size (metres, upright) fits inside, at any yaw, with the margins a
        placement keeps: PLACE_MARGIN from the walls, HEADROOM under the top."""
        footprint = float(np.hypot(size[0], size[1])) + 2 * PLACE_MARGIN
        return bool(np.all(self.box.size[:2] > footprint) and size[2] <= self.box.size[2] - HEADROOM)


@dataclass(frozen=True)
class Surface:
    """A horizontal rectangle objects can rest on; `space` names the space it floors, if any."""

    name: str
    link: str
    lo: tuple[float, float]
    hi: tuple[float, float]
    z: float
    space: str | None = None


@dataclass(frozen=True)
class ModelGeometry:
    category: str
    kind: str
    model_id: str
    scale: float
    bounds: Box  # closed configuration
    front: Vec3 | None  # outward direction of the doors, snapped to a horizontal axis
    doors: tuple[Door, ...]
    spaces: tuple[Space, ...]
    surfaces: tuple[Surface, ...]
    body_links: tuple[str, ...]  # links that hold spaces (hollow: decomposed into many pieces)
    # Loose objects (food, staplers, bottles): the model-frame rotation onto a stable face of the collision
    # hull, and the bounds of the model so rotated (`assets/resting.py`). Identity for fixed models.
    rest: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    rest_bounds: Box | None = None
    # Each door link's outward normal in its own frame: its collision pieces follow its relief.
    door_normals: tuple[tuple[str, Vec3], ...] = ()
    fridge_class: str = ""  # fridges: "mini" (stands on a table) or "full" (on the floor), `assets/fridge_size.py`
    # Links of two doors whose collision pieces overlap when shut: they ignore each other (`assets/seams.py`).
    seams: tuple[tuple[str, str], ...] = ()
    # Fridges: each level of a cavity that holds no compartment, or why no cavity is enclosed (`spaces.py`).
    space_notes: tuple[str, ...] = ()


def compute_scale(bounds_size: np.ndarray, rule: SizeRule) -> float:
    if rule.measure == "none":
        return 1.0
    measure = float(bounds_size[2]) if rule.measure == "height" else float(max(bounds_size))
    if measure <= 0:
        raise AssetError("model has a degenerate bounding box")
    return rule.target / measure


def _closed_value(lower: float, upper: float) -> float:
    return min(max(0.0, lower), upper)


def _door_links(model: PartNetModel) -> list[str]:
    doors = []
    for link in model.all_links():
        joint = model.urdf.parent_joint(link)
        if joint is None or joint.type not in ("revolute", "continuous"):
            continue
        label = model.semantics.get(link)
        if label is not None and "door" in label.label:
            doors.append(link)
    return doors


def rigid_group(model: PartNetModel, link: str) -> list[str]:
    """A link and every link attached to it through fixed joints (e.g. a door's separate handle link)."""
    group = [link]
    for joint in model.urdf.joints:
        if joint.parent in group and joint.type == "fixed":
            group.append(joint.child)
    return [g for g in group if model.link_meshes[g]]


def _closed_doors(model: PartNetModel, door_links: list[str], q0: dict[str, float]) -> dict[str, float]:
    """The joint value at which each door is shut: the one that makes the model's bounding box smallest.

    Most PartNet-Mobility doors are shut at 0, but not all (Fridge/10905 is not), so measure it.
    """
    q = dict(q0)
    body = [link for link in model.all_links() if link not in {g for d in door_links for g in rigid_group(model, d)}]
    body_bounds = model.links_mesh(body, q).bounds
    for link in door_links:
        joint = model.urdf.parent_joint(link)
        assert joint is not None
        group_mesh = model.links_mesh(rigid_group(model, link), {})
        pose0 = model.urdf.link_poses({**q, joint.name: 0.0})[link]
        best, best_volume = q[joint.name], math.inf
        for value in np.linspace(joint.lower, joint.upper, 33):
            pose = model.urdf.link_poses({**q, joint.name: float(value)})[link]
            # Move the door mesh from its q=0 placement to this joint value.
            moved = group_mesh.vertices @ (pose @ np.linalg.inv(pose0))[:3, :3].T
            moved += (pose @ np.linalg.inv(pose0))[:3, 3]
            lo = np.minimum(body_bounds[0], moved.min(axis=0))
            hi = np.maximum(body_bounds[1], moved.max(axis=0))
            volume = float(np.prod(hi - lo))
            if volume < best_volume - 1e-9:
                best, best_volume = float(value), volume
        q[joint.name] = best
    return q


def _snap_horizontal(v: np.ndarray) -> np.ndarray:
    axis = int(np.argmax(np.abs(v[:2])))
    out = np.zeros(3)
    out[axis] = math.copysign(1.0, v[axis])
    return out


def _front(model: PartNetModel, body: trimesh.Trimesh, qclosed: dict[str, float]) -> np.ndarray | None:
    """The doors' outward direction: from the body's centre to the doors', snapped to a horizontal axis."""
    door_links = _door_links(model)
    if not door_links:
        return None
    centres = [model.links_mesh(rigid_group(model, link), qclosed).bounds.mean(axis=0) for link in door_links]
    return _snap_horizontal(np.mean(centres, axis=0) - body.bounds.mean(axis=0))


def _doors(model: PartNetModel, qclosed: dict[str, float], front: np.ndarray, scale: float) -> list[Door]:
    door_links = _door_links(model)
    poses = model.urdf.link_poses(qclosed)
    door_meshes = {link: model.links_mesh(rigid_group(model, link), qclosed) for link in door_links}
    doors = []
    for link in door_links:
        joint = model.urdf.parent_joint(link)
        assert joint is not None
        frame = poses[joint.parent] @ joint.origin.matrix()
        hinge_point = frame[:3, 3]
        hinge_axis = frame[:3, :3] @ np.array(joint.axis)
        hinge_axis /= np.linalg.norm(hinge_axis)
        closed = qclosed[joint.name]
        handle = _handle(model, link, qclosed, hinge_point, hinge_axis, front, scale)
        # Which way is outward: the direction in which a small swing moves the door's centroid forward.
        centroid = door_meshes[link].bounds.mean(axis=0)
        best_sign, best_gain = 1, -math.inf
        for sign in (1, -1):
            q = closed + sign * 0.3
            if not joint.lower - 1e-6 <= q <= joint.upper + 1e-6:
                continue
            moved = model.links_mesh(rigid_group(model, link), {**qclosed, joint.name: q}).bounds.mean(axis=0)
            gain = float(np.dot(moved - centroid, front))
            if gain > best_gain:
                best_sign, best_gain = sign, gain
        doors.append(
            Door(
                "",
                link,
                joint.name,
                _vec(hinge_point),
                _vec(hinge_axis),
                joint.lower,
                joint.upper,
                closed,
                best_sign,
                _vec(handle.point),
                handle.part,
                handle.note,
                Box(_vec(handle.lo), _vec(handle.hi)),
            )
        )
    # Name doors in order along the front, so door1 is the leftmost seen from outside.
    lateral = np.cross(np.array([0.0, 0.0, 1.0]), front)
    order = sorted(doors, key=lambda d: (-float(np.dot(d.handle, lateral)), -d.handle[2]))
    return [dataclasses.replace(d, name=f"door{i + 1}") for i, d in enumerate(order)]


def _handle(
    model: PartNetModel,
    link: str,
    qclosed: dict[str, float],
    hinge_point: np.ndarray,
    hinge_axis: np.ndarray,
    front: np.ndarray,
    scale: float,
) -> HandleFinding:
    poses = model.urdf.link_poses(qclosed)
    labels = model.link_labels
    parts = [
        (_part_name(name, g, labels.get(g, "")), m.copy().apply_transform(poses[g]))
        for g in rigid_group(model, link)
        for name, m in model.link_meshes[g]
    ]
    return find_handle(parts, hinge_point, hinge_axis, front, scale)


def _part_name(name: str, link: str, label: str) -> str:
    """A mesh's part name, marked as a handle when its link is one (a handle link fixed to the door, its
    meshes unnamed or named otherwise): `handles.find_handle` looks for "handle" in part names."""
    if "handle" in label and "handle" not in name.lower():
        return f"handle ({link}{': ' + name if name else ''})"
    return name


def door_normals(
    model: PartNetModel, doors: list[Door], qclosed: dict[str, float], front: np.ndarray
) -> tuple[tuple[str, Vec3], ...]:
    """The outward normal of each door's links (the door and parts fixed to it), in each link's frame."""
    poses = model.urdf.link_poses(qclosed)
    return tuple((g, _vec(poses[g][:3, :3].T @ front)) for d in doors for g in rigid_group(model, d.link))


def _spaces(
    model: PartNetModel,
    body_links: list[str],
    doors: list[Door],
    qclosed: dict[str, float],
    front: np.ndarray,
    scale: float,
) -> tuple[list[Space], list[str]]:
    """One space per compartment that the body's and the shut doors' collision pieces enclose, and a line
    for each level that holds none saying why."""
    normals = dict(door_normals(model, doors, qclosed, front))
    body, door_pieces = _shut_pieces(model, body_links, doors, qclosed, scale, normals)
    notes: list[str] = []
    found = find_compartments(body, door_pieces, front, scale, notes)
    spaces = [
        Space(f"space{i + 1}", body_links[0], Box(_vec(c.lo), _vec(c.hi)), c.doors, c.opening)
        for i, c in enumerate(found)
    ]
    return spaces, notes


Pieces = list[trimesh.Trimesh]


def _shut_pieces(
    model: PartNetModel,
    body_links: list[str],
    doors: list[Door],
    qclosed: dict[str, float],
    scale: float,
    normals: dict[str, Vec3],
) -> tuple[Pieces, dict[str, Pieces]]:
    poses = model.urdf.link_poses(qclosed)
    body = placed_pieces(model, body_links, poses, True, scale, normals)
    door_pieces = {
        d.name: placed_pieces(model, rigid_group(model, d.link), poses, False, scale, normals) for d in doors
    }
    return body, door_pieces


def _seams(
    model: PartNetModel, doors: list[Door], qclosed: dict[str, float], scale: float, normals: dict[str, Vec3]
) -> tuple[tuple[str, str], ...]:
    poses = model.urdf.link_poses(qclosed)
    pieces = {
        d.name: {g: placed_pieces(model, [g], poses, False, scale, normals) for g in rigid_group(model, d.link)}
        for d in doors
    }
    return overlapping_links(pieces, scale)


def shut_pieces(model: PartNetModel, geometry: "ModelGeometry") -> tuple[Pieces, dict[str, Pieces]]:
    """The collision pieces of a fridge's body and of each door, shut, in the model's root frame (model
    units), exactly as the simulation builds them: what its compartments were found in."""
    closed = {j.name: 0.0 for j in model.urdf.joints if j.movable}
    closed.update({d.joint: d.closed for d in geometry.doors})
    return _shut_pieces(
        model, list(geometry.body_links), list(geometry.doors), closed, geometry.scale, dict(geometry.door_normals)
    )


def _top_surfaces(model: PartNetModel, links: list[str], qclosed: dict[str, float]) -> list[Surface]:
    """Horizontal tops found by casting a grid of rays straight down onto the model."""
    mesh = model.links_mesh(links, qclosed)
    lo, hi = mesh.bounds
    n = 24
    xs = np.linspace(lo[0], hi[0], n + 2)[1:-1]
    ys = np.linspace(lo[1], hi[1], n + 2)[1:-1]
    grid = np.array([(x, y, hi[2] + 0.01 * (hi[2] - lo[2]) + 1e-3) for x in xs for y in ys])
    intersector = trimesh.ray.ray_triangle.RayMeshIntersector(mesh)
    locations, index_ray, index_tri = intersector.intersects_location(
        grid, np.tile([0.0, 0.0, -1.0], (len(grid), 1)), multiple_hits=True
    )
    top = np.full(len(grid), -math.inf)
    top_tri = np.full(len(grid), -1)
    for loc, ray, tri in zip(locations, index_ray, index_tri, strict=True):
        if loc[2] > top[ray]:
            top[ray], top_tri[ray] = loc[2], tri
    hit = top_tri >= 0
    if not hit.any():
        return []
    flat = np.zeros(len(grid), dtype=bool)
    flat[hit] = np.abs(mesh.face_normals[top_tri[hit]][:, 2]) > 0.97
    zmax = top[flat].max() if flat.any() else -math.inf
    # The top surface: flat hits within 5 mm of the highest flat hit.
    sel = flat & (top > zmax - 0.005 * max(1.0, hi[2] - lo[2]) - 1e-3)
    if sel.sum() < 4:
        return []
    pts = grid[sel][:, :2]
    step = np.array([xs[1] - xs[0], ys[1] - ys[0]]) / 2
    plo, phi = pts.min(axis=0) - step, pts.max(axis=0) + step
    plo, phi = np.maximum(plo, lo[:2]), np.minimum(phi, hi[:2])
    return [Surface("top", links[0], (float(plo[0]), float(plo[1])), (float(phi[0]), float(phi[1])), float(zmax))]


def _scaled(obj: object, s: float) -> object:
    """Scale every length in a geometry record (angles, names and directions stay)."""
    if isinstance(obj, Box):
        return Box(_vec(np.array(obj.lo) * s), _vec(np.array(obj.hi) * s))
    if isinstance(obj, Door):
        return Door(
            obj.name,
            obj.link,
            obj.joint,
            _vec(np.array(obj.hinge_point) * s),
            obj.hinge_axis,
            obj.lower,
            obj.upper,
            obj.closed,
            obj.open_sign,
            _vec(np.array(obj.handle) * s),
            obj.handle_part,
            obj.handle_note,
            _scaled(obj.handle_box, s) if obj.handle_box is not None else None,  # type: ignore[arg-type]
        )
    if isinstance(obj, Space):
        return Space(obj.name, obj.link, _scaled(obj.box, s), obj.doors, obj.opening * s)  # type: ignore[arg-type]
    if isinstance(obj, Surface):
        return Surface(
            obj.name, obj.link, (obj.lo[0] * s, obj.lo[1] * s), (obj.hi[0] * s, obj.hi[1] * s), obj.z * s, obj.space
        )
    raise TypeError(obj)


def _fridge_scale(whole: trimesh.Trimesh, front: np.ndarray | None, rule: SizeRule, scale: float) -> tuple[str, float]:
    """A fridge's class and scale: from its proportions (`SizeRule("fridge")`), else by the rule's scale."""
    size = whole.bounds[1] - whole.bounds[0]
    if rule.measure != "fridge" or front is None:
        return class_of_height(float(size[2]) * scale), scale
    depth = int(np.argmax(np.abs(front)))
    width = 1 - depth  # the other horizontal axis
    return classify(np.array([size[width], size[depth], size[2]]))


def _roomier(spaces: list[Space], whole: trimesh.Trimesh, fridge_class: str, scale: float) -> float | None:
    if not spaces or fridge_class not in ("mini", "full"):
        return None
    across = max(float(min(s.box.size[:2])) for s in spaces) * scale
    high = max(float(s.box.size[2]) for s in spaces) * scale
    height = float(whole.bounds[1][2] - whole.bounds[0][2]) * scale
    return roomier(scale, height, fridge_class, (across, high))  # type: ignore[arg-type]


def derive_geometry(model: PartNetModel, size: SizeRule | None = None) -> ModelGeometry:
    """Compute a model's derived geometry (a few hundred ms for a fridge; cache the result)."""
    kind = kind_of(model.category)
    rule = size or DEFAULT_SIZE[kind]
    qclosed = {j.name: _closed_value(j.lower, j.upper) for j in model.urdf.joints if j.movable}
    links = model.all_links()
    whole = model.links_mesh(links, qclosed)
    scale = compute_scale(whole.bounds[1] - whole.bounds[0], rule)
    doors: list[Door] = []
    spaces: list[Space] = []
    notes: list[str] = []
    surfaces: list[Surface] = []
    front: np.ndarray | None = None
    body_links: list[str] = []
    fridge_class = ""
    if kind == "fridge":
        qclosed = _closed_doors(model, _door_links(model), qclosed)
        whole = model.links_mesh(links, qclosed)
        scale = compute_scale(whole.bounds[1] - whole.bounds[0], rule)
        door_set = {g for d in _door_links(model) for g in rigid_group(model, d)}
        body_links = [link for link in links if link not in door_set]
        body = model.links_mesh(body_links, qclosed)
        front = _front(model, body, qclosed)
        fridge_class, scale = _fridge_scale(whole, front, rule, scale)
        while front is not None:
            doors = _doors(model, qclosed, front, scale)
            spaces, notes = _spaces(model, body_links, doors, qclosed, front, scale)
            bigger = _roomier(spaces, whole, fridge_class, scale) if rule.measure == "fridge" else None
            if bigger is None:
                break
            scale = bigger  # spaces depend on the scale (walls are VOXEL thick in metres): derive again
        for space in spaces:
            b = space.box
            # The floor is the top of the collision pieces under the space (plus its margin).
            surfaces.append(
                Surface(f"{space.name}_floor", space.link, (b.lo[0], b.lo[1]), (b.hi[0], b.hi[1]), b.lo[2], space.name)
            )
        surfaces += _top_surfaces(model, body_links, qclosed)
    elif kind == "table":
        surfaces = _top_surfaces(model, links, qclosed)
        body_links = links
    bounds = Box(_vec(whole.bounds[0]), _vec(whole.bounds[1]))
    rest, rest_bounds = (1.0, 0.0, 0.0, 0.0), bounds
    if kind in ("food", "stapler", "bottle"):
        rest, rested = resting_rotation(model)
        rest_bounds = Box(_vec(rested[0]), _vec(rested[1]))
    normals = door_normals(model, doors, qclosed, front) if front is not None else ()
    return ModelGeometry(
        category=model.category,
        kind=kind,
        model_id=model.model_id,
        scale=scale,
        bounds=_scaled(bounds, scale),  # type: ignore[arg-type]
        front=_vec(front) if front is not None else None,
        doors=tuple(_scaled(d, scale) for d in doors),  # type: ignore[misc]
        spaces=tuple(_scaled(s, scale) for s in spaces),  # type: ignore[misc]
        surfaces=tuple(_scaled(s, scale) for s in surfaces),  # type: ignore[misc]
        body_links=tuple(body_links if kind == "fridge" else ()),
        door_normals=normals,
        fridge_class=fridge_class,
        seams=_seams(model, doors, qclosed, scale, dict(normals)) if len(doors) > 1 else (),
        space_notes=tuple(notes),
        rest=rest,
        rest_bounds=_scaled(rest_bounds, scale),  # type: ignore[arg-type]
    )
