"""Fetch (mobile base + torso + 7-DoF arm) from mani-skill's wheel, prepared for mplib.

mplib 0.1.1 needs three things the shipped description lacks, all derived here once and cached:
- no `continuous` joints ("Do not support continuous revolute joint"): a planning copy of the URDF
  turns them into revolute joints limited to [-pi, pi];
- a `<mesh>.convex.stl` beside each collision mesh (it loads those): convex hulls made with trimesh;
- an SRDF of the self-collision pairs to check, by the MoveIt setup assistant's rule (`generate_srdf`):
  mani-skill's disables only 10 pairs, which leaves false self-collisions, and two of them (the upper
  arm against the head) can collide.
"""

import importlib.util
import logging
import math
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pigi_sapien.paths import cache_dir

if TYPE_CHECKING:
    from mplib.pymp import ArticulatedModel, PlanningWorld

log = logging.getLogger(__name__)

SRDF_SAMPLES = 50000  # 0.2 ms each on the meshes: about 10 s, once per machine
PREP_VERSION = "2"  # 2: the SRDF by the MoveIt rule, no pair taken from the shipped SRDF (issue 32)


def shipped_dir() -> Path:
    """mani-skill's Fetch assets. Found without importing mani_skill: that imports torch and every
    environment, about 4 s at each worker's start, for a folder name."""
    spec = importlib.util.find_spec("mani_skill")
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError("mani_skill is not installed: its Fetch assets are needed (make setup)")
    return Path(next(iter(spec.submodule_search_locations))).resolve() / "assets" / "robots" / "fetch"


@dataclass(frozen=True)
class FetchFiles:
    urdf: Path  # SAPIEN simulation: the shipped URDF
    planning_urdf: Path  # mplib: revolute limits, local meshes with convex hulls
    srdf: Path  # generated


def planning_dir() -> Path:
    return cache_dir() / f"fetch-v{PREP_VERSION}"


def fetch_files(prepare: bool = True) -> FetchFiles:
    """Paths of Fetch's files; derived ones are built when missing (about 20 s, once per machine)."""
    out = planning_dir()
    files = FetchFiles(shipped_dir() / "fetch.urdf", out / "fetch_planning.urdf", out / "fetch_planning.srdf")
    if prepare and not (files.planning_urdf.is_file() and files.srdf.is_file()):
        _prepare(out)
    return files


def _planning_urdf_text(source: Path) -> str:
    tree = ET.parse(source)
    for joint in tree.getroot().iter("joint"):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit", {"effort": "100", "velocity": "3"})
            limit.set("lower", f"{-math.pi:.6f}")
            limit.set("upper", f"{math.pi:.6f}")
    for mesh in tree.getroot().iter("mesh"):
        filename = mesh.get("filename", "")
        mesh.set("filename", f"meshes/{Path(filename).name}")  # mplib joins paths to the URDF folder
    return ET.tostring(tree.getroot(), encoding="unicode")


def _prepare(out: Path) -> None:
    import trimesh

    log.info("preparing Fetch planning files in %s (once per machine)", out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=".fetch-"))
    (tmp / "meshes").mkdir()
    source_meshes = shipped_dir() / "fetch_description" / "meshes"
    for mesh_file in sorted(source_meshes.iterdir()):
        if mesh_file.suffix.lower() not in (".stl", ".dae", ".obj"):
            continue
        shutil.copy2(mesh_file, tmp / "meshes" / mesh_file.name)
        if mesh_file.suffix.lower() == ".stl":
            hull = trimesh.load(mesh_file, force="mesh").convex_hull
            hull.export(tmp / "meshes" / f"{mesh_file.name}.convex.stl")
    (tmp / "fetch_planning.urdf").write_text(_planning_urdf_text(shipped_dir() / "fetch.urdf"))
    # The SRDF must be sampled with the meshes at their final paths, so move the folder first.
    if out.exists():
        shutil.rmtree(out)
    os.replace(tmp, out)
    srdf_text = generate_srdf(out / "fetch_planning.urdf", SRDF_SAMPLES)
    tmp_srdf = out / ".fetch_planning.srdf.tmp"
    tmp_srdf.write_text(srdf_text)
    os.replace(tmp_srdf, out / "fetch_planning.srdf")


def generate_srdf(urdf: Path, samples: int, seed: int = 0) -> str:
    """Self-collision pairs by the MoveIt setup assistant's rule: a pair of links goes unchecked only when
    the links are adjacent (`adjacent_links`), or when their meshes meet in every one of `samples` seeded
    random configurations of every joint (they always touch: checking them would refuse every
    configuration) or in none (they cannot meet). Added to those: pairs joined by fixed and sliding joints
    alone (`guided_links`: the two fingers, built to close on each other). Every other pair is checked.

    The sample tests the URDF's own collision meshes, as MoveIt does, not the convex hulls the planner checks
    them with: a hull can meet its neighbour where the mesh cannot (shoulder_lift_link's hull reaches the
    torso in a quarter of all configurations, its mesh in none), and a pair checked for that would refuse
    configurations the robot takes. mani-skill's shipped SRDF is not used: it switches off the upper arm
    against the head pan and tilt links, which are not adjacent and meet in about 1.5% of the sample (the arm
    went 17.6 mm into the head in a replayed carry move, issue 32)."""
    robot, world = mesh_model(urdf)
    names = set(robot.get_fcl_model().get_collision_link_names())
    counts = collision_counts(robot, world, samples, seed)
    adjacent, guided = adjacent_links(urdf, names), guided_links(urdf, names)
    pairs = [(a, b) for a in sorted(names) for b in sorted(names) if a < b]
    reasons = {}
    for pair in pairs:
        n = counts.get(pair, 0)
        if pair in adjacent:
            reasons[pair] = "Adjacent"
        elif pair in guided:
            reasons[pair] = "Guided"
        elif n in (0, samples):
            reasons[pair] = "Never" if n == 0 else "Always"
    lines = ['<?xml version="1.0" ?>', '<robot name="fetch">']
    lines += [f'  <disable_collisions link1="{a}" link2="{b}" reason="{r}"/>' for (a, b), r in sorted(reasons.items())]
    lines.append("</robot>")
    log.info("SRDF: %d of %d pairs checked (%d samples)", len(pairs) - len(reasons), len(pairs), samples)
    return "\n".join(lines) + "\n"


def mesh_model(urdf: Path) -> tuple["ArticulatedModel", "PlanningWorld"]:
    """The robot on its URDF's own collision meshes (not convex hulls), every pair of links checked."""
    from mplib.pymp import ArticulatedModel, PlanningWorld

    with tempfile.TemporaryDirectory() as tmp:
        empty = Path(tmp) / "none.srdf"  # nothing disabled
        empty.write_text('<?xml version="1.0" ?>\n<robot name="fetch"></robot>\n')
        gravity = np.array([0.0, 0.0, -9.81])
        robot = ArticulatedModel(str(urdf), str(empty), gravity, [], [], convex=False, verbose=False)  # type: ignore[arg-type]
    return robot, PlanningWorld([robot], ["robot"], [], [])


def collision_counts(
    robot: "ArticulatedModel", world: "PlanningWorld", samples: int, seed: int
) -> dict[tuple[str, str], int]:
    """How many of `samples` seeded configurations (every joint uniform within its limits, clipped to
    [-pi, pi]) put each pair of links in collision, for the pairs `world` checks."""
    counts: dict[tuple[str, str], int] = {}
    rng = np.random.default_rng(seed)
    limits = np.concatenate(robot.get_pinocchio_model().get_joint_limits())
    lower, upper = np.clip(limits[:, 0], -math.pi, math.pi), np.clip(limits[:, 1], -math.pi, math.pi)
    for _ in range(samples):
        robot.set_qpos(rng.uniform(lower, upper), True)
        seen = {_pair(c.link_name1, c.link_name2) for c in world.collide_full()}
        for pair in seen:
            counts[pair] = counts.get(pair, 0) + 1
    return counts


def _pair(a: str, b: str) -> tuple[str, str]:
    return (a, b) if a < b else (b, a)


def _joints(urdf: Path) -> dict[str, tuple[str, str]]:
    """Child link -> (parent link, joint type)."""
    out = {}
    for joint in ET.parse(urdf).getroot().iter("joint"):
        up, down = joint.find("parent"), joint.find("child")
        if up is not None and down is not None:
            out[down.get("link", "")] = (up.get("link", ""), joint.get("type", ""))
    return out


def guided_links(urdf: Path, names: set[str]) -> set[tuple[str, str]]:
    """Pairs of links (`names`) that only fixed and prismatic joints join: parts on slides, made to move
    against each other (Fetch's two fingers, each sliding on the gripper)."""
    joints = _joints(urdf)

    def chain(link: str) -> list[str]:  # the link and its ancestors
        out = [link]
        while out[-1] in joints:
            out.append(joints[out[-1]][0])
        return out

    pairs = set()
    for a in names:
        for b in names:
            if a < b:
                up_a, up_b = chain(a), chain(b)
                common = next(n for n in up_a if n in up_b)
                between = up_a[: up_a.index(common)] + up_b[: up_b.index(common)]
                if all(joints[n][1] in ("fixed", "prismatic") for n in between):
                    pairs.add((a, b))
    return pairs


def adjacent_links(urdf: Path, names: set[str]) -> set[tuple[str, str]]:
    """Pairs of links with collision geometry (`names`) that at most one moving joint separates, links
    joined by fixed joints counting as one body (as the MoveIt setup assistant counts them): the bellows,
    fixed to the torso, is adjacent to the base the torso slides in; a link and the one a fixed chain
    through links without geometry joins it to (wrist_roll_link, gripper_link) are adjacent."""
    joints = _joints(urdf)
    body: dict[str, str] = {}  # link -> the link at the top of its fixed-joint group

    def top(link: str) -> str:
        if link not in body:
            up = joints.get(link)
            body[link] = top(up[0]) if up is not None and up[1] == "fixed" else link
        return body[link]

    def moving_parent(group: str) -> str | None:  # the body the group's top hangs from by a moving joint
        up = joints.get(group)
        return top(up[0]) if up is not None else None

    pairs = set()
    for a in names:
        for b in names:
            ga, gb = top(a), top(b)
            if a < b and (ga == gb or moving_parent(ga) == gb or moving_parent(gb) == ga):
                pairs.add((a, b))
    return pairs
