"""Benchmark dataset generation: labelled problems per hour on the whole machine, at K = 50.

For each task, `pigi generate`'s library path labels problems SEED.. into a temporary dataset with one
worker per core and prints: problems per hour (wall clock, whole machine), the median seconds per
problem, peak memory per worker, and the share of time per part (scene sampling, search, refinement and
binding by action kind). `--unshared` also labels the same problems with every skeleton refined from
scratch (the labels are the same byte for byte; the benchmark checks it) and prints what sharing saved.

Run on an otherwise idle machine: `.venv/bin/python scripts/bench_generate.py --problems 20`.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from pigi_sapien.config.task import load_task
from pigi_sapien.data.generate import cpu_count, generate, identity
from pigi_sapien.data.settings import LabelSettings
from pigi_sapien.data.stats import ProblemSummary, timing
from pigi_sapien.data.store import create_or_resume
from pigi_sapien.paths import TASKS_DIR


def run(
    task: str, seeds: list[int], settings: LabelSettings, workers: int, keep: Path | None = None
) -> tuple[float, list[ProblemSummary], str]:
    """Label the seeds into a new dataset (under `keep`, else a temporary folder): seconds, summaries, digest."""
    config = load_task(TASKS_DIR / f"{task}.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        out = keep if keep is not None else Path(tmp) / "ds"
        with create_or_resume(str(out), identity(config, seeds[0], settings)) as folder:
            if set(folder.seeds()) & set(seeds):
                raise SystemExit(f"{out} already holds some of these problems: the benchmark would not label them")
            start = time.perf_counter()
            generate(folder, config, seeds, settings, workers, progress=False)
            seconds = time.perf_counter() - start
            summaries = [ProblemSummary.of(folder.read(s)) for s in seeds]
            digest = str(folder.read_manifest()["label_digest"])
    return seconds, summaries, digest


def profile(task: str, seed: int, settings: LabelSettings) -> None:
    """Where one problem's labelling spends its time: pigi's functions by cumulative seconds."""
    import cProfile
    import pstats

    from pigi_sapien.data.label import label_problem

    config = load_task(TASKS_DIR / f"{task}.yaml")
    profiler = cProfile.Profile()
    profiler.runcall(label_problem, config, seed, settings)
    stats = pstats.Stats(profiler)
    stats.sort_stats("cumulative").print_stats(r"pigi_sapien/(motion|data)", 30)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--tasks", nargs="*", default=["one_fridge_table_in", "two_fridge_in"])
    parser.add_argument("--problems", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--skeletons", type=int, default=50)
    parser.add_argument("--workers", type=int, default=cpu_count())
    parser.add_argument("--unshared", action="store_true", help="also refine every skeleton from scratch")
    parser.add_argument(
        "--keep", default=None, help="write the (shared) datasets to KEEP/TASK/train instead of a temporary folder"
    )
    parser.add_argument(
        "--profile", action="store_true", help="instead: cProfile one problem (the first task, --seed) on one core"
    )
    args = parser.parse_args()
    if args.profile:
        profile(args.tasks[0], args.seed, LabelSettings(skeletons=args.skeletons))
        return
    seeds = list(range(args.seed, args.seed + args.problems))
    print(f"{args.problems} problems per task, K = {args.skeletons}, {args.workers} workers")
    for task in args.tasks:
        shared = LabelSettings(skeletons=args.skeletons)
        keep = Path(args.keep) / task / "train" if args.keep else None
        seconds, rows, digest = run(task, seeds, shared, args.workers, keep)
        t = timing(rows)
        per_problem = [sum(v for k, v in r.seconds if not k.startswith("bind ")) for r in rows]
        print(
            f"{task}: {3600 * len(rows) / seconds:.0f} problems/h on the machine "
            f"({len(rows)} in {seconds:.0f} s); median {statistics.median(per_problem):.1f} s per problem; "
            f"peak memory per worker {t['peak_rss_mb_max']:.0f} MB"
        )
        mean = statistics.mean(per_problem)
        print(
            f"  mean {mean:.1f} s per problem: {args.workers} workers never waiting would label "
            f"{3600 * args.workers / mean:.0f}/h (the rest is start-up and the last problems' tail)"
        )
        print("  time share: " + ", ".join(f"{k} {100 * v:.1f}%" for k, v in t["share"].items()))
        print(f"  shared prefixes saved {100 * t['shared_prefix_saving']:.1f}% of the refinement time")
        if args.unshared:
            alone_seconds, _, alone_digest = run(task, seeds, LabelSettings(args.skeletons, share_prefixes=False), 1)
            serial, _, _ = run(task, seeds, shared, 1)
            same = "same labels" if alone_digest == digest else "LABELS DIFFER"
            print(
                f"  one worker: shared prefixes {serial:.0f} s, every skeleton from scratch {alone_seconds:.0f} s "
                f"({100 * (1 - serial / alone_seconds):.0f}% saved; {same})"
            )


if __name__ == "__main__":
    main()
