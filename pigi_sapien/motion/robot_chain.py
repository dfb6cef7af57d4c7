"""The robot's forward kinematics as arrays, evaluated by one compiled call per configuration.

The boxes that cull collision pairs (`shapes.py`) need every collision shape's world pose at every checked
configuration. Reading them back from mplib's model took 40 Python calls and a dozen small numpy operations
per check, a third of a check's time; the planning URDF's chain, walked by a compiled loop, gives them in
about a microsecond. These poses only cull: FCL's narrow phase still runs on the shapes mplib places, and
`tests/motion/test_robot_chain.py` bounds their difference from mplib's far below the boxes' padding, so no
check's answer changes.
"""

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2
_KINDS = {"fixed": FIXED, "revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC}


@dataclass(frozen=True)
class Chain:
    """A URDF's link tree, parents before children; link i hangs from link `parents[i]` by joint i."""

    names: tuple[str, ...]
    parents: np.ndarray  # (links,) int64, -1 for the root
    kinds: np.ndarray  # (links,) int64: FIXED, REVOLUTE or PRISMATIC
    joints: np.ndarray  # (links,) int64: index of the joint's value in a configuration, -1 where fixed
    axes: np.ndarray  # (links, 3) unit joint axes in the child's frame
    origins: np.ndarray  # (links, 4, 4) the joint's frame in its parent's


def _vector(element: ET.Element | None, key: str, default: str) -> list[float]:
    return [float(v) for v in (element.get(key, default) if element is not None else default).split()]


def _origin(element: ET.Element | None) -> np.ndarray:
    """A URDF <origin>'s transform (rpy: roll about x, then pitch about y, then yaw about z, fixed axes)."""
    xyz = _vector(element, "xyz", "0 0 0")
    roll, pitch, yaw = _vector(element, "rpy", "0 0 0")
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    m = np.eye(4)
    m[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    m[:3, 3] = xyz
    return m


def load_chain(urdf: Path, joint_names: list[str]) -> Chain:
    """The chain of `urdf`, with each moving joint reading its value at its index in `joint_names`."""
    root = ET.parse(urdf).getroot()
    by_child: dict[str, ET.Element] = {}
    for joint in root.iter("joint"):
        child = joint.find("child")
        if child is not None:
            by_child[child.get("link", "")] = joint
    links = [link.get("name", "") for link in root.iter("link")]
    order: list[str] = [name for name in links if name not in by_child]  # roots
    children: dict[str, list[str]] = {}
    for name, joint in by_child.items():
        parent = joint.find("parent")
        children.setdefault(parent.get("link", "") if parent is not None else "", []).append(name)
    for name in order:  # breadth first: parents before children
        order.extend(children.get(name, []))
    index = {name: i for i, name in enumerate(order)}
    n = len(order)
    parents, kinds, joints = -np.ones(n, dtype=np.int64), np.zeros(n, dtype=np.int64), -np.ones(n, dtype=np.int64)
    axes, origins = np.tile([1.0, 0.0, 0.0], (n, 1)), np.tile(np.eye(4), (n, 1, 1))
    for name, joint in by_child.items():
        i = index[name]
        parent = joint.find("parent")
        parents[i] = index[parent.get("link", "")] if parent is not None else -1
        kind = joint.get("type", "fixed")
        if kind not in _KINDS:
            raise ValueError(f"{urdf}: joint {joint.get('name')} has unsupported type {kind!r}")
        kinds[i] = _KINDS[kind]
        origins[i] = _origin(joint.find("origin"))
        if kinds[i] != FIXED:
            joints[i] = joint_names.index(joint.get("name", ""))
            axis = np.array(_vector(joint.find("axis"), "xyz", "1 0 0"))
            axes[i] = axis / np.linalg.norm(axis)
    return Chain(tuple(order), parents, kinds, joints, axes, origins)


@njit(cache=True)
def link_frames(
    q: np.ndarray,
    base: np.ndarray,
    parents: np.ndarray,
    kinds: np.ndarray,
    joints: np.ndarray,
    axes: np.ndarray,
    origins: np.ndarray,
    out: np.ndarray,
) -> None:  # pragma: no cover  (compiled; tests/motion/test_robot_chain.py checks it against mplib)
    """Every link's world frame at configuration q, the root at `base` (4 x 4), into out (links, 4, 4)."""
    motion = np.eye(4)
    joint_frame = np.empty((4, 4))  # the parent's frame composed with the joint's origin: one buffer, no allocations
    for i in range(len(parents)):
        motion[:] = 0.0
        motion[0, 0] = motion[1, 1] = motion[2, 2] = motion[3, 3] = 1.0
        if kinds[i] == REVOLUTE:
            x, y, z = axes[i, 0], axes[i, 1], axes[i, 2]
            c, s = math.cos(q[joints[i]]), math.sin(q[joints[i]])
            t = 1.0 - c
            motion[0, 0], motion[0, 1], motion[0, 2] = t * x * x + c, t * x * y - s * z, t * x * z + s * y
            motion[1, 0], motion[1, 1], motion[1, 2] = t * x * y + s * z, t * y * y + c, t * y * z - s * x
            motion[2, 0], motion[2, 1], motion[2, 2] = t * x * z - s * y, t * y * z + s * x, t * z * z + c
        elif kinds[i] == PRISMATIC:
            d = q[joints[i]]
            motion[0, 3], motion[1, 3], motion[2, 3] = axes[i, 0] * d, axes[i, 1] * d, axes[i, 2] * d
        parent = base if parents[i] < 0 else out[parents[i]]
        if kinds[i] == FIXED:  # no motion: composing with the identity would give the same numbers
            compose(parent, origins[i], out[i])
            continue
        compose(parent, origins[i], joint_frame)
        compose(joint_frame, motion, out[i])


@njit(cache=True)
def compose(a: np.ndarray, b: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:  # pragma: no cover
    """a @ b for rigid transforms (4 x 4, last row 0 0 0 1), written out: BLAS calls cost more at this size."""
    m = np.empty((4, 4)) if out is None else out
    for r in range(3):
        for c in range(4):
            m[r, c] = a[r, 0] * b[0, c] + a[r, 1] * b[1, c] + a[r, 2] * b[2, c] + (a[r, 3] if c == 3 else 0.0)
    m[3, 0] = m[3, 1] = m[3, 2] = 0.0
    m[3, 3] = 1.0
    return m
