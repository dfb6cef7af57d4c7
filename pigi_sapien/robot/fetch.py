"""Fetch (mobile base + torso + 7-DoF arm) from mani-skill's wheel, prepared for mplib.

mplib 0.1.1 needs three things the shipped description lacks, all derived here once and cached:
- no `continuous` joints ("Do not support continuous revolute joint"): a planning copy of the URDF
  turns them into revolute joints limited to [-pi, pi];
- a `<mesh>.convex.stl` beside each collision mesh (it loads those): convex hulls made with trimesh;
- an SRDF that disables pairs of links that always touch; the shipped one disables only 10 pairs,
  which leaves false self-collisions. We sample random configurations and add every pair that
  collided in all of them (and adjacent links).
"""

import importlib.util
import logging
import math
import os
import re
import shutil
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pigi_sapien.paths import cache_dir

log = logging.getLogger(__name__)

BASE_JOINTS = ("root_x_axis_joint", "root_y_axis_joint", "root_z_rotation_joint")
ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "upperarm_roll_joint",
    "elbow_flex_joint",
    "forearm_roll_joint",
    "wrist_flex_joint",
    "wrist_roll_joint",
)
END_EFFECTOR = "gripper_link"
# Links rigidly attached to gripper_link (wrist_roll_link -> gripper_axis (fixed) -> gripper_link -> fingers,
# which do not move while planning): the "hand" that can be checked at a gripper pose without any IK.
HAND_LINKS = ("wrist_roll_link", "gripper_link", "l_gripper_finger_link", "r_gripper_finger_link")
# Links that may touch a door while the hand holds its handle: the hand and the wrist behind it.
HOLDING_LINKS = frozenset({*HAND_LINKS, "wrist_flex_link"})
# The wheeled base, below the torso: what of the robot stands in the way of things on the floor.
MOBILE_BASE_LINKS = ("base_link", "estop_link", "l_wheel_link", "laser_link", "r_wheel_link")
# Links placed by the base and torso alone (not the arm): the body that must fit where a base is sampled.
BODY_LINKS = (
    *MOBILE_BASE_LINKS,
    "torso_fixed_link",
    "torso_lift_link",
    "bellows_link2",
    "head_pan_link",
    "head_tilt_link",
)
# Arm folded beside the torso. The classic Fetch tuck (1.32, 1.4, -0.2, 1.72, 0, 1.66, 0) touches the
# torso's convex hull in mplib, so the start pose folds the arm the other way, clear of it.
TUCKED_ARM = (1.32, 0.7, 0.0, -2.0, 0.0, -0.57, 0.0)
# The least height of a compartment in which the hand can set food down and take it again: the hand held
# level (its wrist, 10.4 cm across, is its tallest part), 5 mm under it and the 25 mm lift above. Measured
# on the collision hulls: tests/motion/test_pick.py checks it against `collision_world.hand_height`.
HAND_ROOM = 0.134  # metres
# How far (metres) any point of the robot, or of food up to 15 cm beyond the fingers, can move per unit
# change of each joint: a bound on the sweep of a joint-space step. Measured by finite differences over
# 300 random arm configurations on the collision hulls (yaw 1.13, shoulder pan 1.13, lift 1.01, upper-arm
# roll 0.66, elbow 0.66, forearm roll 0.34, wrist flex 0.34, wrist roll 0.07), plus 0.15 for the food;
# tests/robot checks the bound. A finger joint moves its finger 1 m per m. The head never moves.
SWEEP_RADII = {
    "root_x_axis_joint": 1.0,
    "root_y_axis_joint": 1.0,
    "root_z_rotation_joint": 1.3,
    "torso_lift_joint": 1.0,
    "shoulder_pan_joint": 1.3,
    "shoulder_lift_joint": 1.2,
    "upperarm_roll_joint": 0.85,
    "elbow_flex_joint": 0.85,
    "forearm_roll_joint": 0.5,
    "wrist_flex_joint": 0.5,
    "wrist_roll_joint": 0.25,
    "l_gripper_finger_joint": 1.0,
    "r_gripper_finger_joint": 1.0,
}
SRDF_SAMPLES = 20000
PREP_VERSION = "1"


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
    srdf_text = generate_srdf(out / "fetch_planning.urdf", shipped_dir() / "fetch.srdf", SRDF_SAMPLES)
    tmp_srdf = out / ".fetch_planning.srdf.tmp"
    tmp_srdf.write_text(srdf_text)
    os.replace(tmp_srdf, out / "fetch_planning.srdf")


def generate_srdf(urdf: Path, shipped_srdf: Path, samples: int, seed: int = 0) -> str:
    """Disable self-collision checks between links that collide in every sampled configuration."""
    import mplib

    planner = mplib.Planner(urdf=str(urdf), srdf=str(shipped_srdf), move_group=END_EFFECTOR)
    names = list(planner.user_link_names)
    counts: dict[tuple[str, str], int] = {}
    rng = np.random.default_rng(seed)
    lower, upper = planner.joint_limits[:, 0], planner.joint_limits[:, 1]
    lower, upper = np.clip(lower, -math.pi, math.pi), np.clip(upper, -math.pi, math.pi)
    for _ in range(samples):
        q = rng.uniform(lower, upper)
        planner.robot.set_qpos(q, True)
        for collision in planner.planning_world.collide_full():
            a, b = sorted((collision.link_name1, collision.link_name2))
            counts[(a, b)] = counts.get((a, b), 0) + 1
    disabled = {pair for pair, n in counts.items() if n == samples}
    shipped = re.findall(r'link1="([^"]+)"\s+link2="([^"]+)"', shipped_srdf.read_text())
    disabled |= {tuple(sorted(p)) for p in shipped}  # type: ignore[misc]
    tree = ET.parse(urdf)
    for joint in tree.getroot().iter("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            pair = tuple(sorted((parent.get("link", ""), child.get("link", ""))))
            if all(p in names for p in pair):
                disabled.add(pair)  # type: ignore[arg-type]
    lines = ['<?xml version="1.0" ?>', '<robot name="fetch">']
    lines += [f'  <disable_collisions link1="{a}" link2="{b}" reason="Default"/>' for a, b in sorted(disabled)]
    lines.append("</robot>")
    log.info("SRDF: %d disabled pairs from %d samples", len(disabled), samples)
    return "\n".join(lines) + "\n"
