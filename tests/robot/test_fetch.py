import xml.etree.ElementTree as ET

import numpy as np

from pigi_sapien.robot.fetch import ARM_JOINTS, BASE_JOINTS, END_EFFECTOR, TUCKED_ARM, fetch_files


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
    from pigi_sapien.robot.fetch import SWEEP_RADII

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
