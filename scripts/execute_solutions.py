"""Execute Baseline's solutions under physics (`pigi execute`) and count how many succeed.

For each task, the first N problems are planned with `pigi plan` (Baseline; or taken from OUT with
`--reuse`, e.g. the folders `scripts/check_solutions.py` wrote) and every solution is executed in the
task's ManiSkill3 environment: the trajectory followed by the joint controllers, the food held by friction,
doors pulled by the hand. Prints, per task: solutions, executions that succeed (`evaluate()`), the largest
tracking error, and every failure with the segment and cause `pigi execute` gives.
Run: `.venv/bin/python scripts/execute_solutions.py --problems 20 --reuse --out outputs/check_solutions`.
"""

import argparse
import json
import subprocess
import sys
from collections import Counter
from pathlib import Path

from check_solutions import REAL_TASKS, REPO, TASKS, planned

from pigi_sapien.jobs import run_jobs


class ExecuteWorker:
    def run(self, job: tuple[str, int, str, bool]) -> dict[str, object]:
        task, seed, out, reuse = job
        folder = planned(task, seed, out, reuse)
        if folder is None:
            return {"task": task, "seed": seed, "solved": False}
        cmd = [sys.executable, "-m", "pigi_sapien.cli.main", "execute", str(folder), "--no-gif"]
        done = subprocess.run([*cmd, "--out", str(folder / "execution")], capture_output=True, text=True, cwd=REPO)
        result = folder / "execution" / "execution.json"
        if not result.is_file():
            tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no output"]
            return {"task": task, "seed": seed, "solved": True, "error": tail[0]}
        return {"task": task, "seed": seed, "solved": True, **json.loads(result.read_text())}


def _recorded(task: str, seed: int, out: str) -> dict[str, object]:
    folder = Path(out) / f"{task}-{seed}"
    result = folder / "execution" / "execution.json"
    if not (folder / "trajectory.json").is_file():
        return {"task": task, "seed": seed, "solved": False}
    if not result.is_file():
        return {"task": task, "seed": seed, "solved": True, "error": "not executed"}
    return {"task": task, "seed": seed, "solved": True, **json.loads(result.read_text())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--problems", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default="outputs/execute_solutions")
    parser.add_argument("--tasks", nargs="*", default=None, help="default: the four tasks and the two real ones")
    parser.add_argument("--reuse", action="store_true", help="execute the solutions already in OUT, plan the rest")
    parser.add_argument("--summary", action="store_true", help="only print the table of the executions in OUT")
    args = parser.parse_args()
    if args.tasks is None:
        from pigi_sapien.paths import shared_partnet_dir

        args.tasks = [*TASKS, *(REAL_TASKS if shared_partnet_dir() is not None else ())]
    jobs = [(t, s, args.out, args.reuse) for t in args.tasks for s in range(args.problems)]
    if args.summary:
        results = [_recorded(*job[:3]) for job in jobs]
    else:
        results = list(run_jobs(ExecuteWorker, (), jobs, args.workers))
        Path(args.out).mkdir(parents=True, exist_ok=True)
        (Path(args.out) / "executions.json").write_text(json.dumps(results, indent=1) + "\n")
    head = f"{'task':26s} {'solved':>7s} {'succeeded':>10s} {'share':>6s}"
    print(f"{head} {'arm rad':>8s} {'base m':>7s} {'sideways':>9s}")
    for task in args.tasks:
        rows = [r for r in results if r["task"] == task]
        solved = [r for r in rows if r["solved"]]
        ran = [r for r in solved if "success" in r]
        good = [r for r in ran if r["success"]]
        arm = max((float(r["tracking"]["arm"]) for r in ran), default=0.0)  # type: ignore[index]
        base = max((float(r["tracking"]["base"]) for r in ran), default=0.0)  # type: ignore[index]
        side = max((float(r["sideways_speed"]) for r in ran), default=0.0)  # type: ignore[arg-type]
        share = len(good) / len(solved) if solved else 0.0
        row = f"{task:26s} {len(solved):3d}/{len(rows):<3d} {len(good):10d} {share:6.0%}"
        print(f"{row} {arm:8.3f} {base:7.3f} {side:9.2f}")
        causes: Counter[str] = Counter()
        for r in solved:
            if "error" in r:
                print(f"    seed {r['seed']}: execute failed to run: {r['error']}")
            elif not r["success"] or r["failure"]:
                failure: dict[str, object] = r["failure"] or {}  # type: ignore[assignment]
                verdict = "ok" if r["success"] else "FAILED"
                print(f"    seed {r['seed']}: {verdict} {failure.get('kind')}: {failure.get('cause')}")
                causes[str(failure.get("cause", "")).split(":")[0]] += 1
        if causes:
            print("    causes: " + ", ".join(f"{c} x{n}" for c, n in causes.most_common()))


if __name__ == "__main__":
    main()
