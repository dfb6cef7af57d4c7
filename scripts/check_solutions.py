"""Plan the benchmark's problems with `pigi plan` and replay every solution through the independent check
(`tests/motion/replay_check.py`: visual meshes, finger penetration, limits by finite differences).

Prints, per task: problems solved, solutions with any robot-scene contact, solutions with a self-contact
deeper than 1 mm and the deepest one, the deepest finger penetration into food and into a handle, and
solutions breaking a limit.
Run: `.venv/bin/python scripts/check_solutions.py --problems 20` (on 2 cores a few minutes per generated task, about
30 per real one);
`--reuse` checks the solutions already in OUT again instead of planning them (after a change to the checker,
or to resume) and plans only the problems that have none.
"""

import argparse
import json
import subprocess
import sys
from pathlib import Path

from pigi_sapien.jobs import run_jobs

REPO = Path(__file__).resolve().parents[1]
TASKS = ("one_fridge_table_pick", "two_fridge_pick", "one_fridge_table_in", "two_fridge_in")
REAL_TASKS = ("one_fridge_table_in_real", "two_fridge_in_real")  # need ../shared/partnet_mobility


class CheckWorker:
    """A long-lived worker (`pigi_sapien.jobs`); each problem is planned by its own `pigi plan` process."""

    def run(self, job: tuple[str, int, str, bool]) -> dict[str, object]:
        return run_one(job)


def planned(task: str, seed: int, out: str, reuse: bool) -> Path | None:
    """The folder of `pigi plan`'s Baseline solution of the problem (planned now unless `reuse` finds one),
    or None when it is not solved."""
    folder = Path(out) / f"{task}-{seed}"
    if not (reuse and (folder / "trajectory.json").is_file()):
        cmd = [sys.executable, "-m", "pigi_sapien.cli.main", "plan", f"tasks/{task}.yaml", "--seed", str(seed)]
        done = subprocess.run([*cmd, "--no-gif", "--out", str(folder)], capture_output=True, text=True, cwd=REPO)
        if done.returncode != 0:
            return None
    return folder


def run_one(job: tuple[str, int, str, bool]) -> dict[str, object]:
    sys.path.insert(0, str(REPO))
    from tests.motion.replay_check import check_solution

    task, seed, out, reuse = job
    folder = planned(task, seed, out, reuse)
    if folder is None:
        return {"task": task, "seed": seed, "solved": False}
    report = check_solution(folder)
    return {
        "task": task,
        "seed": seed,
        "solved": True,
        "contacts": report.contacts[:3],
        "finger_mm": 1000 * report.finger_penetration,
        "handle_mm": 1000 * report.handle_penetration,
        "limits": report.limit_violations[:3],
        "self_mm": 1000 * report.self_penetration,
        "self_contacts": report.self_contacts[:3],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--problems", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default="outputs/check_solutions")
    parser.add_argument("--tasks", nargs="*", default=None, help="default: the four tasks and the two real ones")
    parser.add_argument("--reuse", action="store_true", help="check the solutions already in OUT, plan the rest")
    args = parser.parse_args()
    if args.tasks is None:
        from pigi_sapien.paths import shared_partnet_dir

        args.tasks = [*TASKS, *(REAL_TASKS if shared_partnet_dir() is not None else ())]
    jobs = [(t, s, args.out, args.reuse) for t in args.tasks for s in range(args.problems)]
    results = list(run_jobs(CheckWorker, (), jobs, args.workers))
    (Path(args.out) / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    print(
        f"{'task':22s} {'solved':>7s} {'contact':>8s} {'self > 1 mm':>12s} {'self mm':>8s} {'finger mm':>10s} "
        f"{'handle mm':>10s} {'limits':>7s}"
    )
    for task in args.tasks:
        rows = [r for r in results if r["task"] == task]
        solved = [r for r in rows if r["solved"]]
        contact = sum(bool(r["contacts"]) for r in solved)
        broke = sum(bool(r["limits"]) for r in solved)
        selfs = sum(bool(r["self_contacts"]) for r in solved)
        deepest = max((float(r["self_mm"]) for r in solved), default=0.0)  # type: ignore[arg-type]
        finger = max((float(r["finger_mm"]) for r in solved), default=0.0)  # type: ignore[arg-type]
        handle = max((float(r["handle_mm"]) for r in solved), default=0.0)  # type: ignore[arg-type]
        print(
            f"{task:22s} {len(solved):3d}/{len(rows):<3d} {contact:8d} {selfs:12d} {deepest:8.2f} {finger:10.2f} "
            f"{handle:10.2f} {broke:7d}"
        )
        for r in solved:
            if r["contacts"] or r["limits"] or r["self_contacts"]:
                print(f"    seed {r['seed']}: {r['contacts']} {r['self_contacts']} {r['limits']}")


if __name__ == "__main__":
    main()
