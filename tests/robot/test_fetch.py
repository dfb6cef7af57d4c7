import xml.etree.ElementTree as ET

import numpy as np

from pigi_sapien.robot.fetch import fetch_files
from pigi_sapien.robot.model import FETCH

ARM_JOINTS, BASE_JOINTS, END_EFFECTOR = FETCH.group("arm"), FETCH.group("base"), FETCH.end_effector
TUCKED_ARM = FETCH.keyframe("tucked").values(ARM_JOINTS)


def test_planning_urdf_has_no_continuous_joints_and_hulls_exist() -> None:
    files = fetch_files()
    root = ET.parse(files.planning_urdf).getroot()
    types = {j.get("name"): j.get("type") for j in root.iter("joint")}
    assert "continuous" not in types.values()
    assert types["root_z_rotation_joint"] == "revolute"
    for mesh in root.iter("mesh"):
        filename = mesh.get("filename", "")
        if filename.lower().endswith(".stl"):
            assert (files.planning_urdf.parent / f"{filename}.convex.stl").is_file()


def test_generated_srdf_disables_more_than_the_shipped_one() -> None:
    files = fetch_files()
    pairs = ET.parse(files.srdf).getroot().findall("disable_collisions")
    assert len(pairs) > 10


def test_mplib_loads_the_planning_files() -> None:
    import mplib

    files = fetch_files()
    planner = mplib.Planner(urdf=str(files.planning_urdf), srdf=str(files.srdf), move_group=END_EFFECTOR)
    names = planner.user_joint_names
    assert all(j in names for j in (*BASE_JOINTS, *ARM_JOINTS))
    # The tucked start configuration is free of self-collision with the generated SRDF.
    q = np.zeros(len(names))
    for joint, value in zip(ARM_JOINTS, TUCKED_ARM, strict=True):
        q[names.index(joint)] = value
    q[names.index("torso_lift_joint")] = 0.2
    assert planner.check_for_self_collision(qpos=q) == []


def test_sweep_radii_bound_how_far_any_robot_point_moves() -> None:
    """Every collision vertex moves at most sum(radius x |joint change|) over a small joint-space step."""
    import mplib

    from pigi_sapien.motion.shapes import RobotShapes

    SWEEP_RADII = dict(FETCH.sweep_radii)

    files = fetch_files()
    planner = mplib.Planner(urdf=str(files.planning_urdf), srdf=str(files.srdf), move_group=END_EFFECTOR)
    shapes = RobotShapes(planner.robot, files.planning_urdf)
    vertices = [np.asarray(o.get_collision_geometry().get_vertices()) for o in shapes.objects]  # type: ignore[attr-defined]
    names = list(planner.user_joint_names)
    weights = np.array([SWEEP_RADII.get(n, 0.0) for n in names])
    moving = weights > 0
    lower = np.clip(planner.joint_limits[:, 0], -np.pi, np.pi)
    upper = np.clip(planner.joint_limits[:, 1], -np.pi, np.pi)

    def points(q: np.ndarray) -> np.ndarray:
        shapes.place(q)
        placed = shapes.placed_objects()
        return np.concatenate(
            [v @ o.get_rotation().T + o.get_translation() for o, v in zip(placed, vertices, strict=True)]
        )

    rng = np.random.default_rng(1)
    for _ in range(100):
        q = rng.uniform(lower, upper)
        step = np.zeros(len(names))
        step[moving] = rng.normal(0.0, 0.01, int(moving.sum()))
        moved = float(np.max(np.linalg.norm(points(q + step) - points(q), axis=1)))
        assert moved <= float(np.dot(weights, np.abs(step))) + 1e-9


def test_finding_the_shipped_assets_imports_neither_mani_skill_nor_torch() -> None:
    """Every generation worker looks the assets up at its start: importing mani_skill for that cost ~4 s."""
    import subprocess
    import sys

    code = (
        "import sys; from pigi_sapien.robot.fetch import shipped_dir; assert (shipped_dir() / 'fetch.urdf').is_file(); "
        "print('mani_skill' in sys.modules, 'torch' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


# The upper arm swung over the head, the rest of the arm tucked, the torso at 0.2 m: the upper arm reaches
# into the head pan link (found by sampling; the visual meshes meet too, 22 mm deep, tested below).
ARM_MEETS_HEAD = {"shoulder_pan_joint": -0.86, "shoulder_lift_joint": -1.17, "upperarm_roll_joint": 2.61}


def _arm_meets_head(names: list[str]) -> np.ndarray:
    q = np.zeros(len(names))
    for joint, value in zip(ARM_JOINTS, TUCKED_ARM, strict=True):
        q[names.index(joint)] = value
    q[names.index("torso_lift_joint")] = 0.2
    for joint, value in ARM_MEETS_HEAD.items():
        q[names.index(joint)] = value
    return q


def test_the_arm_meeting_the_head_is_a_self_collision() -> None:
    """mani-skill's SRDF switches off the upper arm against the head pan and tilt links (issue 32: a carry
    move went 17.6 mm into the head); the generated SRDF checks the pair, and it is the only one that meets."""
    import mplib

    from pigi_sapien.robot.fetch import shipped_dir

    files = fetch_files()
    ours = mplib.Planner(urdf=str(files.planning_urdf), srdf=str(files.srdf), move_group=END_EFFECTOR)
    q = _arm_meets_head(list(ours.user_joint_names))
    pairs = {tuple(sorted((c.link_name1, c.link_name2))) for c in ours.check_for_self_collision(qpos=q)}
    assert pairs == {("head_pan_link", "upperarm_roll_link")}
    shipped = mplib.Planner(
        urdf=str(files.planning_urdf), srdf=str(shipped_dir() / "fetch.srdf"), move_group=END_EFFECTOR
    )
    assert shipped.check_for_self_collision(qpos=q) == []  # what the planner saw before


def test_the_visual_meshes_meet_where_the_planner_sees_the_arm_meet_the_head() -> None:
    """The independent replay check (visual meshes, its own choice of pairs) sees the same contact."""
    from pathlib import Path

    from pigi_sapien.config.task import load_task
    from pigi_sapien.world.realise import realise
    from tests.motion.replay_check import _body, _hull_depth, _place, _self_pairs

    realised = realise(load_task(Path("tasks/two_fridge_pick.yaml")), 0)  # keeps the scene alive
    robot = realised.built.robot
    names = [j.name for j in robot.active_joints]
    robot.set_qpos(_arm_meets_head(names))
    bodies = [b for b in (_body(link.name, link.entity) for link in robot.links) if b is not None]
    pairs = {(a.name, b.name): (a, b) for a, b in _self_pairs(robot, bodies)}
    pair = pairs.get(("head_pan_link", "upperarm_roll_link")) or pairs[("upperarm_roll_link", "head_pan_link")]
    a, b = pair
    depth = max(_hull_depth(a, _place(a), b, _place(b)), _hull_depth(b, _place(b), a, _place(a)))
    assert depth > 0.001


def test_the_srdf_switches_off_only_adjacent_guided_and_never_meeting_pairs() -> None:
    """Each disabled pair has its reason, and the reasons hold: adjacency and sliding joints from the URDF, and
    no "Never" pair meets in 2000 more configurations (another seed) on the URDF's meshes."""
    from pigi_sapien.robot.fetch import adjacent_links, collision_counts, guided_links, mesh_model

    files = fetch_files()
    reasons = {
        (p.get("link1", ""), p.get("link2", "")): p.get("reason")
        for p in ET.parse(files.srdf).getroot().findall("disable_collisions")
    }
    robot, world = mesh_model(files.planning_urdf)
    names = set(robot.get_fcl_model().get_collision_link_names())
    adjacent, guided = adjacent_links(files.planning_urdf, names), guided_links(files.planning_urdf, names)
    assert ("base_link", "bellows_link2") in adjacent  # the bellows is fixed to the torso, which slides in the base
    assert ("gripper_link", "wrist_roll_link") in adjacent
    assert ("l_gripper_finger_link", "r_gripper_finger_link") in guided
    assert ("head_pan_link", "upperarm_roll_link") not in reasons
    assert ("head_tilt_link", "upperarm_roll_link") not in reasons
    counts = collision_counts(robot, world, 2000, seed=12345)
    for pair, reason in reasons.items():
        assert reason in ("Adjacent", "Guided", "Never", "Always"), pair
        assert reason != "Adjacent" or pair in adjacent, pair
        assert reason != "Guided" or pair in guided, pair
        assert reason != "Never" or counts.get(pair, 0) == 0, f"{pair} meets in {counts[pair]} of 2000"
