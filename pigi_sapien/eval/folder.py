"""An evaluation's output folder: written as results arrive, resumed by a later run of the same experiment.

    OUT/.pigi-output.json          marker: pigi eval wrote this folder
    OUT/experiment.json            what the results depend on (checked when a run resumes)
    OUT/problems/SET/SEED.json     one problem's rows, every planner (written atomically)
    OUT/runs.json                  the runs that wrote them (command, code, machine, minutes)
    OUT/gifs/SET-SEED-PLANNER.gif  a few solutions (live)
    OUT/results.csv|json, figures/, report.html   rebuilt from problems/ (`pigi eval report OUT`)

A path that is not a new folder, nor an evaluation of the same experiment, is refused before any work;
one run at a time (a lock). A new folder that received no problem is removed again when the run fails.
"""

import contextlib
import fcntl
import json
import os
import shutil
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pigi_sapien.data.record import dump_json
from pigi_sapien.data.store import first_difference
from pigi_sapien.errors import PigiError
from pigi_sapien.eval.rows import Row
from pigi_sapien.signals import signals_deferred
from pigi_sapien.storage import MARKER, OutputError, check_target
from pigi_sapien.storage.guard import read_marker

COMMAND = "eval"
IDENTITY_FILE = "experiment.json"
LOCK = ".eval.lock"
GIFS = "gifs"  # solution GIFs of live runs
RUNS_FILE = "runs.json"  # every run that wrote into the folder: its command, code, machine, minutes


@dataclass
class EvalFolder:
    root: Path
    identity: dict[str, Any]
    _made: list[Path] = field(default_factory=list)

    @property
    def problems(self) -> Path:
        return self.root / "problems"

    def path(self, set_name: str, seed: int) -> Path:
        return self.problems / set_name / f"{seed}.json"

    def done(self) -> dict[tuple[str, int], list[Row]]:
        """Every problem already evaluated, with its rows; a file that does not parse stops the run."""
        out: dict[tuple[str, int], list[Row]] = {}
        if not self.problems.is_dir():
            return out
        for path in sorted(self.problems.glob("*/*.json")):
            try:
                data = json.loads(path.read_text())
                rows = [Row.from_json(r) for r in data["rows"]]
                key = (str(data["set"]), int(data["seed"]))
            except (OSError, ValueError, KeyError, TypeError) as exc:
                raise PigiError(f"{path}: unreadable result ({exc}); remove it to evaluate it again") from None
            out[key] = rows
        return out

    def write(self, set_name: str, seed: int, rows: list[Row], extra: dict[str, Any]) -> None:
        path = self.path(set_name, seed)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, dump_json({"set": set_name, "seed": seed, **extra, "rows": [r.to_json() for r in rows]}))

    def runs(self) -> list[dict[str, Any]]:
        try:
            data = json.loads((self.root / RUNS_FILE).read_text())
        except (OSError, ValueError):
            return []
        return data if isinstance(data, list) else []

    def add_run(self, run: dict[str, Any]) -> None:
        write_atomic(self.root / RUNS_FILE, dump_json([*self.runs(), run]))

    def read_extra(self, set_name: str, seed: int) -> dict[str, Any]:
        data: dict[str, Any] = json.loads(self.path(set_name, seed).read_text())
        return data


def write_atomic(path: Path, text: str | bytes) -> None:
    staging = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with signals_deferred():
        if isinstance(text, bytes):
            staging.write_bytes(text)
        else:
            staging.write_text(text)
        os.replace(staging, path)


def open_results(path: str | Path) -> EvalFolder:
    """An evaluation folder, for reading (`pigi eval report`)."""
    root = Path(path).expanduser()
    marker = read_marker(root) if root.is_dir() else None
    if marker is None or marker.get("command") != COMMAND:
        raise PigiError(f"{path}: not a pigi eval output folder (no {MARKER} of `pigi eval`)")
    try:
        identity = json.loads((root / IDENTITY_FILE).read_text())
    except (OSError, ValueError) as exc:
        raise PigiError(f"{root / IDENTITY_FILE}: unreadable ({exc})") from None
    return EvalFolder(root, identity)


def check_eval_target(raw: str | Path, identity: dict[str, Any]) -> EvalFolder | None:
    """The evaluation at `raw` if this run may resume it, None if `raw` may become a new one; else one line."""
    target = Path(os.path.abspath(Path(raw).expanduser()))
    marker = read_marker(target) if target.is_dir() and not target.is_symlink() else None
    if marker is not None and marker.get("command") == COMMAND:
        folder = open_results(target)
        where = first_difference(folder.identity, identity, "")
        if where is not None and where.startswith("models."):
            raise OutputError(
                f"--out {raw} holds an evaluation made with another version of the model {where[len('models.') :]}; "
                "choose another folder for this model (or restore that checkpoint to resume it)"
            )
        if where is not None:
            raise OutputError(
                f"--out {raw} holds an evaluation of another experiment (field '{where}' differs); "
                "give the same experiment and options to resume it, or choose another folder"
            )
        if not os.access(target, os.W_OK):
            raise OutputError(f"--out {raw}: the evaluation folder is not writable")
        return folder
    checked = check_target(raw, "--out")
    if checked.exists and any(target.iterdir()):
        raise OutputError(f"--out {raw} is an output of another pigi command; choose a new folder")
    return None


@contextlib.contextmanager
def create_or_resume(raw: str | Path, identity: dict[str, Any]) -> Iterator[EvalFolder]:
    existing = check_eval_target(raw, identity)
    target = Path(os.path.abspath(Path(raw).expanduser()))
    with signals_deferred():
        if existing is None:
            made = [p for p in (target, *target.parents) if not p.exists()]
            try:
                target.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise OutputError(f"--out {raw} cannot be created: {exc.strerror or exc}") from None
            folder = EvalFolder(target, identity, made)
        else:
            folder = existing
        made_lock = not (target / LOCK).exists()
        fd = os.open(target / LOCK, os.O_CREAT | os.O_RDWR, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise OutputError(f"--out {raw}: another pigi eval is writing this folder") from None
        if existing is None:
            write_atomic(target / MARKER, dump_json({"pigi_output": 1, "command": COMMAND, "files": [IDENTITY_FILE]}))
            write_atomic(target / IDENTITY_FILE, dump_json(identity))
        for stale in target.rglob(".*.tmp-*"):
            with contextlib.suppress(OSError):
                stale.unlink()  # a killed run's half-written file
    try:
        yield folder
    except BaseException:
        if existing is None and not folder.done():
            with signals_deferred():  # this run wrote no result: take away what it wrote, and no more
                shutil.rmtree(folder.problems, ignore_errors=True)
                shutil.rmtree(target / GIFS, ignore_errors=True)
                for name in (MARKER, IDENTITY_FILE, LOCK, RUNS_FILE):
                    with contextlib.suppress(OSError):
                        (target / name).unlink()
                for path in folder._made:
                    with contextlib.suppress(OSError):
                        path.rmdir()  # only if empty
            made_lock = False
        raise
    finally:
        with signals_deferred():
            if made_lock:
                with contextlib.suppress(OSError):
                    (target / LOCK).unlink()
            os.close(fd)
