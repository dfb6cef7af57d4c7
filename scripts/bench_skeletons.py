"""Benchmark FORBID-SEARCH: time to k distinct skeletons on a two-fridge scene.

The scene is the first two_fridge_in seed with 2 fridges of 2 doors each, 2 tables and 3 food items.
Prints the median of 5 runs for k = 100 and k = 1000, and the time per skeleton.
Run: `.venv/bin/python scripts/bench_skeletons.py`.
"""

import statistics
import time

from pigi_sapien.config.task import load_task
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.domain.problem import Problem
from pigi_sapien.paths import TASKS_DIR
from pigi_sapien.planning.forbid_search import ForbidSearch
from pigi_sapien.world.sampler import layout_spec


def benchmark_problem() -> tuple[int, Problem]:
    config = load_task(TASKS_DIR / "two_fridge_in.yaml")
    for seed in range(200):
        problem = problem_from_spec(layout_spec(config, seed))
        kinds = [o.kind for o in problem.objects]
        if (kinds.count("fridge"), kinds.count("door"), kinds.count("table"), kinds.count("food")) == (2, 4, 2, 3):
            return seed, problem
    raise SystemExit("no seed below 200 gives the benchmark scene")


def main() -> None:
    seed, problem = benchmark_problem()
    spaces = sum(o.kind == "space" for o in problem.objects)
    print(f"two_fridge_in seed {seed}: 2 fridges, 4 doors, {spaces} spaces, 2 tables, 3 foods; goal {problem.goal[0]}")
    for k in (100, 1000):
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            batch = ForbidSearch(problem).next_batch(k)
            times.append(time.perf_counter() - t0)
        assert len(batch) == k, f"only {len(batch)} skeletons"
        median = statistics.median(times)
        print(
            f"k={k:5d}: median {median * 1000:7.1f} ms over 5 runs, {median / k * 1e6:6.1f} us per skeleton, "
            f"longest {max(len(s) for s in batch)} actions"
        )


if __name__ == "__main__":
    main()
