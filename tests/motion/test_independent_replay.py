"""Solved plans replayed densely against the visual meshes by an independent checker (`replay_check`)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.motion.replay_check import check_solution
from tests.motion.test_push import full_size_fridges

REPO = Path(__file__).resolve().parents[2]


def _solve(tmp_path: Path, task: str | Path, seed: int) -> Path:
    path = task if isinstance(task, Path) else Path(f"tasks/{task}.yaml")
    out = tmp_path / f"{path.stem}-{seed}"
    cmd = [sys.executable, "-m", "pigi_sapien.cli.main", "plan", str(path), "--seed", str(seed)]
    result = subprocess.run(
        [*cmd, "--no-gif", "--out", str(out)], capture_output=True, text=True, cwd=REPO, timeout=900
    )
    assert result.returncode == 0, result.stdout + result.stderr
    return out


def _assert_faithful(folder: Path) -> None:
    report = check_solution(folder)
    assert report.samples > 100
    assert report.contacts == [], report.contacts[:5]
    assert report.finger_penetration <= 0.002, f"fingers {report.finger_penetration * 1000:.1f} mm into food"
    assert report.handle_penetration <= 0.002, f"fingers {report.handle_penetration * 1000:.1f} mm into a handle"
    assert report.limit_violations == [], report.limit_violations[:5]
    assert report.self_contacts == [], report.self_contacts[:5]


def test_a_solved_pick_is_physically_faithful(tmp_path: Path) -> None:
    _assert_faithful(_solve(tmp_path, "one_fridge_table_pick", 2))


@pytest.mark.slow
@pytest.mark.parametrize("task", ["one_fridge_table_in", "two_fridge_in"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_solved_pick_and_place_plans_are_physically_faithful(tmp_path: Path, task: str, seed: int) -> None:
    _assert_faithful(_solve(tmp_path, task, seed))


@pytest.mark.slow
def test_the_retreat_clears_a_placed_food_where_it_settled(tmp_path: Path) -> None:
    """one_fridge_table_in seed 12: the tomato put in the fridge rolls a few millimetres as it settles; the hand
    going back out passed 7 mm through it when only the rise was checked against its settled pose."""
    _assert_faithful(_solve(tmp_path, "one_fridge_table_in", 12))


def test_a_pick_behind_a_door_pushed_on_is_physically_faithful(tmp_path: Path, shared_partnet: Path) -> None:
    """A full-size real fridge on the floor, its doors shut, food inside: the plan pulls the door, pushes it
    on with the fingertips on its inner face (`motion/push.py`) and picks the food; replayed, the hand
    touches only the door it presses, the fingers at most 2 mm into it."""
    full = full_size_fridges(shared_partnet)
    if not full:
        pytest.skip(f"no full-size real fridge under {shared_partnet}")
    task = tmp_path / "pushed_pick.yaml"
    task.write_text(
        "task: pushed_pick\ngoal: {kind: holding, start: fridge}\n"
        "scene: {tables: 1, fridge_tables: [], floor_fridges: 1, foods_per_fridge: [1, 1], foods_per_table: [0, 0],"
        " door_closed_probability: 1.0}\n"
        f"assets: {{fridges: {{root: '{shared_partnet}', models: [{', '.join(full)}]}}}}\n"
    )
    for seed in range(3):
        folder = _solve(tmp_path, task, seed)
        kinds = [s["kind"] for s in json.loads((folder / "trajectory.json").read_text())["segments"]]
        if "push" in kinds:
            break
    assert "push" in kinds, f"no plan of seeds 0-2 pushed a door on: {kinds}"
    _assert_faithful(folder)


def test_the_checker_sizes_primitive_visual_shapes() -> None:
    """Some real models draw a part as a URDF box (Fridge/11299's and Fridge/10905's handle links): SAPIEN keeps
    a primitive's vertices for a unit shape, so the checker must scale them by the shape's own size, or a
    10 cm box becomes a 2 m one that every robot link touches."""
    import numpy as np
    import sapien

    from tests.motion.replay_check import _vertex_scale

    material = sapien.render.RenderMaterial()
    shapes = {
        (0.1, 0.2, 0.02): sapien.render.RenderShapeBox([0.05, 0.1, 0.01], material),
        (0.06, 0.06, 0.06): sapien.render.RenderShapeSphere(0.03, material),
        (0.3, 0.08, 0.08): sapien.render.RenderShapeCylinder(0.04, 0.15, material),
        (0.38, 0.08, 0.08): sapien.render.RenderShapeCapsule(0.04, 0.15, material),
    }
    for size, shape in shapes.items():
        vertices = np.concatenate([np.asarray(p.vertices) for p in shape.parts]) * _vertex_scale(shape)
        assert np.allclose(np.ptp(vertices, axis=0), size, atol=1e-3), (type(shape).__name__, np.ptp(vertices, axis=0))


def test_a_food_picked_twice_is_held_by_each_pick_s_own_grasp() -> None:
    """Placed on a table and picked again, a food is held by the second pick's grasp only in the second hold:
    the checker keeps each food's grasps and placements in the plan's order."""
    from tests.motion.replay_check import _parse_values

    plan = {
        "actions": [
            "move(q0, q1*)",
            "pick(butter1, fridge2:space1; p1, q1*, g1*, t1*)",
            "place(butter1, table1; p1*, q2*, g1*, t2*)",
            "pick(butter1, table1; p1*, q4*, g3*, t4*)",
            "place(butter1, fridge1:space3; p2*, q5*, g3*, t5*)",
        ],
        "values": {
            "g1*": [0.0, 0.0, 0.036, 1.0, 0.0, 0.0, 0.0],
            "g3*": [0.018, 0.002, 0.037, 0.0, 0.0, 0.0, 1.0],
            "p1*": [0.4, -0.2, 0.8, 1.0, 0.0, 0.0, 0.0],
            "p2*": [0.2, 0.2, 1.0, 1.0, 0.0, 0.0, 0.0],
        },
    }
    import numpy as np

    grasps, places = _parse_values(plan)
    assert np.allclose([g.p for g in grasps["butter1"]], [[0.0, 0.0, 0.036], [0.018, 0.002, 0.037]])
    assert np.allclose([p.p for p in places["butter1"] if p is not None], [[0.4, -0.2, 0.8], [0.2, 0.2, 1.0]])
