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
from pigi_sapien.assets.urdf import Geometry, Origin, joint_xml
from pigi_sapien.paths import cache_dir

METHOD_VERSION = "voxbox-v2"
VOXELS_ALONG_LONGEST_SIDE = 40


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


def voxel_boxes(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    """Boxes covering a (possibly open, thin-walled) surface mesh, one voxel thick at least."""
    pitch = float(max(mesh.extents)) / VOXELS_ALONG_LONGEST_SIDE
    grid = trimesh.voxel.creation.voxelize(mesh, pitch)
    origin = grid.transform[:3, 3] - pitch / 2  # centre of voxel (0,0,0) minus half a voxel
    out = []
    lo_bound, hi_bound = mesh.bounds
    for lo, hi in greedy_boxes(np.asarray(grid.matrix, dtype=bool)):
        # Voxels overhang the surface by up to half a voxel; clip to the mesh so a fridge rests flat.
        a = np.maximum(origin + lo * pitch, lo_bound)
        b = np.minimum(origin + hi * pitch, hi_bound)
        b = np.maximum(b, a + 1e-4)
        out.append(
            trimesh.creation.box(extents=b - a, transform=trimesh.transformations.translation_matrix((a + b) / 2))
        )
    return out


def collision_pieces(model: PartNetModel, link: str, hollow: bool) -> list[trimesh.Trimesh]:
    """Convex pieces of one link, in the link's frame."""
    pieces: list[trimesh.Trimesh] = []
    concave: list[trimesh.Trimesh] = []
    for _, mesh in model.link_meshes[link]:
        if _is_convex(mesh) or not hollow:
            pieces.append(mesh.convex_hull)
        else:
            concave.append(mesh)
    if concave:
        pieces += voxel_boxes(trimesh.util.concatenate(concave))
    return pieces


def _model_hash(model: PartNetModel, hollow_links: tuple[str, ...]) -> str:
    h = hashlib.sha1(METHOD_VERSION.encode())
    h.update(model.urdf.path.read_bytes())
    h.update(",".join(hollow_links).encode())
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


def simulation_urdf(model: PartNetModel, hollow_links: tuple[str, ...]) -> Path:
    """A URDF whose visuals are the model's own and whose collisions are convex pieces (cached)."""
    key = _model_hash(model, hollow_links)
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
            for i, piece in enumerate(collision_pieces(model, link.name, link.name in hollow_links)):
                name = f"{link.name}_piece{i}.obj"
                piece.export(tmp / name)
                lines += _geometry_xml("collision", Geometry("mesh", name), name, Origin())
        lines.append("</link>")
    for joint in model.urdf.joints:
        lines += joint_xml(joint, indent="")
    lines.append("</robot>")
    (tmp / "simulation.urdf").write_text("\n".join(lines) + "\n")
    try:
        os.replace(tmp, out_dir)  # atomic: concurrent builders agree on one complete directory
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)  # another process won the race
    return urdf_path
