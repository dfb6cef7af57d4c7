"""A dataset's integrity: its files against its manifest, checked the same way by `pigi dataset verify`,
by a resumed `pigi generate` (before it writes anything) and by `pigi train` (before it trains).

A resumed run keeps only what the manifest vouches for: every problem the manifest lists must match its
checksums (a label flipped by hand stops the run, with nothing rewritten). A problem folder the manifest
does not list yet (a run killed between putting the folder in place and rewriting the manifest) is
adopted only if it is whole: every file there and readable.
"""

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pigi_sapien.data.record import PROBLEM_FILES, ProblemRecord
from pigi_sapien.data.stats import ProblemSummary
from pigi_sapien.data.store import (
    MANIFEST_FILE,
    PROBLEMS,
    DatasetFolder,
    label_digest,
    open_dataset,
    problem_name,
    sha256,
    stored_name,
)
from pigi_sapien.errors import PigiError

STORED_FILES = tuple(stored_name(n) for n in PROBLEM_FILES)
_ENTRY = re.compile(r"^" + PROBLEMS + r"/(\d{6,})/([^/]+)$")


class DatasetCorrupt(PigiError):
    """A dataset file is missing or does not match its checksum (exit 1: the data, not the command, is bad)."""

    exit_code = 1


@dataclass(frozen=True)
class Manifest:
    seeds: tuple[int, ...]
    files: dict[str, str]  # "problems/000017/skeletons.json.gz" -> sha256 of its JSON text
    skipped: dict[int, str]


def read_checked_manifest(folder: DatasetFolder) -> Manifest:
    """The manifest, refused (DatasetCorrupt) when it is unreadable, lists a path that is not a file of one
    of the dataset's problems (`../../x`), a file of a problem it does not list, or a wrong label digest."""
    path = folder.root / MANIFEST_FILE
    try:
        data = folder.read_manifest()
    except PigiError as exc:
        raise DatasetCorrupt(str(exc)) from None
    seeds_raw = data.get("seeds", [])
    if not isinstance(seeds_raw, list) or not all(isinstance(s, int) and s >= 0 for s in seeds_raw):
        raise DatasetCorrupt(f"{path}: 'seeds' is not a list of problem seeds")
    files: dict[str, Any] = data["files"]
    seeds = set(seeds_raw)
    for rel, digest in files.items():
        match = _ENTRY.match(rel)
        if match is None or match.group(2) not in STORED_FILES:
            raise DatasetCorrupt(f"{path}: lists {rel!r}, which is not a file of a problem of this dataset")
        if int(match.group(1)) not in seeds or match.group(1) != problem_name(int(match.group(1))):
            raise DatasetCorrupt(f"{path}: lists {rel!r}, a file of a problem it does not list")
        if not isinstance(digest, str):
            raise DatasetCorrupt(f"{path}: the checksum of {rel} is not a string")
    if label_digest(files) != data.get("label_digest"):
        raise DatasetCorrupt(f"{path}: its label_digest does not match its files")
    skipped_raw = data.get("skipped", {})
    skipped = {int(k): str(v) for k, v in skipped_raw.items()} if isinstance(skipped_raw, dict) else {}
    return Manifest(tuple(sorted(seeds)), dict(files), skipped)


def check_problem(folder: DatasetFolder, seed: int, files: dict[str, str]) -> None:
    """One listed problem's files against their checksums; DatasetCorrupt names the first that differs."""
    where = folder.problems / problem_name(seed)
    if not where.is_dir():
        raise DatasetCorrupt(f"{where}: missing (listed in {MANIFEST_FILE})")
    for name in STORED_FILES:
        rel = f"{PROBLEMS}/{where.name}/{name}"
        path = folder.root / rel
        if rel not in files:
            raise DatasetCorrupt(f"{where}: {MANIFEST_FILE} has no checksum of {name}")
        if not path.is_file() or path.is_symlink():
            raise DatasetCorrupt(f"{path}: missing")
        try:
            same = sha256(path) == files[rel]
        except (OSError, ValueError, UnicodeDecodeError) as exc:
            raise DatasetCorrupt(f"{path}: corrupt ({exc})") from None
        if not same:
            raise DatasetCorrupt(f"{path}: corrupt (its sha256 differs from {MANIFEST_FILE})")


def verify(folder: DatasetFolder) -> Manifest:
    """Every file the manifest lists matches it, every problem folder is listed and every listed one is there."""
    manifest = read_checked_manifest(folder)
    for seed in manifest.seeds:
        check_problem(folder, seed, manifest.files)
    listed = set(manifest.seeds)
    for seed in folder.seeds():
        if seed not in listed:
            raise DatasetCorrupt(f"{folder.problems / problem_name(seed)}: not in {MANIFEST_FILE}")
    return manifest


@dataclass
class ResumeState:
    """What a resumed run starts from: the problems it keeps, their checksums, the seeds skipped before."""

    summaries: dict[int, ProblemSummary]
    checksums: dict[str, str]
    skipped: dict[int, str]
    adopted: list[int]  # problems on disk that the manifest did not list yet


def resume_state(folder: DatasetFolder) -> ResumeState:
    """Check what is there before a resumed run writes anything (DatasetCorrupt, exit 1, names the first
    problem that does not match). A dataset without a manifest yet (killed before its first one) has every
    problem on disk adopted, if whole."""
    exists = (folder.root / MANIFEST_FILE).exists()
    manifest = read_checked_manifest(folder) if exists else Manifest((), {}, {})
    summaries: dict[int, ProblemSummary] = {}
    # read_checked_manifest lists only files of listed problems, and check_problem finds every one of each
    checksums = dict(manifest.files)
    for seed in manifest.seeds:
        try:
            check_problem(folder, seed, manifest.files)
        except DatasetCorrupt as exc:
            raise DatasetCorrupt(
                f"{exc}; nothing was changed: restore the file, or remove problem {seed}'s folder to label it again"
            ) from None
        summaries[seed] = ProblemSummary.of(_read(folder, seed))
    adopted = [s for s in folder.seeds() if s not in summaries]
    for seed in adopted:
        where = folder.problems / problem_name(seed)
        missing = [n for n in STORED_FILES if not (where / n).is_file()]
        if missing:
            raise DatasetCorrupt(f"{where}: not whole ({missing[0]} missing) and not in {MANIFEST_FILE}")
        summaries[seed] = ProblemSummary.of(_read(folder, seed))
        checksums.update(folder.checksums([seed]))
    return ResumeState(summaries, checksums, dict(manifest.skipped), adopted)


def _read(folder: DatasetFolder, seed: int) -> ProblemRecord:
    try:
        return folder.read(seed)
    except PigiError as exc:
        raise DatasetCorrupt(str(exc)) from None


def open_verified(path: str | Path) -> DatasetFolder:
    """A dataset for reading whose every file matches its manifest (`pigi train`'s inputs)."""
    folder = open_dataset(path)
    verify(folder)
    return folder
