"""Benchmark PIGINet scoring inside the planner: medians over problems, printed.

For each of `--problems` sampled problems of the task (seeds from `--seed`), the first 100 skeletons
(FORBID-SEARCH, k = 100) are scored three ways:
- cold: the scene's crops rendered and encoded first (the cached pictures and features of these scenes
  are removed beforehand), as on the first batch of a problem the planner has never seen;
- disk: a new scorer bound to the scene, features read from the disk cache;
- warm: the same scorer again (features in memory): what every later batch costs.
One-time process costs (loading the checkpoint, the image encoder, the renderer) are paid on a throwaway
problem first and printed apart. Targets (issue 12): warm <= 30 ms, cold <= 1 s.

    .venv/bin/python scripts/bench_scoring.py --checkpoint checkpoints/two_fridge_in/piginet.pt \
        --task tasks/two_fridge_in.yaml --problems 10
"""

import argparse
import shutil
import statistics
import time
from pathlib import Path

from pigi_sapien.config.task import load_task
from pigi_sapien.data.images import SpecScene, images_folder
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.learning.features import features_path
from pigi_sapien.learning.scorer import PigiScorer
from pigi_sapien.planning.forbid_search import ForbidSearch
from pigi_sapien.world.realise import realise


def timed(fn: object, *args: object) -> float:
    start = time.perf_counter()
    fn(*args)  # type: ignore[operator]
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--checkpoint", type=Path, required=True)
    parser.add_argument("--task", type=Path, required=True)
    parser.add_argument("--problems", type=int, default=10)
    parser.add_argument("--seed", type=int, default=200000)
    parser.add_argument("-k", type=int, default=100)
    args = parser.parse_args()

    start = time.perf_counter()
    scorer = PigiScorer.load(args.checkpoint)
    config = load_task(args.task)
    cases = []
    for seed in range(args.seed - 1, args.seed + args.problems):  # the first one pays the one-time costs
        spec = realise(config, seed).spec
        problem = problem_from_spec(spec)
        skeletons = ForbidSearch(problem).next_batch(args.k)
        spec_json = spec.to_json()
        shutil.rmtree(images_folder(spec_json), ignore_errors=True)
        features_path(images_folder(spec_json).name, 1).unlink(missing_ok=True)
        cases.append((problem, skeletons, SpecScene(spec_json)))
    print(f"{len(cases)} problems sampled in {time.perf_counter() - start:.1f} s")

    start = time.perf_counter()
    first_problem, first_skeletons, first_scene = cases[0]
    scorer.with_scene(first_scene).score(first_problem, first_skeletons)  # type: ignore[attr-defined]
    print(f"one-time costs (checkpoint, encoders, renderer) with a first problem: {time.perf_counter() - start:.2f} s")

    cold, disk, warm, sizes = [], [], [], []
    for problem, skeletons, scene in cases[1:]:
        bound = scorer.with_scene(scene)
        cold.append(timed(bound.score, problem, skeletons))
        disk.append(timed(scorer.with_scene(scene).score, problem, skeletons))
        warm.append(min(timed(bound.score, problem, skeletons) for _ in range(5)))
        sizes.append(len(skeletons))
    ms = lambda xs: f"{1000 * statistics.median(xs):.0f} ms"  # noqa: E731
    print(f"skeletons per batch: median {statistics.median(sizes):.0f}")
    print(f"cold (render + encode + score): median {ms(cold)}, max {1000 * max(cold):.0f} ms  (target <= 1000 ms)")
    print(f"disk (features from the cache + score): median {ms(disk)}")
    print(f"warm (score only): median {ms(warm)}, max {1000 * max(warm):.0f} ms  (target <= 30 ms)")


if __name__ == "__main__":
    main()
