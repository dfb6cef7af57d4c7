"""A small, strict reader for the URDF subset PartNet-Mobility uses (links, mesh geometry, joints).

Kept independent of SAPIEN so derived geometry can be computed (and tested) without a scene.
"""

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from pigi_sapien.errors import AssetError

JOINT_TYPES = ("fixed", "revolute", "continuous", "prismatic", "floating", "planar")


@dataclass(frozen=True)
class Origin:
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def matrix(self) -> np.ndarray:
        return homogeneous(rpy_matrix(self.rpy), np.array(self.xyz))


@dataclass(frozen=True)
class Geometry:
    """One `<visual>` or `<collision>` element: a mesh (most PartNet parts) or a box/cylinder/sphere."""

    kind: str  # "mesh", "box", "cylinder" or "sphere"
    filename: str = ""  # meshes: relative to the model directory, as written in the URDF
    origin: Origin = Origin()
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    size: tuple[float, ...] = ()  # box: x y z; cylinder: radius length; sphere: radius
    name: str = ""


@dataclass(frozen=True)
class Link:
    name: str
    visuals: tuple[Geometry, ...] = ()
    collisions: tuple[Geometry, ...] = ()


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: Origin = Origin()
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    lower: float = 0.0
    upper: float = 0.0

    @property
    def movable(self) -> bool:
        return self.type in ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class Urdf:
    name: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    path: Path = field(compare=False)

    def link(self, name: str) -> Link:
        for link in self.links:
            if link.name == name:
                return link
        raise AssetError(f"{self.path}: no link named {name!r}")

    def root_link(self) -> str:
        children = {j.child for j in self.joints}
        roots = [link.name for link in self.links if link.name not in children]
        if len(roots) != 1:
            raise AssetError(f"{self.path}: expected one root link, found {roots}")
        return roots[0]

    def parent_joint(self, link: str) -> Joint | None:
        for joint in self.joints:
            if joint.child == link:
                return joint
        return None

    def link_poses(self, qpos: dict[str, float] | None = None) -> dict[str, np.ndarray]:
        """Pose (4x4) of every link in the root link's frame, at the given joint positions (default 0)."""
        qpos = qpos or {}
        poses: dict[str, np.ndarray] = {self.root_link(): np.eye(4)}
        pending = list(self.joints)
        while pending:
            progressed = False
            for joint in list(pending):
                if joint.parent in poses:
                    q = qpos.get(joint.name, 0.0)
                    poses[joint.child] = poses[joint.parent] @ joint.origin.matrix() @ joint_motion(joint, q)
                    pending.remove(joint)
                    progressed = True
            if not progressed:
                raise AssetError(f"{self.path}: joints do not form a tree ({[j.name for j in pending]})")
        return poses


def rpy_matrix(rpy: tuple[float, float, float]) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def homogeneous(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def joint_motion(joint: Joint, q: float) -> np.ndarray:
    axis = np.array(joint.axis, dtype=float)
    if joint.type in ("revolute", "continuous"):
        return homogeneous(axis_angle_matrix(axis, q), np.zeros(3))
    if joint.type == "prismatic":
        return homogeneous(np.eye(3), axis / np.linalg.norm(axis) * q)
    return np.eye(4)


def _num(value: float) -> str:
    return f"{float(value):.12g}"


def joint_xml(joint: Joint, indent: str = "\t") -> list[str]:
    """A `<joint>` element as URDF lines (the writer's counterpart of `parse_urdf`)."""
    i1, i2 = indent, indent * 2
    origin = f'xyz="{" ".join(map(_num, joint.origin.xyz))}"'
    if any(joint.origin.rpy):
        origin += f' rpy="{" ".join(map(_num, joint.origin.rpy))}"'
    lines = [
        f"{i1}<joint name={quoteattr(joint.name)} type={quoteattr(joint.type)}>",
        f"{i2}<origin {origin}/>",
        f'{i2}<axis xyz="{" ".join(map(_num, joint.axis))}"/>',
        f"{i2}<child link={quoteattr(joint.child)}/>",
        f"{i2}<parent link={quoteattr(joint.parent)}/>",
    ]
    if joint.type in ("revolute", "prismatic"):
        lines.append(f'{i2}<limit lower="{_num(joint.lower)}" upper="{_num(joint.upper)}"/>')
    lines.append(f"{i1}</joint>")
    return lines


def _floats(text: str | None, n: int, what: str, path: Path) -> tuple[float, ...]:
    if text is None:
        return (0.0,) * n
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        raise AssetError(f"{path}: {what}={text!r} is not {n} numbers") from None
    if len(values) == 1 and n == 3 and what == "scale":
        values = values * 3
    if len(values) != n:
        raise AssetError(f"{path}: {what}={text!r} is not {n} numbers")
    return values


def _origin(element: ET.Element | None, path: Path) -> Origin:
    if element is None:
        return Origin()
    xyz = _floats(element.get("xyz"), 3, "xyz", path)
    rpy = _floats(element.get("rpy"), 3, "rpy", path)
    return Origin((xyz[0], xyz[1], xyz[2]), (rpy[0], rpy[1], rpy[2]))


def _geometry(element: ET.Element, link: str, tag: str, path: Path) -> Geometry:
    origin = _origin(element.find("origin"), path)
    name = element.get("name", "")
    mesh = element.find("geometry/mesh")
    if mesh is not None:
        if not mesh.get("filename"):
            raise AssetError(f"{path}: link {link!r} has a {tag} mesh without a filename")
        sx, sy, sz = _floats(mesh.get("scale") or "1 1 1", 3, "scale", path)
        return Geometry("mesh", str(mesh.get("filename")), origin, (sx, sy, sz), name=name)
    primitives = {"box": ("size", 3), "cylinder": ("radius length", 2), "sphere": ("radius", 1)}
    for kind, (attrs, _n) in primitives.items():
        prim = element.find(f"geometry/{kind}")
        if prim is None:
            continue
        if kind == "box":
            size = _floats(prim.get("size"), 3, "box size", path)
        else:
            size = tuple(float(prim.get(a, "nan")) for a in attrs.split())
            if any(math.isnan(v) for v in size):
                raise AssetError(f"{path}: link {link!r} has a {kind} without {attrs}")
        return Geometry(kind, "", origin, size=size, name=name)
    raise AssetError(f"{path}: link {link!r} has a {tag} without mesh, box, cylinder or sphere geometry")


def _meshes(link: ET.Element, tag: str, path: Path) -> tuple[Geometry, ...]:
    return tuple(_geometry(e, link.get("name", ""), tag, path) for e in link.findall(tag))


def parse_urdf(path: Path) -> Urdf:
    """Parse a URDF file; every problem becomes an `AssetError` naming the file and the element."""
    if not path.is_file():
        raise AssetError(f"{path}: URDF file not found")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise AssetError(f"{path}: not valid XML ({exc})") from None
    if root.tag != "robot":
        raise AssetError(f"{path}: root element is <{root.tag}>, expected <robot>")
    links = []
    for element in root.findall("link"):
        name = element.get("name")
        if not name:
            raise AssetError(f"{path}: a <link> has no name")
        links.append(Link(name, _meshes(element, "visual", path), _meshes(element, "collision", path)))
    link_names = {link.name for link in links}
    joints = []
    for element in root.findall("joint"):
        name, jtype = element.get("name", ""), element.get("type", "")
        if jtype not in JOINT_TYPES:
            raise AssetError(f"{path}: joint {name!r} has unknown type {jtype!r}")
        parent, child = element.find("parent"), element.find("child")
        if parent is None or child is None:
            raise AssetError(f"{path}: joint {name!r} lacks <parent> or <child>")
        plink, clink = parent.get("link", ""), child.get("link", "")
        for ref in (plink, clink):
            if ref not in link_names:
                raise AssetError(f"{path}: joint {name!r} refers to missing link {ref!r}")
        axis_el = element.find("axis")
        ax = _floats(axis_el.get("xyz") if axis_el is not None else "1 0 0", 3, "axis", path)
        limit = element.find("limit")
        lower = float(limit.get("lower", 0.0)) if limit is not None else 0.0
        upper = float(limit.get("upper", 0.0)) if limit is not None else 0.0
        if jtype == "continuous":
            lower, upper = -math.pi, math.pi
        joints.append(
            Joint(name, jtype, plink, clink, _origin(element.find("origin"), path), (ax[0], ax[1], ax[2]), lower, upper)
        )
    if not links:
        raise AssetError(f"{path}: URDF has no links")
    urdf = Urdf(root.get("name", path.parent.name), tuple(links), tuple(joints), path)
    urdf.root_link()  # validates the tree has a single root
    urdf.link_poses()
    return urdf
