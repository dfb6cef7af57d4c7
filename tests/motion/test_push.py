"""Pushing a pulled door further open (`motion/push.py`): a full-size fridge's wide door, pulled about square
to the front, fences off the floor in front of it; it is pushed on, with the fingertips on its inner face."""

from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
import sapien

from pigi_sapien.assets.catalog import entry_geometry, load_catalog
from pigi_sapien.config.task import load_task
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.door_arc import HANDLE_ANGLE_TOLERANCE, HANDLE_TOLERANCE, DoorFrame, set_door
from pigi_sapien.motion.fingers import finger_joint
from pigi_sapien.motion.grasps import offset
from pigi_sapien.motion.kinematics import pose_error
from pigi_sapien.motion.pull import HOLD_TOLERANCE, bind_pull
from pigi_sapien.motion.push import TOUCH, blocked_share, calls_for_push
from pigi_sapien.motion.results import Binding
from pigi_sapien.paths import TASKS_DIR
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.realise import Realised, realise
from pigi_sapien.world.sampler import object_geometry
from tests.motion.test_real_fridges import closed_scene

PRESSING = 0.005  # metres
PUSHED_ON = ["open", "move", "approach", "push", "retreat"]  # a push alone: the hand opens, the robot walks round


def full_size_fridges(shared: Path) -> list[str]:
    return [e.key for e in load_catalog(shared) if e.kind == "fridge" and entry_geometry(e).fridge_class == "full"]


def _wide_door(realised: Realised, ctx: Context) -> DoorFrame:
    """The door of fridge1 whose leaf, pulled square, blocks the most of the floor in front of the fridge."""
    doors = [DoorFrame(ctx, "fridge1", d.name) for d in object_geometry(realised.spec.object("fridge1")).doors]
    doors = [d for d in doors if d.door.handle_part]
    return max(doors, key=lambda d: blocked_share(ctx, d, d.door.closed + 1.3 * np.sign(d.door.open_limit)))


def test_generated_doors_on_tables_are_not_in_the_way() -> None:
    """A generated fridge's door on a table swings above the table's top, clear of the wheeled base: it is
    never pushed."""
    realised = realise(load_task(TASKS_DIR / "one_fridge_table_in.yaml"), 0)
    ctx = Context.create(realised.built, 0)
    for door in object_geometry(realised.spec.object("fridge1")).doors:
        frame = DoorFrame(ctx, "fridge1", door.name)
        for angle in (1.12, 1.4, 1.6):
            assert blocked_share(ctx, frame, door.closed + angle * np.sign(door.open_limit)) == 0.0


def _wide_doors(shared: Path, tmp_path: Path) -> Iterator[tuple[str, Context, DoorFrame, float]]:
    """For each full-size shared fridge, alone with its doors shut: (model, context, its wide door, the
    sign of the door's opening direction)."""
    keys = full_size_fridges(shared)
    if not keys:
        pytest.skip(f"no full-size real fridge under {shared}")
    for key in keys:
        realised = closed_scene(key, shared, tmp_path, 0)
        ctx = Context.create(realised.built, 0)
        door = _wide_door(realised, ctx)
        yield key, ctx, door, float(np.sign(door.door.open_limit - door.door.closed))


def _first_pull(ctx: Context, door: DoorFrame, wanted: Callable[[Binding], bool]) -> Binding | None:
    """The first of 6 seeded `bind_pull`s from the current scene that gives a binding `wanted` accepts."""
    start = ctx.snapshot()
    for seed in range(6):
        ctx.restore(start)
        ctx.rng = np.random.default_rng(seed)
        result = bind_pull(ctx, "fridge1", door.door.name)
        if isinstance(result, Binding) and wanted(result):
            return result
    return None


def test_a_full_size_door_is_pushed_out_of_the_way(shared_partnet: Path, tmp_path: Path) -> None:
    for key, ctx, door, sign in _wide_doors(shared_partnet, tmp_path):
        shut = door.door.closed
        square, pushed_on = (blocked_share(ctx, door, shut + sign * a) for a in (1.3, 2.3))
        assert square >= 0.5, f"{key}: the door about square to the front leaves room at {1 - square:.0%} of bases"
        assert pushed_on < square / 2, f"{key}: pushed on, the door still fences off {pushed_on:.0%} of bases"
        set_door(ctx, door, shut)
        pushed = _first_pull(ctx, door, lambda b: b.segments[-2].kind == "push")
        assert pushed is not None, f"{key}: no pull of {door.name} was pushed on in 6 tries"
        _check_push(ctx, door, pushed, sign)


def _check_push(ctx: Context, door: DoorFrame, binding: Binding, sign: float) -> None:
    """The push leaves the door well past square, where it stays; the hand presses the leaf from its inner
    side all along (it touches the door, nothing else), and every segment starts where the one before ended."""
    final = float(ctx.built.articulations["fridge1"].get_qpos()[door.index])
    assert sign * (final - door.door.closed) > 2.0 and abs(final - binding.values["a"][0]) <= HOLD_TOLERANCE
    for before, after in zip(binding.segments, binding.segments[1:], strict=False):
        assert np.allclose(before.path[-1], after.path[0], atol=1e-6), f"{after.kind} starts elsewhere"
    push = binding.segments[-2]
    assert push.door_angles is not None and push.keep is not None
    world = ctx.world
    approach = binding.segments[-3]
    assert approach.kind == "approach"
    set_door(ctx, door, float(push.door_angles[0]))
    end = np.asarray(world.end_effector_pose(approach.path[-1]).p)
    for q in approach.path:  # the fingers touch the leaf only on the approach's last centimetre
        if np.linalg.norm(np.asarray(world.end_effector_pose(q).p) - end) > TOUCH + 0.002:
            assert world.collisions(q) == [], "the hand meets the door before the fingertips reach its face"
    first = world.end_effector_pose(push.path[0]).to_transformation_matrix()
    pressed = np.linalg.inv(door.motion(float(push.door_angles[0]))) @ first  # in the door's frame
    fingers = finger_joint(world.joint_names, push.path[0])
    for q, angle in zip(push.path, push.door_angles, strict=True):
        set_door(ctx, door, float(angle))
        hand = world.end_effector_pose(q)
        position, turn = pose_error(hand, sapien.Pose(door.motion(float(angle)) @ pressed))
        assert position <= 2 * HANDLE_TOLERANCE and turn <= 2 * HANDLE_ANGLE_TOLERANCE
        hits = world.collisions(q)
        assert all(c.obstacle == door.name and c.robot_link in FETCH.holding_links for c in hits), hits
        # The fingertips press the leaf: 5 mm further along the push they would be inside it.
        deeper = world.hand_collisions(offset(hand, -PRESSING), held=False, fingers=fingers)
        assert any(c.obstacle == door.name for c in deeper), f"the hand is off the leaf at {angle:.2f} rad"
    set_door(ctx, door, final)


def test_a_door_left_in_the_way_is_pushed_on_without_a_pull(shared_partnet: Path, tmp_path: Path) -> None:
    """A wide door that already stands open in the robot's way is pushed on from its inner face: pulled
    from there, its leaf meets the arm reaching round to the handle."""
    for key, ctx, door, sign in _wide_doors(shared_partnet, tmp_path):
        ajar = door.door.closed + sign * 1.0
        assert calls_for_push(ctx, door, ajar), f"{key}: {door.name} at 1 rad is not in the way"
        set_door(ctx, door, ajar)
        pushed = _first_pull(ctx, door, lambda b: [s.kind for s in b.segments] == PUSHED_ON)
        assert pushed is not None, f"{key}: {door.name} at 1 rad was not pushed on, unpulled, in 6 tries"
        _check_push(ctx, door, pushed, sign)
