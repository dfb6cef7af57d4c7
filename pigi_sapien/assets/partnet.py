"""Reading one model in the PartNet-Mobility layout: `mobility.urdf`, `meta.json`, `semantics.txt`, meshes.

The project's own generated models (`partnet_assets/`) use exactly this layout, so both kinds of model
go through this one code path.
"""

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import trimesh

from pigi_sapien.assets.urdf import Geometry, Urdf, parse_urdf
from pigi_sapien.errors import AssetError


@dataclass(frozen=True)
class PartSemantics:
    """One line of `semantics.txt`: `link_N joint_kind label` (e.g. `link_1 hinge door`)."""

    link: str
    joint_kind: str
    label: str


def _primitive(geometry: Geometry) -> trimesh.Trimesh:
    if geometry.kind == "box":
        return trimesh.creation.box(extents=geometry.size)
    if geometry.kind == "cylinder":
        return trimesh.creation.cylinder(radius=geometry.size[0], height=geometry.size[1], sections=24)
    return trimesh.creation.icosphere(subdivisions=2, radius=geometry.size[0])


class PartNetModel:
    """A PartNet-Mobility model directory; meshes are read lazily and cached on the instance."""

    def __init__(self, directory: Path, category: str | None = None) -> None:
        self.directory = Path(directory)
        if not self.directory.is_dir():
            raise AssetError(f"{self.directory}: model directory not found")
        self.urdf: Urdf = parse_urdf(self.directory / "mobility.urdf")
        self.meta: dict[str, object] = self._read_meta()
        # Food models ship without meta.json: their category is the folder above the model id.
        self.category = category or str(self.meta.get("model_cat") or self.directory.parent.name)
        self.model_id = self.directory.name
        self.semantics: dict[str, PartSemantics] = self._read_semantics()

    def __repr__(self) -> str:
        return f"PartNetModel({self.category}/{self.model_id})"

    def _read_meta(self) -> dict[str, object]:
        path = self.directory / "meta.json"
        if not path.exists():
            return {}
        try:
            data = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise AssetError(f"{path}: invalid JSON ({exc})") from None
        if not isinstance(data, dict):
            raise AssetError(f"{path}: expected a JSON object")
        return data

    def _read_semantics(self) -> dict[str, PartSemantics]:
        path = self.directory / "semantics.txt"
        out: dict[str, PartSemantics] = {}
        if not path.exists():
            return out
        link_names = {link.name for link in self.urdf.links}
        for number, line in enumerate(path.read_text().splitlines(), 1):
            parts = line.split()
            if not parts:
                continue
            if len(parts) < 3:
                raise AssetError(f"{path}:{number}: expected 'link joint_kind label', got {line!r}")
            if parts[0] not in link_names:
                raise AssetError(f"{path}:{number}: link {parts[0]!r} is not in mobility.urdf")
            out[parts[0]] = PartSemantics(parts[0], parts[1], " ".join(parts[2:]))
        return out

    @cached_property
    def link_labels(self) -> dict[str, str]:
        """What the model calls each link, lower case: its URDF name, its `semantics.txt` label and its name
        in `mobility_v2.json` (PartNet-Mobility's part annotation, entries `{"id": N, "name": ...}` for
        `link_N`), where present. A handle that is a link of its own is named here, not by its meshes."""
        out = {link.name: link.name.lower() for link in self.urdf.links}
        for link, semantic in self.semantics.items():
            out[link] += f" {semantic.label.lower()}"
        path = self.directory / "mobility_v2.json"
        if path.exists():
            try:
                entries = json.loads(path.read_text())
            except json.JSONDecodeError as exc:
                raise AssetError(f"{path}: invalid JSON ({exc})") from None
            for entry in entries if isinstance(entries, list) else []:
                if isinstance(entry, dict) and f"link_{entry.get('id')}" in out and isinstance(entry.get("name"), str):
                    out[f"link_{entry['id']}"] += f" {entry['name'].lower()}"
        return out

    def mesh_path(self, geometry: Geometry) -> Path:
        path = (self.directory / geometry.filename).resolve()
        if not path.is_file():
            raise AssetError(f"{self.urdf.path}: mesh {geometry.filename!r} not found")
        return path

    def load_mesh(self, geometry: Geometry) -> trimesh.Trimesh:
        """One mesh in its link's frame (URDF origin and scale applied)."""
        if geometry.kind != "mesh":
            return _primitive(geometry).apply_transform(geometry.origin.matrix())
        path = self.mesh_path(geometry)
        try:
            loaded = trimesh.load(path, force="mesh", skip_materials=True, process=False)
        except Exception as exc:  # trimesh raises many types for broken files
            raise AssetError(f"{path}: cannot read mesh ({exc})") from None
        if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
            raise AssetError(f"{path}: mesh has no faces")
        mesh = loaded.copy()
        transform = geometry.origin.matrix() @ np.diag([*geometry.scale, 1.0])
        mesh.apply_transform(transform)
        return mesh

    @cached_property
    def link_meshes(self) -> dict[str, list[tuple[str, trimesh.Trimesh]]]:
        """Collision meshes of each link in its own frame, with the element name (e.g. 'handle-10')."""
        out: dict[str, list[tuple[str, trimesh.Trimesh]]] = {}
        for link in self.urdf.links:
            # PartNet visual names mark parts ("handle-10"); collisions are unnamed copies of visuals.
            names = [v.name for v in link.visuals]
            meshes = []
            for i, geometry in enumerate(link.collisions or link.visuals):
                name = geometry.name or (names[i] if i < len(names) else "")
                meshes.append((name, self.load_mesh(geometry)))
            out[link.name] = meshes
        return out

    def links_mesh(self, links: list[str], qpos: dict[str, float] | None = None) -> trimesh.Trimesh:
        """The union of some links' meshes in the model's root frame at the given joint positions."""
        poses = self.urdf.link_poses(qpos)
        parts = []
        for name in links:
            for _, mesh in self.link_meshes[name]:
                parts.append(mesh.copy().apply_transform(poses[name]))
        if not parts:
            raise AssetError(f"{self}: links {links} have no meshes")
        return trimesh.util.concatenate(parts)

    def all_links(self) -> list[str]:
        return [link.name for link in self.urdf.links if self.link_meshes[link.name]]
