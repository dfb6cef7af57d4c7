"""How often a pull binds: every door of every fridge in sampled problems of a task, pulled from the
scene's initial state a few times with different seeds (`motion.pull.bind_pull`).

Doors whose pull fails at once for a reason no robot pose changes (no handle, already at its limit, its
swing hits something) are skipped, so the count is over doors the robot could open. Prints one line per
door (seed, model, door, initial angle, successes, and how many of them pushed the door on past square,
`motion/push.py`) and the totals. Run:
`.venv/bin/python scripts/bench_pulls.py two_fridge_in_real --problems 6 --tries 4`.
"""

import argparse
import time

import numpy as np


def main() -> None:
    from pigi_sapien.config.task import load_task
    from pigi_sapien.motion.context import Context
    from pigi_sapien.motion.pull import bind_pull
    from pigi_sapien.motion.results import Failure
    from pigi_sapien.paths import TASKS_DIR
    from pigi_sapien.world.realise import realise

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("task", help="a task name under tasks/, e.g. two_fridge_in_real")
    parser.add_argument("--problems", type=int, default=6)
    parser.add_argument("--tries", type=int, default=4)
    args = parser.parse_args()
    bound = tried = pushed = 0
    start = time.perf_counter()
    for seed in range(args.problems):
        realised = realise(load_task(TASKS_DIR / f"{args.task}.yaml"), seed)
        ctx = Context.create(realised.built, seed)
        initial = ctx.snapshot()
        for fridge in (o for o in realised.spec.objects if o.kind == "fridge"):
            for door, angle in fridge.doors:
                successes = attempts = pushes = 0
                for i in range(args.tries):
                    ctx.restore(initial)
                    ctx.rng = np.random.default_rng(100 + i)
                    result = bind_pull(ctx, fridge.name, door)
                    if isinstance(result, Failure) and result.blockers is not None:
                        break  # nothing the robot does opens this door from here
                    attempts += 1
                    successes += not isinstance(result, Failure)
                    pushes += not isinstance(result, Failure) and any(s.kind == "push" for s in result.segments)
                bound, tried, pushed = bound + successes, tried + attempts, pushed + pushes
                print(
                    f"seed {seed:3d} {fridge.model.key:18s} {door:6s} from {angle:5.2f} rad: {successes}/{attempts}"
                    f" ({pushes} pushed on)"
                )
    print(f"{args.task}: {bound}/{tried} pulls bound ({pushed} pushed on) in {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
