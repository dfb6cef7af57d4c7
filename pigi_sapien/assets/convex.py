"""Convex collision pieces PhysX can simulate, and a simulation-ready URDF that uses them.

Per collision mesh: a mesh that is (nearly) convex keeps its hull; the meshes of hollow body links
(a fridge body holds its interior space) are split into boxes by voxelising their surface and merging
voxels greedily, so food can sit inside; other parts (doors, lids, food) use one hull per mesh. This
takes well under a second per model, against ~30 s for CoACD on the same fridge (STACK.md); results
are cached by the hash of the model's files.
"""

import hashlib
import os
import shutil
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import trimesh

from pigi_sapien.assets.partnet import PartNetModel
from pigi_sapien.assets.relief import relief_boxes, relief_map
from pigi_sapien.assets.urdf import Geometry, Origin, joint_xml
from pigi_sapien.paths import cache_dir

METHOD_VERSION = "voxbox-relief-v2"
VOXEL = 0.012  # metres: the hollow decomposition's wall thickness, whatever the model's size
MAX_VOXELS = 120  # voxels along a hollow part's longest side at most (coarser for very large parts)
RELIEF_CELL = 0.005  # metres across a door between the rays of its relief map
RELIEF_STEP = 0.002  # metres: relief heights are rounded outward to this
RELIEF_THICKNESS = 0.004  # metres: the thinnest relief box (a pane of glass)


def _is_convex(mesh: trimesh.Trimesh) -> bool:
    if not mesh.is_watertight or mesh.volume <= 0:
        return False
    return bool(mesh.convex_hull.volume / mesh.volume < 1.15)


def greedy_boxes(occupied: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Cover the True cells of a 3-D grid with disjoint boxes (inclusive lo, exclusive hi indices)."""
    grid = occupied.copy()
    boxes = []
    nx, ny, nz = grid.shape
    for i, j, k in zip(*np.nonzero(grid), strict=True):
        if not grid[i, j, k]:
            continue
        i1 = i + 1
        while i1 < nx and grid[i1, j, k]:
            i1 += 1
        j1 = j + 1
        while j1 < ny and grid[i:i1, j1, k].all():
            j1 += 1
        k1 = k + 1
        while k1 < nz and grid[i:i1, j:j1, k1].all():
            k1 += 1
        grid[i:i1, j:j1, k:k1] = False
        boxes.append((np.array([i, j, k]), np.array([i1, j1, k1])))
    return boxes


def voxel_boxes(mesh: trimesh.Trimesh, scale: float) -> list[trimesh.Trimesh]:
    """Boxes covering a (possibly open, thin-walled) surface mesh, one voxel thick at least (`scale`:
    metres per model unit, so walls are VOXEL thick in the scene)."""
    pitch = max(VOXEL / scale, float(max(mesh.extents)) / MAX_VOXELS)
    return [
        trimesh.creation.box(extents=b - a, transform=trimesh.transformations.translation_matrix((a + b) / 2))
        for a, b in _cached_voxel_corners(mesh, pitch)
    ]


def _cached_voxel_corners(mesh: trimesh.Trimesh, pitch: float) -> np.ndarray:
    """`_voxel_corners`, from the disk cache when this mesh was voxelised at this pitch before: voxelising a
    full-size fridge's body takes ~30 s on this CPU (trimesh subdivides it to the pitch), and every command
    and test that builds its collision pieces would pay it again. The corners are stored as float64, so a
    cached result is the computed one bit for bit."""
    digest = hashlib.sha1(f"{METHOD_VERSION} {pitch!r}".encode())
    for array in (np.ascontiguousarray(mesh.vertices, dtype=np.float64), np.ascontiguousarray(mesh.faces)):
        digest.update(f"{array.dtype} {array.shape}".encode())
        digest.update(array.tobytes())
    path = cache_dir() / "voxels" / f"{digest.hexdigest()[:20]}.npy"
    if path.is_file():
        try:
            cached = np.load(path, allow_pickle=False)
            if cached.ndim == 3 and cached.shape[1:] == (2, 3):
                return cached
        except (OSError, ValueError):
            pass  # unreadable: computed again and replaced
    corners = _voxel_corners(mesh, pitch)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".npy")
    with os.fdopen(fd, "wb") as sink:
        np.save(sink, corners, allow_pickle=False)
    os.replace(tmp, path)
    return corners


def _voxel_corners(mesh: trimesh.Trimesh, pitch: float) -> np.ndarray:
    """The (lo, hi) corners of the boxes that cover the mesh's voxels, merged greedily: shape (n, 2, 3)."""
    grid = trimesh.voxel.creation.voxelize(mesh, pitch)
    origin = grid.transform[:3, 3] - pitch / 2  # centre of voxel (0,0,0) minus half a voxel
    out = []
    lo_bound, hi_bound = mesh.bounds
    for lo, hi in greedy_boxes(np.asarray(grid.matrix, dtype=bool)):
        # Voxels overhang the surface by up to half a voxel; clip to the mesh so a fridge rests flat.
        a = np.maximum(origin + lo * pitch, lo_bound)
        b = np.minimum(origin + hi * pitch, hi_bound)
        b = np.maximum(b, a + 1e-4)
        out.append((a, b))
    return np.array(out, dtype=np.float64).reshape(-1, 2, 3)


def collision_pieces(
    model: PartNetModel, link: str, hollow: bool, scale: float, normal: np.ndarray | None = None
) -> list[trimesh.Trimesh]:
    """Convex pieces of one link, in the link's frame (`scale`: metres per model unit). With `normal` (a
    door's outward normal in the link's frame) a part that is not convex follows its relief
    (`assets/relief.py`), so a handle in a recess keeps the recess around it."""
    pieces: list[trimesh.Trimesh] = []
    concave: list[trimesh.Trimesh] = []
    for _, mesh in model.link_meshes[link]:
        if _is_convex(mesh) or not (hollow or normal is not None):
            pieces.append(mesh.convex_hull)
        elif normal is not None:
            relief = relief_map([mesh], normal, RELIEF_CELL / scale)
            pieces += relief_boxes(relief, RELIEF_STEP / scale, RELIEF_THICKNESS / scale)
        else:
            concave.append(mesh)
    if concave:
        pieces += voxel_boxes(trimesh.util.concatenate(concave), scale)
    return pieces


Normals = dict[str, tuple[float, float, float]]  # door link -> its outward normal in the link's frame


def _model_hash(model: PartNetModel, hollow_links: tuple[str, ...], scale: float, normals: Normals) -> str:
    h = hashlib.sha1(METHOD_VERSION.encode())
    # The URDF written names the model's visual meshes by absolute path: the same model in another folder
    # (another clone) gets its own entry, never one pointing at a folder that may be gone.
    h.update(str(model.directory.resolve()).encode())
    h.update(model.urdf.path.read_bytes())
    h.update(",".join(hollow_links).encode())
    h.update(f"{scale:.6g}".encode())
    h.update(repr(sorted((k, tuple(round(x, 6) for x in v)) for k, v in normals.items())).encode())
    for link in model.urdf.links:
        for geometry in link.collisions or link.visuals:
            if geometry.kind == "mesh":
                h.update(model.mesh_path(geometry).read_bytes())
    return h.hexdigest()[:16]


def _geometry_xml(tag: str, geometry: Geometry, mesh_file: str, origin: Origin) -> list[str]:
    name = f" name={quoteattr(geometry.name)}" if geometry.name and tag == "visual" else ""
    if geometry.kind == "mesh" or mesh_file:
        scale = "" if mesh_file and tag == "collision" else f' scale="{" ".join(map(str, geometry.scale))}"'
        shape = f"<mesh filename={quoteattr(mesh_file)}{scale}/>"
    elif geometry.kind == "box":
        shape = f'<box size="{" ".join(map(str, geometry.size))}"/>'
    elif geometry.kind == "cylinder":
        shape = f'<cylinder radius="{geometry.size[0]}" length="{geometry.size[1]}"/>'
    else:
        shape = f'<sphere radius="{geometry.size[0]}"/>'
    xyz, rpy = " ".join(map(str, origin.xyz)), " ".join(map(str, origin.rpy))
    return [f"<{tag}{name}>", f'<origin xyz="{xyz}" rpy="{rpy}"/>', f"<geometry>{shape}</geometry>", f"</{tag}>"]


def _normal(normals: Normals, link: str) -> np.ndarray | None:
    return np.array(normals[link]) if link in normals else None


def simulation_urdf(
    model: PartNetModel,
    hollow_links: tuple[str, ...],
    scale: float,
    normals: Normals | None = None,
    ignore: tuple[tuple[str, str], ...] = (),
) -> Path:
    """A URDF whose visuals are the model's own and whose collisions are convex pieces (cached); `scale`
    is the metres per model unit the scene will load it at, `normals` the doors' outward normals. Pairs of
    links in `ignore` (`assets/seams.py`) go into `simulation.srdf` beside it, which SAPIEN's URDF loader
    reads: they do not collide with each other."""
    normals = normals or {}
    key = _model_hash(model, hollow_links, scale, normals)
    if ignore:  # only then: every other model keeps its cached pieces
        key = hashlib.sha1(f"{key}{sorted(ignore)}".encode()).hexdigest()[:16]
    out_dir = cache_dir() / "collision" / f"{model.category}_{model.model_id}_{key}"
    urdf_path = out_dir / "simulation.urdf"
    if urdf_path.is_file():
        return urdf_path
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out_dir.parent, prefix=".tmp-"))
    lines = ['<?xml version="1.0" ?>', f"<robot name={quoteattr(model.urdf.name)}>"]
    for link in model.urdf.links:
        lines.append(f"<link name={quoteattr(link.name)}>")
        for geometry in link.visuals:
            mesh_file = str(model.mesh_path(geometry)) if geometry.kind == "mesh" else ""
            lines += _geometry_xml("visual", geometry, mesh_file, geometry.origin)
        if model.link_meshes[link.name]:
            for i, piece in enumerate(
                collision_pieces(model, link.name, link.name in hollow_links, scale, _normal(normals, link.name))
            ):
                name = f"{link.name}_piece{i}.obj"
                piece.export(tmp / name)
                lines += _geometry_xml("collision", Geometry("mesh", name), name, Origin())
        lines.append("</link>")
    for joint in model.urdf.joints:
        lines += joint_xml(joint, indent="")
    lines.append("</robot>")
    (tmp / "simulation.urdf").write_text("\n".join(lines) + "\n")
    if ignore:
        # SAPIEN's loader keeps only the pairs whose reason is "Default".
        pairs = [
            f'<disable_collisions link1={quoteattr(a)} link2={quoteattr(b)} reason="Default"/>'
            for a, b in sorted(ignore)
        ]
        srdf = [f"<robot name={quoteattr(model.urdf.name)}>", *pairs, "</robot>"]
        (tmp / "simulation.srdf").write_text("\n".join(srdf) + "\n")
    try:
        os.replace(tmp, out_dir)  # atomic: concurrent builders agree on one complete directory
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)  # another process won the race
    return urdf_path
