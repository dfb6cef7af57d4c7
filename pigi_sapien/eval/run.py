"""The evaluation loop: every test problem of the experiment to a worker (`jobs.run_jobs`: long-lived
processes or Ray actors), each problem's rows written as it arrives, so a stopped run resumes where it was;
then results and report rebuilt from what is on disk.

Problems go out interleaved across the test sets (the first of each set, then the second, ...), so that a
run stopped early still covers every set.
"""

import hashlib
import logging
import platform
import time
from dataclasses import dataclass
from typing import Any

from tqdm import tqdm

from pigi_sapien.config.registry import TASK_SETS
from pigi_sapien.data.generate import code_version
from pigi_sapien.data.store import open_dataset
from pigi_sapien.eval.folder import GIFS, EvalFolder, write_atomic
from pigi_sapien.eval.spec import Experiment, checkpoint_path, repo_relative
from pigi_sapien.jobs import Backend, cpu_count, run_jobs

log = logging.getLogger(__name__)
FORMAT = 1


def test_problems(experiment: Experiment) -> list[tuple[str, int]]:
    """(task set, seed) of every problem the experiment evaluates, interleaved across the sets."""
    per_set = []
    for name in experiment.sets:
        seeds = open_dataset(TASK_SETS[name].test_set).seeds()
        per_set.append([(name, s) for s in seeds[: experiment.problems]])
    longest = max((len(p) for p in per_set), default=0)
    return [p[i] for i in range(longest) for p in per_set if i < len(p)]


def identity(experiment: Experiment) -> dict[str, Any]:
    """What the results depend on, checked when a run resumes: the experiment, the test sets' labels and
    the bytes of every model it scores with (a retrained checkpoint at the same path is another run, not
    one to resume)."""
    digests = {}
    for name in experiment.sets:
        manifest = open_dataset(TASK_SETS[name].test_set).read_manifest()
        digests[name] = manifest.get("label_digest", "")
    return {
        "format": FORMAT,
        "experiment": experiment.model_dump(mode="json"),
        "test_sets": digests,
        "models": model_digests(experiment),
    }


def model_digests(experiment: Experiment) -> dict[str, str]:
    """Repository-relative checkpoint path -> SHA-256 of its bytes (first 16 digits), for every model the
    experiment's learned planners score its sets with."""
    paths = {
        path
        for variant in experiment.planners
        for name in experiment.sets
        if (path := checkpoint_path(variant, TASK_SETS[name].task)) is not None
    }
    return {
        repo_relative(path): hashlib.sha256(path.read_bytes()).hexdigest()[:16] if path.is_file() else "missing"
        for path in sorted(paths)
    }


@dataclass
class RunReport:
    evaluated: int  # problems this run evaluated
    total: int  # problems in the folder now
    seconds: float


def run_experiment(
    experiment: Experiment,
    folder: EvalFolder,
    workers: int | None = None,
    backend: Backend = "local",
    address: str | None = None,
    progress: bool = True,
    command: str = "",
) -> RunReport:
    """Evaluate every problem the folder lacks; `command` (how it was started) goes into the folder's runs."""
    start = time.perf_counter()
    problems = test_problems(experiment)
    done = folder.done()
    todo = [p for p in problems if p not in done]
    if len(todo) < len(problems):
        log.warning("resuming: %d of %d problems already evaluated", len(problems) - len(todo), len(problems))
    if experiment.mode == "live":
        from pigi_sapien.eval.live import LiveWorker as Worker
    else:
        from pigi_sapien.eval.replay_worker import ReplayWorker as Worker  # type: ignore[assignment]
    code = code_version()
    machine = machine_description()
    # Each worker's share of the cores for torch: workers that each take every core slow one another down
    # (a model scoring on 2 threads beside another process on 2 cores ran several times slower).
    count = workers or cpu_count()
    threads = max(1, cpu_count() // count) if backend == "local" else 1
    outcomes = run_jobs(Worker, (experiment.model_dump(mode="json"), threads), todo, workers, backend, address)
    bar = tqdm(total=len(todo), unit="problem", disable=not progress or not todo, dynamic_ncols=True)
    evaluated = 0
    try:
        for set_name, seed, rows, extra in outcomes:
            for name, data in extra.pop("gifs", {}).items():
                (folder.root / GIFS).mkdir(exist_ok=True)
                write_atomic(folder.root / GIFS / name, data)
            folder.write(set_name, seed, rows, {"code": code, "machine": machine, **extra})
            evaluated += 1
            bar.update(1)
            bar.set_postfix_str(f"{set_name} {seed}: solved by {sum(r.solved for r in rows)} of {len(rows)}")
    finally:
        bar.close()
        close = getattr(outcomes, "close", None)
        if close is not None:
            close()
    seconds = time.perf_counter() - start
    if evaluated:
        folder.add_run({"command": command, "code": code, "machine": machine, "evaluated": evaluated,
                        "minutes": round(seconds / 60, 1), "workers": workers, "backend": backend})  # fmt: skip
    return RunReport(evaluated, len(folder.done()), seconds)


def machine_description() -> str:
    import os

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    try:
        with open("/proc/meminfo") as f:
            kib = int(f.readline().split()[1])
        memory = f", {kib / 2**20:.0f} GiB"
    except (OSError, ValueError, IndexError):
        memory = ""
    return (
        f"{platform.processor() or platform.machine()}, {cores} cores{memory}, {platform.system()} {platform.release()}"
    )
