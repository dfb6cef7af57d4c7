"""Writing models in the PartNet-Mobility layout (`mobility.urdf`, `meta.json`, `semantics.txt`,
`textured_objs/*.obj`), used by the project's own asset generator."""

import json
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import trimesh

from pigi_sapien.assets.urdf import Joint, joint_xml

Color = tuple[float, float, float]


@dataclass
class Part:
    """One mesh of a link, written as `textured_objs/<file>.obj` with a one-colour material."""

    name: str  # PartNet-style part name, e.g. "handle-3"
    mesh: trimesh.Trimesh
    color: Color


@dataclass
class LinkSpec:
    name: str
    parts: list[Part] = field(default_factory=list)
    semantic: tuple[str, str] | None = None  # (joint kind, label) for semantics.txt


@dataclass
class ModelSpec:
    name: str
    category: str
    links: list[LinkSpec]
    joints: list[Joint]
    meta: dict[str, object] = field(default_factory=dict)


def _fmt(values: tuple[float, ...] | np.ndarray) -> str:
    return " ".join(f"{float(v):.6g}" for v in values)


def _write_obj(path: Path, mesh: trimesh.Trimesh, color: Color) -> None:
    mtl = path.with_suffix(".mtl")
    mtl.write_text(f"newmtl material_0\nKd {_fmt(color)}\nKa 0 0 0\nKs 0.1 0.1 0.1\nd 1\nillum 2\n")
    lines = [f"mtllib {mtl.name}", "usemtl material_0"]
    lines += [f"v {_fmt(v)}" for v in mesh.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in mesh.faces]
    path.write_text("\n".join(lines) + "\n")


def write_model(spec: ModelSpec, directory: Path) -> None:
    """Write one model; the output depends only on `spec` (byte-identical on every run)."""
    objs = directory / "textured_objs"
    objs.mkdir(parents=True, exist_ok=True)
    urdf = ['<?xml version="1.0" ?>', f"<robot name={quoteattr(spec.name)}>", '\t<link name="base"/>']
    counter = 0
    for link in spec.links:
        urdf.append(f"\t<link name={quoteattr(link.name)}>")
        files = []
        for part in link.parts:
            filename = f"textured_objs/original-{counter}.obj"
            counter += 1
            _write_obj(directory / filename, part.mesh, part.color)
            files.append((part.name, filename))
        for tag in ("visual", "collision"):
            for part_name, filename in files:
                name_attr = f" name={quoteattr(part_name)}" if tag == "visual" else ""
                urdf += [
                    f"\t\t<{tag}{name_attr}>",
                    '\t\t\t<origin xyz="0 0 0"/>',
                    f'\t\t\t<geometry>\n\t\t\t\t<mesh filename="{filename}"/>\n\t\t\t</geometry>',
                    f"\t\t</{tag}>",
                ]
        urdf.append("\t</link>")
    for joint in spec.joints:
        urdf += joint_xml(joint)
    urdf.append("</robot>")
    (directory / "mobility.urdf").write_text("\n".join(urdf) + "\n")
    meta = {
        "model_id": spec.name,
        "anno_id": directory.name,
        "model_cat": spec.category,
        "source": "pigi-sapien generator",
        **spec.meta,
    }
    (directory / "meta.json").write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")
    semantics = [f"{link.name} {link.semantic[0]} {link.semantic[1]}" for link in spec.links if link.semantic]
    (directory / "semantics.txt").write_text("\n".join(semantics) + "\n")


def box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> trimesh.Trimesh:
    lo_a, hi_a = np.array(lo), np.array(hi)
    return trimesh.creation.box(
        extents=hi_a - lo_a, transform=trimesh.transformations.translation_matrix((lo_a + hi_a) / 2)
    )
