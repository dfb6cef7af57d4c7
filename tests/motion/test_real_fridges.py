"""Every shared real fridge in a scene: each closed door is pulled open by its handle, or, where the
geometry finds nothing a parallel gripper can hold, the pull fails at once naming the door."""

from pathlib import Path

import pytest

from pigi_sapien.assets.catalog import entry_geometry, find_entry
from pigi_sapien.config.task import load_task
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.pull import DoorFrame, bind_pull
from pigi_sapien.motion.results import Binding, Failure
from pigi_sapien.world.realise import realise
from pigi_sapien.world.sampler import object_geometry
from tests.assets.test_spaces import REAL_FRIDGES

SAMPLES = 40  # one binding call's samples (refinement calls a binder again when it backtracks)


@pytest.mark.parametrize("key", REAL_FRIDGES)
def test_each_closed_door_is_pulled_open_by_its_handle(key: str, shared_partnet: Path, tmp_path: Path) -> None:
    task = tmp_path / "t.yaml"
    full = entry_geometry(find_entry(shared_partnet, key)).fridge_class == "full"  # stands on the floor
    where = "fridge_tables: [], floor_fridges: 1" if full else "fridge_tables: [1]"
    scene = f"{{{where}, foods_per_fridge: [0, 0], foods_per_table: [1, 1], door_closed_probability: 1.0}}"
    task.write_text(
        f"task: t\ngoal: {{kind: holding, start: table}}\nscene: {scene}\n"
        f"assets: {{fridges: {{root: '{shared_partnet}', models: [{key}]}}}}\n"
    )
    realised = realise(load_task(task), 0)
    ctx = Context.create(realised.built, 0)
    start = ctx.snapshot()
    for door in object_geometry(realised.spec.object("fridge1")).doors:
        ctx.restore(start)
        result = bind_pull(ctx, "fridge1", door.name, samples=SAMPLES)
        if not door.handle_part:
            assert isinstance(result, Failure) and result.blockers == {f"fridge1:{door.name}"}, result
            continue
        assert isinstance(result, Binding), f"{door.name}: {result}"
        frame = DoorFrame(ctx, "fridge1", door.name)
        angle = float(realised.built.articulations["fridge1"].get_qpos()[frame.index])
        assert abs(angle - door.closed) > 0.5, f"{door.name} opened only to {angle:.2f} rad"
