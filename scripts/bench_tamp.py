"""Benchmark refinement and the Baseline planner on sampled problems of each task.

For every problem: BATCH-SORTED-TAMP with the Baseline scorer and a timeout; every refined skeleton's
time is logged with its outcome. Prints, per task: problems solved within the timeout, median planning
time, the total, median per-skeleton refinement time for feasible and for infeasible skeletons, and how
many skeletons the per-skeleton time cap (a safety net) stopped rather than the sample budget. A problem
not solved counts at its planning time (the timeout): a median over the solved ones alone would improve
when a planner fails more.

For tasks on real fridges (`tasks/*_real.yaml`) it also prints the median against the same task on the
generated fridges and a table per real fridge model.

Results go to OUT/results.jsonl, one line per problem, appended as each finishes, so an interrupted run
resumes where it stopped. Run: `.venv/bin/python scripts/bench_tamp.py --problems 20 --timeout 300`.
"""

import argparse
import json
import statistics
import time
from pathlib import Path
from typing import Any

from pigi_sapien.jobs import run_jobs

TASKS = ("one_fridge_table_pick", "two_fridge_pick", "one_fridge_table_in", "two_fridge_in")


class BenchWorker:
    """A long-lived worker (`pigi_sapien.jobs`): the robot's files and the planner's caches load once."""

    def run(self, job: tuple[str, int, float, bool]) -> dict[str, Any]:
        from pigi_sapien.config.task import load_task
        from pigi_sapien.data.session import ProblemSession, planner_budget
        from pigi_sapien.paths import TASKS_DIR
        from pigi_sapien.planning.scorers import BaselineScorer

        task, seed, timeout, backjump = job
        start = time.perf_counter()
        session = ProblemSession.open(load_task(TASKS_DIR / f"{task}.yaml"), seed)
        realised = session.realised
        result = session.plan(BaselineScorer(), planner_budget(backjump=backjump), timeout=timeout)
        return {
            "task": task,
            "seed": seed,
            "status": result.status,
            "backjump": backjump,
            "fridges": [o.model.key for o in realised.spec.objects if o.kind == "fridge"],
            "planning_seconds": result.total_seconds,
            "wall_seconds": time.perf_counter() - start,
            "false_positives": result.false_positives,
            "attempts": [
                {"length": len(a.skeleton), "feasible": a.feasible, "seconds": a.seconds, "reason": a.reason}
                for a in result.attempts
            ],
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--problems", type=int, default=20)
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--tasks", nargs="*", default=list(TASKS))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default="outputs/bench_tamp")
    parser.add_argument(
        "--no-backjump", action="store_true", help="chronological backtracking only (plain SAMPLE-PLAN)"
    )
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results_file = out / "results.jsonl"
    done: dict[tuple[str, int], dict[str, Any]] = {}
    if results_file.exists():
        for line in results_file.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                done[(row["task"], row["seed"])] = row
    jobs = [
        (t, s, args.timeout, not args.no_backjump)
        for t in args.tasks
        for s in range(args.problems)
        if (t, s) not in done
    ]
    print(f"{len(done)} problems already done, {len(jobs)} to run")
    with results_file.open("a") as sink:
        for row in run_jobs(BenchWorker, (), jobs, args.workers):
            done[(row["task"], row["seed"])] = row
            sink.write(json.dumps(row) + "\n")
            sink.flush()
            print(
                f"{row['task']:22s} seed {row['seed']:3d}: {row['status']:9s} {row['planning_seconds']:6.1f} s, "
                f"{len(row['attempts'])} refined",
                flush=True,
            )
    print(
        f"\n{'task':22s} {'solved':>8s} {'median plan s':>14s} {'total s':>8s} {'feasible skel s':>16s}"
        f" {'infeasible skel s':>18s} {'time-capped':>11s}"
    )
    for task in args.tasks:
        rows = [r for (t, _), r in done.items() if t == task and r["seed"] < args.problems]
        if not rows:
            continue
        solved = [r for r in rows if r["status"] == "solved"]
        feasible = [a["seconds"] for r in rows for a in r["attempts"] if a["feasible"]]
        infeasible = [a["seconds"] for r in rows for a in r["attempts"] if not a["feasible"]]
        # Skeletons the per-skeleton seconds (a safety net) stopped rather than the sample budget.
        capped = sum("time cap of" in a["reason"] for r in rows for a in r["attempts"])

        def med(values: list[float]) -> str:
            return f"{statistics.median(values):.2f} (n={len(values)})" if values else "-"

        plan_times = [r["planning_seconds"] for r in rows]
        print(
            f"{task:22s} {len(solved):3d}/{len(rows):<4d} {med(plan_times):>14s} {sum(plan_times):8.1f}"
            f" {med(feasible):>16s} {med(infeasible):>18s} {capped:11d}"
        )
    real_fridge_summary(args.tasks, done, args.problems)


def real_fridge_summary(tasks: list[str], done: dict[tuple[str, int], dict[str, Any]], problems: int) -> None:
    """For tasks on real fridges (`*_real`): the median against the same task on generated fridges, and
    per fridge model the problems it stood in and how many were solved."""
    medians = {}
    for task in tasks:
        times = [r["planning_seconds"] for (t, s), r in done.items() if t == task and s < problems]
        medians[task] = statistics.median(times) if times else None
    for task in tasks:
        base = task.removesuffix("_real")
        real, generated = medians.get(task), medians.get(base)
        if task.endswith("_real") and real and generated:
            print(f"{task}: median {real:.2f} s = {real / generated:.2f} x {base}'s {generated:.2f} s")
    models: dict[str, list[dict[str, Any]]] = {}
    for (task, seed), row in sorted(done.items()):
        if task.endswith("_real") and task in tasks and seed < problems:
            for key in set(row.get("fridges", [])):
                models.setdefault(key, []).append(row)
    if models:
        print(f"\n{'real fridge model':22s} {'problems':>9s} {'solved':>7s} {'median plan s':>14s}")
        for key, rows in sorted(models.items()):
            solved = sum(r["status"] == "solved" for r in rows)
            median = statistics.median(r["planning_seconds"] for r in rows)
            print(f"{key:22s} {len(rows):9d} {solved:7d} {median:14.2f}")


if __name__ == "__main__":
    main()
