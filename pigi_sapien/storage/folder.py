"""An output folder written whole or not at all, opened before the work and committed after it.

    with OutputFolder.open(args.out, "render") as folder:   # checked and staged: nothing heavy yet
        ...                                                 # the work, writing into folder.staging
        folder.commit()                                     # one atomic swap into place

`open` refuses what pigi must not replace (`guard.check_target`) and creates the staging folder beside
the target, so an uncreatable path fails before the work starts. The staging folder is
`.NAME.pigi-TOKEN.tmp`, guarded by `.NAME.pigi-TOKEN.lock`, which the run holds locked (flock) until it
ends; the lock dies with the process, even under `kill -9`, so the next run that writes beside it knows
a leftover is stale and removes it. A run that fails, is interrupted or is terminated removes its
staging folder and the parent folders it created, so nothing is left at the path.
"""

import contextlib
import datetime
import fcntl
import json
import logging
import os
import secrets
import shutil
from collections.abc import Iterator
from pathlib import Path

from pigi_sapien import __version__
from pigi_sapien.signals import signals_deferred
from pigi_sapien.storage import exchange
from pigi_sapien.storage.guard import MARKER, OutputError, Target, check_target, listing

log = logging.getLogger(__name__)


class OutputFolder:
    def __init__(self, target: Target, command: str, staging: Path, lock_fd: int, created: list[Path]) -> None:
        self.target = target
        self.command = command
        self.staging = staging
        self._lock_fd = lock_fd
        self._created = created  # parent folders this run made, deepest first
        self.committed = False

    @property
    def path(self) -> Path:
        return self.target.path

    @staticmethod
    @contextlib.contextmanager
    def open(raw: str | Path, command: str, option: str = "--out") -> Iterator["OutputFolder"]:
        """Check the target and stage its replacement; on any exit without `commit`, undo everything. Ctrl-C
        and SIGTERM are held while the staging is made and removed, so neither is left half done."""
        target = check_target(raw, option)
        folder: OutputFolder | None = None
        try:
            with signals_deferred():
                folder = _stage(target, command)
            yield folder
        finally:
            if folder is not None:
                with signals_deferred():
                    folder._close()

    def commit(self) -> None:
        """Swap the staged folder into place, marked with the command, version, time and its files."""
        marker = {
            "pigi_output": 1,
            "command": self.command,
            "version": __version__,
            "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "files": listing(self.staging),
        }
        (self.staging / MARKER).write_text(json.dumps(marker, indent=1) + "\n")
        _fsync_tree(self.staging)
        out = self.path
        # Someone may have written into the target while we worked: check again right before the swap.
        target = check_target(out, self.target.option)
        with signals_deferred():  # the swap and the record of it are one step for Ctrl-C
            if target.exists:
                swap_old = _sibling(out, self._token, "old")
                exchange.swap(self.staging, out, swap_old)
                shutil.rmtree(swap_old, ignore_errors=True)
            else:
                os.replace(self.staging, out)
            self.committed = True
        log.info("wrote %s", out)

    @property
    def _token(self) -> str:
        return self.staging.name.rsplit(".", 1)[0].rsplit(".pigi-", 1)[1]

    def _close(self) -> None:
        shutil.rmtree(self.staging, ignore_errors=True)
        with contextlib.suppress(OSError):
            _sibling(self.path, self._token, "lock").unlink()
        os.close(self._lock_fd)
        if not self.committed:
            for parent in self._created:
                with contextlib.suppress(OSError):
                    parent.rmdir()  # only if still empty


def _sibling(out: Path, token: str, suffix: str) -> Path:
    return out.parent / f".{out.name}.pigi-{token}.{suffix}"


def _stage(target: Target, command: str) -> OutputFolder:
    out = target.path
    created: list[Path] = []
    try:
        missing = []
        parent = out.parent
        while not parent.exists():
            missing.append(parent)
            parent = parent.parent
        for folder in reversed(missing):
            folder.mkdir()
            created.insert(0, folder)
        clean_stale(out)
        token = f"{os.getpid()}-{secrets.token_hex(4)}"
        lock_path = _sibling(out, token, "lock")
        fd = os.open(lock_path, os.O_CREAT | os.O_EXCL | os.O_RDWR, 0o644)
        fcntl.flock(fd, fcntl.LOCK_EX)
        os.write(fd, f"{os.getpid()} {command}\n".encode())
        staging = _sibling(out, token, "tmp")
        staging.mkdir()  # mode 0o777 less the umask, like any folder the user makes
    except OSError as exc:
        for folder in created:
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise OutputError(f"{target.option} {out} cannot be created: {exc.strerror or exc}") from None
    return OutputFolder(target, command, staging, fd, created)


def clean_stale(out: Path) -> None:
    """Remove the leftovers of dead runs that wrote `out`; restore `out` if one died mid-replacement.

    A leftover is stale when its lock file can be locked (its run is gone: the kernel drops a dead
    process's flock) or is missing. Two runs writing the same output at the same time are not supported.
    """
    prefix = f".{out.name}.pigi-"
    # Not glob: the folder's name may hold glob's special characters.
    tokens = {p.name[len(prefix) :].rsplit(".", 1)[0] for p in out.parent.iterdir() if p.name.startswith(prefix)}
    for token in sorted(tokens):
        lock = _sibling(out, token, "lock")
        fd = None
        try:
            if lock.exists():
                fd = os.open(lock, os.O_RDWR)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    continue  # a live run holds it
            exchange.recover(out, _sibling(out, token, "old"))
            for suffix in ("tmp", "old"):
                shutil.rmtree(_sibling(out, token, suffix), ignore_errors=True)
            with contextlib.suppress(FileNotFoundError):
                lock.unlink()
            log.info("removed the leftovers of an interrupted run beside %s", out)
        except OSError as exc:
            log.warning("could not clean the leftovers of run %s beside %s: %s", token, out, exc)
        finally:
            if fd is not None:
                os.close(fd)


def _fsync_tree(folder: Path) -> None:
    """Flush the staged files to disk before they are swapped in (a crash then shows whole files)."""
    for dirpath, _, filenames in os.walk(folder):
        for name in filenames:
            with contextlib.suppress(OSError):
                fd = os.open(os.path.join(dirpath, name), os.O_RDONLY)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
