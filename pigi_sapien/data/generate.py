"""Generate a dataset: label problems seed by seed on worker processes or a Ray cluster, and store each as
it arrives, so a run killed at any moment resumes where it stopped with nothing lost or duplicated.

Workers (`jobs.run_jobs`, long-lived: models and robot load once per worker) return records; only this
process writes, so the order in which workers finish never reaches the files: the same seeds give the
same bytes whatever the back-end and worker count (`run.json` aside).
"""

import hashlib
import logging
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
from pigi_sapien.data.settings import LabelSettings
from pigi_sapien.data.stats import ProblemSummary, label_counts, timing
from pigi_sapien.data.store import FORMAT, DatasetFolder, label_digest
from pigi_sapien.errors import PigiError
from pigi_sapien.jobs import Backend, connect_ray, cpu_count, run_jobs
from pigi_sapien.paths import REPO_DIR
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

    def run(self, seed: int) -> Outcome:
        spec = SceneSpec.from_json(self.scenes[seed]) if seed in self.scenes else None
        try:
            return seed, label_problem(self.config, seed, self.settings, spec), ""
        except PigiError as exc:  # the seed has no valid scene: recorded, not retried
            return seed, None, str(exc)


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
    args = (config.model_dump(mode="json"), settings, scenes)
    outcomes: Iterator[Outcome] = run_jobs(_Labeller, args, todo, workers, backend, address)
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


__all__ = ["GenerateReport", "code_version", "connect_ray", "cpu_count", "generate", "identity"]
