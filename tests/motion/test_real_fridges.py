"""Every shared real fridge in a scene: each closed door is pulled open by its handle, or, where the
geometry finds nothing a parallel gripper can hold, the pull fails at once naming the door; food goes
into every compartment the hand fits in, settles, and comes out again."""

from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.assets.catalog import entry_geometry, find_entry
from pigi_sapien.config.task import load_task
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.door_arc import DoorFrame
from pigi_sapien.motion.pick import bind_pick
from pigi_sapien.motion.place import bind_place, placeable
from pigi_sapien.motion.pull import bind_pull
from pigi_sapien.motion.results import Binding, Failure
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.realise import Realised, realise
from pigi_sapien.world.sampler import object_geometry
from tests.assets.test_spaces import REAL_FRIDGES

SAMPLES = 40  # one binding call's samples (refinement calls a binder again when it backtracks)


@pytest.mark.parametrize("key", REAL_FRIDGES)
def test_each_closed_door_is_pulled_open_by_its_handle(key: str, shared_partnet: Path, tmp_path: Path) -> None:
    realised = closed_scene(key, shared_partnet, tmp_path, 0)
    ctx = Context.create(realised.built, 0)
    start = ctx.snapshot()
    for door in object_geometry(realised.spec.object("fridge1")).doors:
        ctx.restore(start)
        result = bind_pull(ctx, "fridge1", door.name, samples=SAMPLES)
        if not door.handle_part:
            assert isinstance(result, Failure) and result.blockers == frozenset({f"fridge1:{door.name}"}), result
            continue
        assert isinstance(result, Binding), f"{door.name}: {result}"
        frame = DoorFrame(ctx, "fridge1", door.name)
        angle = float(realised.built.articulations["fridge1"].get_qpos()[frame.index])
        assert abs(angle - door.closed) > 0.5, f"{door.name} opened only to {angle:.2f} rad"


OPENED = 1.5  # radians
TRIES = 12  # pick-and-place attempts per compartment (refinement rebinds the pick when a place fails)
# (6 before issue 32: with the upper arm kept out of the head, MiniFridge/11709's compartments behind its
# glass doors took more; the placement found in space3 before put the arm through the head.)


def closed_scene(key: str, shared: Path, tmp_path: Path, seed: int) -> Realised:
    """A scene with the fridge, doors shut, on a table (or on the floor when full-size), food on the tables."""
    full = entry_geometry(find_entry(shared, key)).fridge_class == "full"
    where = "fridge_tables: [], floor_fridges: 1" if full else "fridge_tables: [1]"
    scene = f"{{{where}, foods_per_fridge: [0, 0], foods_per_table: [1, 1], door_closed_probability: 1.0}}"
    task = tmp_path / "t.yaml"
    task.write_text(
        f"task: t\ngoal: {{kind: holding, start: table}}\nscene: {scene}\n"
        f"assets: {{fridges: {{root: '{shared}', models: [{key}]}}}}\n"
    )
    return realise(load_task(task), seed)


def _opened(key: str, shared: Path, tmp_path: Path, seed: int) -> tuple[Realised, Context]:
    """The same scene with the fridge's doors opened wide."""
    realised = closed_scene(key, shared, tmp_path, seed)
    ctx = Context.create(realised.built, seed)
    for door in object_geometry(realised.spec.object("fridge1")).doors:
        frame = DoorFrame(ctx, "fridge1", door.name)
        q = realised.built.articulations["fridge1"].get_qpos()
        swing = door.open_limit - door.closed  # opened as a pull opens it: wide, but not flat against the side
        q[frame.index] = door.closed + float(np.sign(swing)) * min(0.85 * abs(swing), OPENED)
        ctx.set_articulation("fridge1", q)
    ctx.world.sync_object("fridge1")
    return realised, ctx


@pytest.mark.parametrize("key", REAL_FRIDGES)
def test_food_is_placed_into_and_picked_from_every_compartment(key: str, shared_partnet: Path, tmp_path: Path) -> None:
    """With the doors open, food from a table is put down in each compartment tall and open enough for
    the hand (`Space.reach_height`, `FETCH.hand_room`) that it fits in, settles there (`bind_place`
    simulates it), and is taken out again. The pick looks ahead to the place, as refinement's does."""
    realised, ctx = _opened(key, shared_partnet, tmp_path, 0)
    food = next(o for o in realised.spec.objects if o.kind == "food")
    size = (object_geometry(food).rest_bounds or object_geometry(food).bounds).size
    start = ctx.snapshot()
    failed = []
    for space in object_geometry(realised.spec.object("fridge1")).spaces:
        if space.reach_height < FETCH.hand_room or not space.holds(size):
            continue
        region, why = f"fridge1:{space.name}", ""
        for _ in range(TRIES):
            ctx.restore(start)
            picked = bind_pick(ctx, food.name, food.support or "", then=placeable(ctx, food.name, region))
            if isinstance(picked, Failure):
                why = f"pick from the table: {picked.reason}"
                continue
            placed = bind_place(ctx, food.name, region)
            if isinstance(placed, Failure):
                why = f"place: {placed.reason}"
                continue
            rest = np.asarray(realised.built.actors[food.name].pose.p)
            assert abs(rest[2] - _floor_height(realised, space.box.lo[2])) < 0.05, "not on the compartment's floor"
            taken = bind_pick(ctx, food.name, region)
            if isinstance(taken, Binding):
                why = ""
                break
            why = f"pick: {taken.reason}"
        if why:
            failed.append(f"{space.name} ({why})")
    assert not failed, f"{food.name} into {key}: {', '.join(failed)}"


def _floor_height(realised: Realised, floor: float) -> float:
    """A compartment floor's world height (the fridge stands upright: its frame only turns about z)."""
    return float(realised.spec.object("fridge1").pose.p[2]) + floor
