"""A dataset on disk: one folder per problem, written whole by one rename, and a manifest of checksums.

    DIR/.pigi-output.json        pigi wrote this folder (`pigi generate`); other commands refuse it
    DIR/dataset.json             what the labels depend on: task config, first seed, settings (a resumed
                                 run must match it)
    DIR/manifest.json            counts and a sha256 of every file; rewritten after every problem
    DIR/problems/000017/         problem seed 17: spec, problem, skeletons and plan (.json.gz), run.json

A problem folder is staged as `problems/.000017.tmp-PID` and renamed into place once every file is on
disk, so after a kill at any moment a problem is there whole or not at all; a resumed run removes
stale staging folders and labels only the seeds that are missing (`data.integrity` first checks what it
keeps against the manifest). One run at a time holds `DIR/.lock`, which it removes when it made it.
"""

import contextlib
import fcntl
import gzip
import hashlib
import json
import os
import re
import shutil
import zlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pigi_sapien.data.record import LABEL_FILES, PROBLEM_FILES, ProblemRecord, dump_json
from pigi_sapien.errors import PigiError
from pigi_sapien.signals import signals_deferred
from pigi_sapien.storage.guard import MARKER, OutputError, check_target, read_marker

DATASET_FILE = "dataset.json"
MANIFEST_FILE = "manifest.json"
PROBLEMS = "problems"
LOCK = ".lock"
FORMAT = 1
_PROBLEM = re.compile(r"^\d{6,}$")
_STAGING = re.compile(r"^\.\d{6,}\.tmp-\d+$")


def problem_name(seed: int) -> str:
    return f"{seed:06d}"


def stored_name(name: str) -> str:
    """Label files are stored gzipped (a problem's 50 skeletons are ~100 kB of JSON, ~3 kB gzipped)."""
    return f"{name}.gz" if name in LABEL_FILES else name


def read_text(path: Path) -> str:
    """A stored file's JSON text (gunzipped); ValueError when it is not whole."""
    data = path.read_bytes()
    if path.suffix == ".gz":
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError, zlib.error) as exc:
            raise ValueError(f"not a whole gzip file ({exc})") from None
    return data.decode()


def sha256(path: Path) -> str:
    """The checksum of a stored file's content (of the JSON text, so independent of the zlib in use)."""
    return hashlib.sha256(read_text(path).encode()).hexdigest()


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with tmp.open("w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


@dataclass
class DatasetFolder:
    root: Path
    identity: dict[str, Any]

    @property
    def problems(self) -> Path:
        return self.root / PROBLEMS

    def seeds(self) -> list[int]:
        """Seeds whose problem folder is in place (so complete: folders appear whole)."""
        if not self.problems.is_dir():
            return []
        return sorted(int(p.name) for p in self.problems.iterdir() if _PROBLEM.match(p.name) and p.is_dir())

    def write(self, record: ProblemRecord) -> dict[str, str]:
        """Put the record's folder in place in one rename; its files' checksums."""
        final = self.problems / problem_name(record.seed)
        staging = self.problems / f".{problem_name(record.seed)}.tmp-{os.getpid()}"
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir()
        sums = {}
        for name, text in record.files().items():
            data = text.encode()
            stored = stored_name(name)
            with (staging / stored).open("wb") as f:
                f.write(gzip.compress(data, mtime=0) if stored.endswith(".gz") else data)
                f.flush()
                os.fsync(f.fileno())
            sums[f"{PROBLEMS}/{final.name}/{stored}"] = hashlib.sha256(data).hexdigest()
        os.rename(staging, final)  # fails if another run put it there: nothing is overwritten
        _fsync_dir(self.problems)
        return sums

    def read(self, seed: int) -> ProblemRecord:
        folder = self.problems / problem_name(seed)
        if not folder.is_dir():
            raise PigiError(f"{self.root}: no problem {seed} (seeds here: {_span(self.seeds())})")
        try:
            files = {n: read_text(folder / stored_name(n)) for n in PROBLEM_FILES if (folder / stored_name(n)).exists()}
            return ProblemRecord.from_files(files)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise PigiError(f"{folder}: unreadable problem ({exc}); run `pigi dataset verify {self.root}`") from None

    def records(self) -> Iterator[ProblemRecord]:
        for seed in self.seeds():
            yield self.read(seed)

    def checksums(self, seeds: list[int]) -> dict[str, str]:
        out = {}
        for seed in seeds:
            folder = self.problems / problem_name(seed)
            for name in map(stored_name, PROBLEM_FILES):
                out[f"{PROBLEMS}/{folder.name}/{name}"] = sha256(folder / name)
        return out

    def write_manifest(self, manifest: dict[str, Any]) -> None:
        _write_atomic(self.root / MANIFEST_FILE, dump_json(manifest))

    def read_manifest(self) -> dict[str, Any]:
        path = self.root / MANIFEST_FILE
        try:
            data = json.loads(path.read_text())
        except FileNotFoundError:
            raise PigiError(f"{path}: missing (a run that has not labelled a problem yet?)") from None
        except (OSError, ValueError) as exc:
            raise PigiError(f"{path}: unreadable ({exc})") from None
        if not isinstance(data, dict) or not isinstance(data.get("files"), dict):
            raise PigiError(f"{path}: not a dataset manifest (no 'files' object)")
        return data


def label_digest(checksums: dict[str, str]) -> str:
    """One sha256 over the label files' checksums: equal for equal labels, whatever the run's timings."""
    labels = {stored_name(n) for n in LABEL_FILES}
    lines = [f"{path} {digest}" for path, digest in sorted(checksums.items()) if path.rsplit("/", 1)[1] in labels]
    return hashlib.sha256("\n".join(lines).encode()).hexdigest()


def open_dataset(path: str | Path) -> DatasetFolder:
    """An existing dataset, for reading (`pigi dataset ...`)."""
    root = Path(path).expanduser()
    if not root.is_dir():
        raise PigiError(f"{path}: no such dataset folder")
    try:
        identity = json.loads((root / DATASET_FILE).read_text())
    except FileNotFoundError:
        raise PigiError(f"{path}: not a pigi dataset (no {DATASET_FILE}; make one with `pigi generate`)") from None
    except (OSError, ValueError) as exc:
        raise PigiError(f"{root / DATASET_FILE}: unreadable ({exc})") from None
    if not isinstance(identity, dict):
        raise PigiError(f"{root / DATASET_FILE}: not a dataset description")
    if not _is_dataset(root):
        raise PigiError(f"{path}: not a pigi dataset (no {MARKER} of `pigi generate`; make one with `pigi generate`)")
    return DatasetFolder(root, identity)


@contextlib.contextmanager
def create_or_resume(raw: str, identity: dict[str, Any], option: str = "--out") -> Iterator[DatasetFolder]:
    """The dataset at `raw`: a new one, or the one a run with the same identity began (resumed).

    Refused with one line before any work: a path pigi must not write, a dataset made with other
    settings (the field is named), one another run is writing. A new folder that never received a
    problem is removed again when the run fails. Ctrl-C and SIGTERM are held while the folder and its lock
    are set up and taken down, so neither is left half done."""
    existing = check_dataset_target(raw, identity, option)
    opened: _Opened | None = None
    try:
        with signals_deferred():
            opened = _open_for_writing(raw, identity, option, existing)
        yield opened.folder
    except BaseException:
        if opened is not None:
            with signals_deferred():
                _remove_own_staging(opened.folder)
                if opened.created and not opened.folder.seeds():
                    _remove_new(opened.folder, opened.made)  # nothing labelled: leave no trace
        raise
    finally:
        if opened is not None:
            with signals_deferred():
                opened.release()


@dataclass
class _Opened:
    folder: DatasetFolder
    created: bool
    made: list[Path]  # folders this run made, deepest first
    lock_fd: int
    made_lock: bool

    def release(self) -> None:
        if self.made_lock:  # a run leaves the dataset as it found it: no lock file of its own behind
            with contextlib.suppress(OSError):
                (self.folder.root / LOCK).unlink()
        with contextlib.suppress(OSError):
            os.close(self.lock_fd)


def _open_for_writing(raw: str, identity: dict[str, Any], option: str, existing: DatasetFolder | None) -> _Opened:
    target = Path(os.path.abspath(Path(raw).expanduser()))
    made: list[Path] = []
    if existing is not None:
        folder = existing
    else:
        made = [p for p in (target, *target.parents) if not p.exists()]  # deepest first
        try:
            target.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{option} {raw} cannot be created: {exc.strerror or exc}") from None
        folder = DatasetFolder(target, identity)
    lock_path = target / LOCK
    made_lock = not lock_path.exists()
    try:
        lock_fd = os.open(lock_path, os.O_CREAT | os.O_RDWR, 0o644)
    except OSError as exc:
        if existing is None:
            _remove_new(folder, made)
        raise OutputError(f"{option} {raw}: cannot lock the dataset ({exc.strerror or exc})") from None
    opened = _Opened(folder, existing is None, made, lock_fd, made_lock)
    try:
        fcntl.flock(lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        opened.made_lock = False  # the other run's
        opened.release()
        raise OutputError(f"{option} {raw}: another pigi generate is writing this dataset") from None
    try:
        if existing is None:
            marker = {"pigi_output": 1, "command": "generate", "dataset": FORMAT, "files": [DATASET_FILE]}
            _write_atomic(target / MARKER, dump_json(marker))
            _write_atomic(target / DATASET_FILE, dump_json(identity))
            folder.problems.mkdir(exist_ok=True)
        for stale in folder.problems.iterdir():
            if _STAGING.match(stale.name):
                shutil.rmtree(stale, ignore_errors=True)  # a killed run's half-written problem
    except BaseException:
        if existing is None:
            _remove_new(folder, made)
        opened.release()
        raise
    return opened


def _remove_own_staging(folder: DatasetFolder) -> None:
    """This run's half-written problem, if it was stopped while writing one."""
    with contextlib.suppress(OSError):
        for stale in folder.problems.iterdir():
            if _STAGING.match(stale.name) and stale.name.endswith(f".tmp-{os.getpid()}"):
                shutil.rmtree(stale, ignore_errors=True)


def check_dataset_target(raw: str, identity: dict[str, Any], option: str = "--out") -> DatasetFolder | None:
    """The dataset at `raw` if it is one this run may resume, None if `raw` may become a new one; else one
    line (OutputError). Creates nothing: callers check before they start anything."""
    target = Path(os.path.abspath(Path(raw).expanduser()))
    if target.is_dir() and not target.is_symlink() and (target / DATASET_FILE).is_file() and _is_dataset(target):
        folder = open_dataset(target)
        _same_identity(folder.identity, identity, raw)
        if not os.access(target, os.W_OK) or not os.access(folder.problems, os.W_OK):
            raise OutputError(f"{option} {raw}: the dataset is not writable")
        return folder
    checked = check_target(raw, option)  # a new folder or an empty one; never someone else's
    if checked.exists and any(target.iterdir()):
        raise OutputError(f"{option} {raw} is an output of another pigi command; choose a new folder")
    return None


def _remove_new(folder: DatasetFolder, made: list[Path]) -> None:
    """Undo a new dataset that never received a problem: its own files, then the folders this run made."""
    shutil.rmtree(folder.problems, ignore_errors=True)
    for name in (MARKER, DATASET_FILE, MANIFEST_FILE, LOCK):
        with contextlib.suppress(OSError):
            (folder.root / name).unlink()
    for path in made:
        with contextlib.suppress(OSError):
            path.rmdir()  # only if empty


def _is_dataset(path: Path) -> bool:
    marker = read_marker(path)
    return marker is not None and marker.get("command") == "generate"


def _same_identity(have: dict[str, Any], want: dict[str, Any], raw: str) -> None:
    """Refuse to resume into a dataset whose labels were made differently, naming the first difference."""
    field = first_difference(have, want, "")
    if field is not None:
        raise OutputError(
            f"--out {raw} holds a dataset made with other settings (field '{field}' differs); "
            "give the same task, --seed, --skeletons and --labels to resume it, or choose another folder"
        )


def first_difference(a: Any, b: Any, path: str) -> str | None:
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            found = first_difference(a.get(key), b.get(key), f"{path}.{key}" if path else key)
            if found is not None:
                return found
        return None
    return None if a == b else path


def _span(seeds: list[int]) -> str:
    if not seeds:
        return "none"
    return f"{seeds[0]}..{seeds[-1]} ({len(seeds)})"


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
