"""Two doors meeting in the middle (French doors), each pulled open by its handle while the other stays shut
(issue 32: on a real two-door fridge every pull of the second door failed until the first was open). The
model is written here in the PartNet-Mobility layout: handles unnamed, found by geometry, and the doors'
panels either meeting with a gap or overlapping at the seam."""

from pathlib import Path

import pytest

from pigi_sapien.assets.catalog import entry_geometry, find_entry, load_catalog
from pigi_sapien.assets.urdf import Joint, Origin
from pigi_sapien.assets.writer import LinkSpec, ModelSpec, Part, box, write_model
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.door_arc import DoorFrame
from pigi_sapien.motion.model_check import check_model
from pigi_sapien.motion.pull import bind_pull
from pigi_sapien.motion.results import Binding
from pigi_sapien.world.sampler import object_geometry
from tests.motion.test_real_fridges import closed_scene

KEY = "Refrigerator/90002"


def write_french_doors(root: Path, overlap: float) -> None:
    """A 0.9 m wide, 0.95 m tall fridge with a shelf; door1 hinged on the left seen from the front, door2 on
    the right, each with a vertical bar 35 mm proud near the seam; door1's panel reaches `overlap` metres
    past the middle (into door2's panel when both are shut)."""
    wall, depth, width, height, door = 0.02, 0.6, 0.9, 0.95, 0.03
    half, grey = width / 2, (0.8, 0.8, 0.8)
    walls = [
        ((0, 0, 0), (wall, width, height)),
        ((0, 0, 0), (depth, width, wall)),
        ((0, 0, height - wall), (depth, width, height)),
        ((0, 0, 0), (depth, wall, height)),
        ((0, width - wall, 0), (depth, width, height)),
        ((wall, wall, height / 2 - 0.01), (depth - 0.03, width - wall, height / 2 + 0.01)),  # a shelf
    ]
    body = LinkSpec("link_0", [Part(f"xx-{i}", box(lo, hi), grey) for i, (lo, hi) in enumerate(walls)])
    body.semantic = ("heavy", "body")
    # Each door's frame: origin on its hinge line at the body's front face, +x outward.
    door1 = LinkSpec(
        "link_1",
        [
            Part("xx-10", box((0, -half - overlap, 0.002), (door, -0.002, height - 0.002)), grey),
            Part("xx-11", box((door, -half + 0.03, 0.35), (door + 0.035, -half + 0.05, 0.75)), grey),
        ],
        ("hinge", "door"),
    )
    door2 = LinkSpec(
        "link_2",
        [
            Part("xx-12", box((0, 0.002, 0.002), (door, half - 0.001, height - 0.002)), grey),
            Part("xx-13", box((door, half - 0.05, 0.35), (door + 0.035, half - 0.03, 0.75)), grey),
        ],
        ("hinge", "door"),
    )
    joints = [
        Joint("joint_0", "fixed", "base", "link_0"),
        Joint("joint_1", "revolute", "link_0", "link_1", Origin((depth, width, 0.0)), (0.0, 0.0, 1.0), 0.0, 1.9),
        Joint("joint_2", "revolute", "link_0", "link_2", Origin((depth, 0.0, 0.0)), (0.0, 0.0, -1.0), 0.0, 1.9),
    ]
    write_model(ModelSpec("french_doors", "Refrigerator", [body, door1, door2], joints), root / KEY)
    load_catalog.cache_clear()


@pytest.mark.parametrize("overlap", [0.0, 0.005], ids=["gap", "overlapping"])
def test_each_french_door_is_pulled_open_with_the_other_shut(tmp_path: Path, overlap: float) -> None:
    write_french_doors(tmp_path, overlap)
    report = check_model(find_entry(tmp_path, KEY))
    assert report.plannable, report.verdict
    assert [d.pullable for d in report.doors] == [True, True], [d.grip for d in report.doors]
    realised = closed_scene(KEY, tmp_path, tmp_path, 0)
    ctx = Context.create(realised.built, 0)
    start = ctx.snapshot()
    for door in object_geometry(realised.spec.object("fridge1")).doors:
        ctx.restore(start)  # the other door shut again
        result = bind_pull(ctx, "fridge1", door.name, samples=40)
        assert isinstance(result, Binding), f"{door.name}: {result}"
        frame = DoorFrame(ctx, "fridge1", door.name)
        angle = float(realised.built.articulations["fridge1"].get_qpos()[frame.index])
        assert abs(angle - door.closed) > 0.5, f"{door.name} opened only to {angle:.2f} rad"
        others = [d for d in object_geometry(realised.spec.object("fridge1")).doors if d.name != door.name]
        for other in others:  # the other door is still shut
            index = DoorFrame(ctx, "fridge1", other.name).index
            assert abs(float(realised.built.articulations["fridge1"].get_qpos()[index]) - other.closed) < 1e-6


@pytest.mark.parametrize("overlap", [0.0, 0.005], ids=["gap", "overlapping"])
def test_doors_overlapping_at_the_seam_ignore_each_other_and_stay_shut_while_the_scene_settles(
    tmp_path: Path, overlap: float
) -> None:
    """`assets/seams.py` finds the two door links whose pieces overlap when shut (none with a gap); the
    simulation lets them pass through each other, only each other (their own collision id, not the robot's),
    so PhysX does not push them open while the scene settles (it did by 0.09 rad with 5 mm of overlap)."""
    write_french_doors(tmp_path, overlap)
    geometry = entry_geometry(find_entry(tmp_path, KEY))
    assert geometry.seams == ((("link_1", "link_2"),) if overlap else ())
    realised = closed_scene(KEY, tmp_path, tmp_path, 0)
    fridge = realised.built.articulations["fridge1"]
    assert abs(fridge.get_qpos()).max() < 1e-4, fridge.get_qpos()
    groups = {link.name: [s.get_collision_groups() for s in link.get_collision_shapes()] for link in fridge.links}
    if overlap:
        (g1, *_), (g2, *_) = groups["link_1"], groups["link_2"]
        assert g1[2] & g2[2] and g1[3] == g2[3] != 0  # a shared ignore bit within the fridge's own id
        robot_ids = {
            s.get_collision_groups()[3] for link in realised.built.robot.links for s in link.get_collision_shapes()
        }
        assert g1[3] not in robot_ids
