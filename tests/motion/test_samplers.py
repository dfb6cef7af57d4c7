"""Where things are (`motion/samplers.py`): shut compartments, found from the doors' geometry and angles."""

import math
from pathlib import Path

import numpy as np

from pigi_sapien.config.task import load_task
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.door_arc import DoorFrame, set_door
from pigi_sapien.motion.pick import bind_pick
from pigi_sapien.motion.results import Binding, Failure
from pigi_sapien.motion.samplers import SHUT_GAP, shut_in
from pigi_sapien.world.realise import realise
from pigi_sapien.world.sampler import object_geometry


def test_a_compartment_is_shut_until_its_door_leaves_room_for_the_palm() -> None:
    config = load_task(Path("tasks/one_fridge_table_in.yaml"))
    config = config.model_copy(update={"scene": config.scene.model_copy(update={"door_closed_probability": 1.0})})
    realised = realise(config, 0)
    ctx = Context.create(realised.built, 0)
    target = realised.spec.goal.target or ""
    space = next(s for s in object_geometry(realised.spec.object("fridge1")).spaces if f"fridge1:{s.name}" == target)
    doors = frozenset(f"fridge1:{d}" for d in space.doors)
    assert doors and shut_in(realised.built, target) == doors
    assert shut_in(realised.built, "table1") is None
    frame = DoorFrame(ctx, "fridge1", space.doors[0])
    sign = float(np.sign(frame.door.open_limit - frame.door.closed))
    reach = float(np.linalg.norm(frame.door.handle_lever()))
    gap_angle = math.asin(SHUT_GAP / reach)  # the free edge SHUT_GAP out of the front
    set_door(ctx, frame, frame.door.closed + sign * 0.9 * gap_angle)
    assert shut_in(realised.built, target) == doors
    set_door(ctx, frame, frame.door.closed + sign * 1.1 * gap_angle)
    assert shut_in(realised.built, target) is None


def test_a_pick_from_a_shut_compartment_fails_at_once_naming_its_door() -> None:
    config = load_task(Path("tasks/one_fridge_table_pick.yaml"))
    config = config.model_copy(update={"scene": config.scene.model_copy(update={"door_closed_probability": 1.0})})
    realised = realise(config, 2)
    ctx = Context.create(realised.built, 0)
    food = realised.spec.goal.object
    region = realised.spec.object(food).support or ""
    shut = shut_in(realised.built, region)
    assert shut is not None
    result = bind_pick(ctx, food, region)
    assert isinstance(result, Failure) and result.blockers == shut and ctx.samples == 0, result
    # With its door open the same pick binds: the shut check is about the door, not the food.
    for door in shut:
        frame = DoorFrame(ctx, "fridge1", door.split(":")[1])
        set_door(ctx, frame, frame.door.closed + 1.4 * np.sign(frame.door.open_limit - frame.door.closed))
    assert shut_in(realised.built, region) is None
    assert isinstance(bind_pick(ctx, food, region), Binding)
