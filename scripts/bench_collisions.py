"""Benchmark: where a collision check's time goes, on the configurations refinement really checks.

Labels one problem's first skeletons while recording every configuration `CollisionWorld.collisions` or
`CollisionWorld.is_free` is asked about with nothing held, then replays them in the problem's initial scene and
prints, per check, the median over repeats of: the whole check (`collisions`), mplib placing the robot's shapes
(`set_qpos`), the compiled chain and boxes (`RobotShapes.place`, which leaves `set_qpos` to the first
narrow-phase test), the compiled pair tests plus FCL's narrow phase (the rest); then `is_free`, the check
motion planning makes (the same answer, without the list of contacts). Also prints how many checks labelling
made and how many asked about a configuration asked before (a cache's best case).

    .venv/bin/python scripts/bench_collisions.py [--task tasks/one_fridge_table_in.yaml] [--seed 1]
"""

import argparse
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pigi_sapien.config.task import load_task
from pigi_sapien.data.label import label_problem
from pigi_sapien.data.session import ProblemSession
from pigi_sapien.data.settings import LabelSettings
from pigi_sapien.motion.collision_world import Collision, CollisionWorld
from pigi_sapien.paths import TASKS_DIR


def _record(task: Path, seed: int, skeletons: int) -> tuple[list[np.ndarray], int, int]:
    """Configurations checked with nothing held; all checks; checks of a configuration already checked.

    Both kinds of check are recorded, `collisions` and (where the code has it) `is_free`."""
    free: list[np.ndarray] = []
    seen: set[bytes] = set()
    counts = [0, 0]
    original = CollisionWorld.collisions
    original_free = getattr(CollisionWorld, "is_free", None)

    def note(world: CollisionWorld, q: np.ndarray, ignore: tuple[str, ...] = (), ignore_held: bool = False) -> None:
        key = np.asarray(q, dtype=np.float64).tobytes() + str((world.held, ignore, ignore_held)).encode()
        counts[0] += 1
        counts[1] += key in seen
        seen.add(key)
        if world.held is None:
            free.append(np.array(q, dtype=np.float64))

    def recording(
        world: CollisionWorld, q: np.ndarray, ignore: tuple[str, ...] = (), ignore_held: bool = False
    ) -> list[Collision]:
        note(world, q, ignore, ignore_held)
        return original(world, q, ignore, ignore_held)

    def recording_free(world: CollisionWorld, q: np.ndarray) -> bool:
        note(world, q)
        return bool(original_free(world, q))  # type: ignore[misc]

    setattr(CollisionWorld, "collisions", recording)  # noqa: B010  (patched for the run only)
    if original_free is not None:
        setattr(CollisionWorld, "is_free", recording_free)  # noqa: B010
    try:
        label_problem(load_task(task), seed, LabelSettings(skeletons=skeletons))
    finally:
        setattr(CollisionWorld, "collisions", original)  # noqa: B010
        if original_free is not None:
            setattr(CollisionWorld, "is_free", original_free)  # noqa: B010
    return free, counts[0], counts[1]


def _per_call(qs: list[np.ndarray], check: Callable[[np.ndarray], object], repeats: int) -> float:
    """Median over repeats of the mean microseconds per configuration."""
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        for q in qs:
            check(q)
        times.append((time.perf_counter() - began) / len(qs) * 1e6)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", type=Path, default=TASKS_DIR / "one_fridge_table_in.yaml")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--skeletons", type=int, default=12, help="skeletons labelled to record configurations")
    parser.add_argument("--configurations", type=int, default=5000, help="replayed per repeat")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    recorded, checks, repeated = _record(args.task, args.seed, args.skeletons)
    qs = recorded[: args.configurations]
    world = ProblemSession.open(load_task(args.task), args.seed).ctx.world
    robot = world.robot
    whole = _per_call(qs, world.collisions, args.repeats)
    free = _per_call(qs, world.is_free, args.repeats)
    set_qpos = _per_call(qs, lambda q: robot.robot.set_qpos(q, True), args.repeats)
    place = _per_call(qs, robot.place, args.repeats)
    print(f"{args.task.stem} seed {args.seed}, {args.skeletons} skeletons: {checks} checks, {repeated} repeated")
    print(f"replayed {len(qs)} configurations x {args.repeats}, microseconds per check (median of repeats):")
    print(f"  whole check             {whole:7.1f}")
    print(f"  mplib set_qpos          {set_qpos:7.1f}")
    print(f"  chain and boxes         {place:7.1f}")
    print(f"  pair tests, narrow phase{whole - place - set_qpos:7.1f}")
    print(f"is_free (motion planning's check) {free:7.1f}")


if __name__ == "__main__":
    main()
