"""How many of a model's validation "budget 0s" (skeletons refinement gave up on for samples or retries,
not refuted) bind when refinement gets a larger budget, and what the model scored them.

    .venv/bin/python scripts/budget_zeros.py checkpoints/one_fridge_table_in/piginet.pt --scale 4 --count 60

The validation problems are the checkpoint's own (its datasets, split by its training seed), so the scores
are the ones its model card's metrics were computed from. A sample of `--count` budget 0s (seeded) is refined
again with the label settings' samples and retries times `--scale` (the same seeded draws first, then
more), one problem per worker (`pigi_sapien.jobs`, spawned: the parent holds torch's threads). `--scale 1` reproduces
the dataset's labels (a check of the set-up).
"""

import argparse
import random
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.data.settings import LabelSettings
from pigi_sapien.data.store import open_dataset
from pigi_sapien.data.training_set import load_training_problems
from pigi_sapien.jobs import run_jobs
from pigi_sapien.learning.checkpoint import load_checkpoint
from pigi_sapien.learning.train import predict, prior_threshold, split_problems

Job = tuple[str, int, list[int], int, float]  # dataset path, seed, skeleton indices, scale, cap seconds


class RefineWorker:
    """A long-lived worker (`pigi_sapien.jobs`; spawned: the parent holds torch's threads)."""

    def run(self, job: Job) -> list[tuple[int, int, str, float, bool]]:
        return _refine(job)


def _refine(job: Job) -> list[tuple[int, int, str, float, bool]]:
    """(skeleton index, label, how it ended, seconds, whether it ended as the dataset's label did) for each
    skeleton of one problem, with a scaled budget."""
    from pigi_sapien.data.session import ProblemSession
    from pigi_sapien.motion.refine import BoundPlan, Budget, sample_plan
    from pigi_sapien.world.spec import SceneSpec

    path, seed, indices, scale, cap = job
    folder = open_dataset(path)
    dataset = folder.identity
    config = TaskConfig.model_validate(dataset["task"])
    settings = LabelSettings(**dataset["settings"])
    record = folder.read(seed)
    session = ProblemSession.rebuild(config, seed, SceneSpec.from_json(record.spec_json))  # the labelled scene
    initial = session.ctx.snapshot()
    budget = Budget(seconds=cap, samples=settings.samples * scale, retries=settings.retries * scale)
    out = []
    for index in indices:
        began = time.perf_counter()
        outcome = sample_plan(session.ctx, session.problem, record.labels[index].skeleton, budget)
        seconds = time.perf_counter() - began
        session.ctx.restore(initial)
        ended = "" if isinstance(outcome, BoundPlan) else outcome.ended
        out.append((index, int(not ended), ended, seconds, ended == record.labels[index].ended))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", type=Path)
    parser.add_argument("--scale", type=int, default=4, help="budget multiplier for samples and retries")
    parser.add_argument("--count", type=int, default=60, help="budget 0s to refine again")
    parser.add_argument("--seed", type=int, default=0, help="which budget 0s are drawn")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--cap", type=float, default=LabelSettings().seconds * 4, help="wall-clock safety net")
    args = parser.parse_args()
    if args.scale < 1 or args.count < 1 or args.workers < 1:
        parser.error("--scale, --count and --workers must be at least 1")

    checkpoint = load_checkpoint(args.checkpoint)
    info: dict[str, Any] = checkpoint.info
    paths = [d["path"] for d in info["datasets"]]
    problems, _ = load_training_problems(paths, info["training"]["views"], images=True, progress=False)
    # Which dataset each problem came from: load_training_problems keeps dataset then seed order.
    origin = [(path, seed) for path in paths for seed in open_dataset(path).seeds()]
    where = {id(p): origin[i] for i, p in enumerate(problems)}
    _, validation = split_problems(problems, info["training"]["validation"], info["training"]["seed"])
    items = [(p, i) for p in validation for i in range(len(p.skeletons))]
    scores = predict(checkpoint.model, [(p.inputs, p.skeletons[i]) for p, i in items])
    score = {(id(p), i): float(s) for (p, i), s in zip(items, scores, strict=True)}
    zeros = [(p, i) for p, i in items if p.labels[i] == 0 and p.certainties[i] == "budget"]
    threshold = prior_threshold(info["pos_weight"])
    print(
        f"{args.checkpoint}: {len(validation)} validation problems, {len(items)} skeletons, {len(zeros)} budget 0s; "
        f"prior threshold {threshold:.3f}"
    )
    chosen = random.Random(args.seed).sample(zeros, min(args.count, len(zeros)))
    by_problem: dict[tuple[str, int], list[int]] = defaultdict(list)
    problem_of: dict[tuple[str, int], Any] = {}
    for p, i in chosen:
        by_problem[where[id(p)]].append(i)
        problem_of[where[id(p)]] = p
    jobs: list[Job] = [
        (path, seed, sorted(ix), args.scale, args.cap) for (path, seed), ix in sorted(by_problem.items())
    ]
    rows = []
    agree = 0
    for job, results in zip(jobs, run_jobs(RefineWorker, (), jobs, args.workers, ordered=True), strict=True):
        p = problem_of[(job[0], job[1])]
        for index, label, ended, seconds, same in results:
            rows.append((label, score[(id(p), index)], ended, seconds))
            agree += same
            print(
                f"  {job[0]} seed {job[1]} skeleton {index}: {'bound' if label else ended}, "
                f"score {score[(id(p), index)]:.3f}, {seconds:.1f} s"
            )
    _summary(rows, args.scale, threshold)
    print(f"  ended as in the dataset: {agree} of {len(rows)}")


def _summary(rows: list[tuple[int, float, str, float]], scale: int, threshold: float) -> None:
    bound = np.array([r[0] for r in rows], bool)
    scores = np.array([r[1] for r in rows])
    high = scores >= threshold
    print(f"budget x{scale}: {bound.sum()} of {len(rows)} budget 0s bind ({bound.mean():.1%})")
    for name, mask in (("bind", bound), ("still 0", ~bound)):
        if mask.any():
            print(
                f"  {name}: {mask.sum()}, scored at or above the prior threshold {high[mask].sum()} "
                f"({high[mask].mean():.0%}), median score {np.median(scores[mask]):.3f}"
            )
    endings: dict[str, int] = defaultdict(int)
    for _, _, how, _ in rows:
        endings[how or "bound"] += 1
    print("  how they ended: " + ", ".join(f"{k} {v}" for k, v in sorted(endings.items())))
    print(f"  seconds per skeleton: median {np.median([r[3] for r in rows]):.1f}, total {sum(r[3] for r in rows):.0f}")


if __name__ == "__main__":
    main()
