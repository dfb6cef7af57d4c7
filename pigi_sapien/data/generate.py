"""Generate a dataset: label problems seed by seed on worker processes or a Ray cluster, and store each as
it arrives, so a run killed at any moment resumes where it stopped with nothing lost or duplicated.

Workers return records; only this process writes, so the order in which workers finish never reaches the
files: the same seeds give the same bytes whatever the back-end and worker count (`run.json` aside).
"""

import ctypes
import gc
import hashlib
import logging
import os
import signal
import socket
import subprocess
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from tqdm import tqdm

from pigi_sapien import __version__
from pigi_sapien.config.task import TaskConfig
from pigi_sapien.data.integrity import ResumeState, resume_state
from pigi_sapien.data.label import label_problem
from pigi_sapien.data.record import ProblemRecord
from pigi_sapien.data.settings import Backend, LabelSettings
from pigi_sapien.data.stats import ProblemSummary, label_counts, timing
from pigi_sapien.data.store import FORMAT, DatasetFolder, label_digest
from pigi_sapien.errors import PigiError
from pigi_sapien.paths import REPO_DIR
from pigi_sapien.signals import signals_deferred
from pigi_sapien.world.spec import SceneSpec

log = logging.getLogger(__name__)
# What a worker sends back: the record, or the reason its seed has no scene (a config that cannot be met).
Outcome = tuple[int, ProblemRecord | None, str]


def identity(
    config: TaskConfig, first_seed: int, settings: LabelSettings, scenes: dict[int, str] | None = None
) -> dict[str, Any]:
    """What a dataset's labels depend on, recorded in `dataset.json` and checked when a run resumes. With
    `scenes` (seed -> a recorded `spec.json`), the digest of those scenes as well."""
    out = {
        "format": FORMAT,
        "task": config.model_dump(mode="json"),
        "first_seed": first_seed,
        "settings": settings.identity(),
    }
    if scenes is not None:
        text = "\n".join(f"{seed}:{spec}" for seed, spec in sorted(scenes.items()))
        out["scenes"] = hashlib.sha256(text.encode()).hexdigest()
    return out


def code_version() -> str:
    """The package version and, in a git checkout, the commit (with `+dirty` for uncommitted changes)."""
    try:
        commit = subprocess.run(
            ["git", "-C", str(REPO_DIR), "rev-parse", "--short=10", "HEAD"], capture_output=True, text=True, timeout=10
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(REPO_DIR), "status", "--porcelain", "--untracked-files=no", "pigi_sapien"],
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return __version__
    return f"{__version__}+{commit}{'-dirty' if dirty else ''}" if commit else __version__


class _Labeller:
    """A worker's state: the validated task and settings (caches of models and robot stay warm across seeds)."""

    def __init__(self, config_data: dict[str, Any], settings: LabelSettings, scenes: dict[int, str] | None) -> None:
        self.config = TaskConfig.model_validate(config_data)
        self.settings = settings
        self.scenes = scenes or {}  # seed -> a recorded spec.json to label instead of sampling the seed's scene

    def label(self, seed: int) -> Outcome:
        spec = SceneSpec.from_json(self.scenes[seed]) if seed in self.scenes else None
        try:
            return seed, label_problem(self.config, seed, self.settings, spec), ""
        except PigiError as exc:  # the seed has no valid scene: recorded, not retried
            return seed, None, str(exc)


_worker: _Labeller | None = None


def _init_local(config_data: dict[str, Any], settings: LabelSettings, scenes: dict[int, str] | None) -> None:
    global _worker
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    _worker = _Labeller(config_data, settings, scenes)


def _label_local(seed: int) -> Outcome:
    assert _worker is not None
    return _worker.label(seed)


def _die_with_parent() -> None:
    """Linux: the kernel kills this worker when the parent dies (kill -9 included), so none keeps running."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _local(
    config: TaskConfig, settings: LabelSettings, seeds: list[int], workers: int, scenes: dict[int, str] | None
) -> Iterator[Outcome]:
    import multiprocessing

    context = multiprocessing.get_context("spawn")
    initargs = (config.model_dump(mode="json"), settings, scenes)
    pool = context.Pool(workers, _init_local, initargs, maxtasksperchild=None)
    results = pool.imap_unordered(_label_local, seeds)
    try:
        while True:  # not `yield from` / `for`: their iterator would stay referenced until after `finally`
            try:
                outcome = next(results)
            except StopIteration:
                return
            yield outcome
    except BaseException as exc:
        # A Ctrl-C raised inside the pool's iterator holds its frame (in the traceback, and in the IndexError
        # it interrupted, as __context__), and so the pool: drop both, so that the pool is freed below.
        exc.__traceback__ = None
        exc.__context__ = None
        raise
    finally:
        # Stop the workers and free the pool's queues now, so that their semaphores are released before
        # pigi exits (pigi leaves by os._exit on Ctrl-C; otherwise multiprocessing's resource tracker
        # warns about leaked semaphores after pigi's last line).
        with signals_deferred():  # a second Ctrl-C does not cut the pool's shutdown short
            pool.terminate()
            pool.join()
            del results, pool
            gc.collect()


def _ray(
    config: TaskConfig,
    settings: LabelSettings,
    seeds: list[int],
    workers: int | None,
    address: str | None,
    scenes: dict[int, str] | None,
) -> Iterator[Outcome]:
    """One actor per worker (default: per CPU of the cluster), each with one CPU and warm caches."""
    import ray
    from ray.util import ActorPool

    if not ray.is_initialized():
        connect_ray(address, workers)
    try:
        available = int(ray.cluster_resources().get("CPU", 1))
        count = min(workers or available, available)
        actor = ray.remote(num_cpus=1)(_Labeller)
        actors = [actor.remote(config.model_dump(mode="json"), settings, scenes) for _ in range(max(1, count))]
        pool = ActorPool(actors)
        yield from pool.map_unordered(lambda a, seed: a.label.remote(seed), seeds)
    finally:
        ray.shutdown()


def connect_ray(address: str | None, workers: int | None) -> None:
    """Start a local Ray (`workers` CPUs) or join the cluster at `address`; one line if that fails. The CLI
    calls it before the output folder is made, so a wrong address leaves nothing behind."""
    try:
        import ray
    except ImportError:
        raise PigiError("--backend ray needs the ray package (pip install 'ray==2.60.1')") from None
    if address and address != "auto":
        _reachable(address)  # ray.init retries an unreachable address for minutes
    try:
        if address:
            ray.init(address=address, logging_level=logging.WARNING)
        else:
            ray.init(num_cpus=workers or cpu_count(), include_dashboard=False, logging_level=logging.WARNING)
    except (ConnectionError, RuntimeError, ValueError, OSError) as exc:
        where = f"the Ray cluster at {address}" if address else "a local Ray"
        raise PigiError(f"--backend ray: cannot start or reach {where}: {' '.join(str(exc).split())}") from None


def _reachable(address: str) -> None:
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise PigiError(f"--address {address}: expected HOST:PORT of a Ray head node (or 'auto')")
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except OSError as exc:
        raise PigiError(f"--address {address}: no Ray head node answers there ({exc.strerror or exc})") from None


@dataclass
class GenerateReport:
    labelled: int  # problems labelled by this run
    skipped: dict[int, str]  # seeds without a valid scene, with the reason
    total: int  # problems in the dataset now
    seconds: float
    counts: dict[str, Any]


def generate(
    folder: DatasetFolder,
    config: TaskConfig,
    seeds: list[int],
    settings: LabelSettings,
    workers: int | None = None,
    backend: Backend = "local",
    address: str | None = None,
    progress: bool = True,
    scenes: dict[int, str] | None = None,
    resume: ResumeState | None = None,
) -> GenerateReport:
    """Label every seed the dataset lacks and store each as it arrives; the manifest follows each one.
    `workers`: processes (default one per core), or Ray actors (default one per CPU of the cluster).
    `scenes`: seed -> a recorded `spec.json` (another dataset's) to label instead of sampling the seed.
    `resume`: what `data.integrity.resume_state` found (checked here when not given): a problem that does
    not match the manifest stops the run before anything is written."""
    start = time.perf_counter()
    code = code_version()
    state = resume if resume is not None else resume_state(folder)
    summaries, checksums, skipped = dict(state.summaries), dict(state.checksums), dict(state.skipped)
    todo = [s for s in seeds if s not in summaries and s not in skipped]
    if len(todo) < len(seeds):
        log.warning("resuming: %d of %d problems already there", len(seeds) - len(todo), len(seeds))
    if state.adopted:
        log.warning("adopted %d whole problems the manifest did not list yet", len(state.adopted))
    outcomes: Iterator[Outcome] = iter(())  # nothing to do: no workers started
    if todo and backend == "local":
        outcomes = _local(config, settings, todo, workers or cpu_count(), scenes)
    elif todo:
        outcomes = _ray(config, settings, todo, workers, address, scenes)
    bar = tqdm(total=len(todo), unit="problem", disable=not progress or not todo, dynamic_ncols=True)
    labelled = 0
    try:
        for seed, record, why in outcomes:
            if record is None:
                skipped[seed] = why
                log.warning("seed %d skipped: %s", seed, why)
            else:
                record.run["code"] = code
                checksums.update(folder.write(record))
                summaries[seed] = ProblemSummary.of(record)
                labelled += 1
            _write_manifest(folder, summaries, checksums, skipped)
            bar.update(1)
            counts = label_counts(summaries.values())
            hours = (time.perf_counter() - start) / 3600
            bar.set_postfix_str(f"feasible {100 * counts['positive_share']:.1f}%, {labelled / hours:.0f} problems/h")
    finally:
        bar.close()
        close = getattr(outcomes, "close", None)
        if close is not None:
            close()  # stops the workers now (pool or Ray), not when the generator is collected
    _write_manifest(folder, summaries, checksums, skipped)
    counts = label_counts(summaries.values())
    return GenerateReport(labelled, skipped, len(summaries), time.perf_counter() - start, counts)


def _write_manifest(
    folder: DatasetFolder, summaries: dict[int, ProblemSummary], checksums: dict[str, str], skipped: dict[int, str]
) -> None:
    """Everything in it is a function of the labels, except `code` (the versions that made them)."""
    ordered = [summaries[s] for s in sorted(summaries)]
    folder.write_manifest(
        {
            "format": FORMAT,
            "task": folder.identity["task"]["task"],
            "identity": folder.identity,
            "seeds": [s.seed for s in ordered],
            "skipped": {str(k): v for k, v in sorted(skipped.items())},
            "counts": label_counts(ordered),
            "code": timing(ordered)["code_versions"],
            "label_digest": label_digest(checksums),
            "files": dict(sorted(checksums.items())),
        }
    )


def cpu_count() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
