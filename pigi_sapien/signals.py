"""Ctrl-C and SIGTERM as exceptions raised in pigi's own code, never inside an import.

pigi imports its heavy modules (SAPIEN, trimesh, scipy, torch) late, so that bad input fails fast. Some
libraries guard an optional import with `except BaseException` (trimesh does, around scipy), which
swallows a KeyboardInterrupt raised inside that import: the run then carries on as if nothing happened,
or a half-initialised module fails later with a NameError. So a signal that arrives while any import is
running is held, and raised as soon as the import stack has unwound (looked at again every 20 ms);
elsewhere it is raised at once, as Python does. Sections that must not be cut in two (making or removing
a staging folder, a swap, stopping the worker pool) hold signals the same way (`signals_deferred`).
`cli.entry` installs this before it imports anything of pigi's, so the window in which Python's own
handling applies is the interpreter's start-up alone.
"""

import os
import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

_RECHECK_SECONDS = 0.02
_held: int | None = None  # a signal that arrived inside an import and is not raised yet
_deferring = 0  # nesting depth of `signals_deferred` sections
# Between the handler and the thread that sends a held signal again. Reentrant: the handler runs in the main
# thread, which may hold it already (a signal arriving inside `signals_as_exceptions`' own `with _lock`).
_lock = threading.RLock()


class Terminated(BaseException):
    """SIGTERM, raised where the program is so that cleanup runs as for Ctrl-C."""


def inside_import(frame: FrameType | None) -> bool:
    """Whether `frame` runs inside an import (a module body, or the import machinery itself)."""
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def _send_again_until_raised() -> None:
    """Send the held signal again every 20 ms until the handler raises it. A loop, not one resend: a signal
    can be lost for good, since the kernel drops it while SIGINT is ignored (`import sapien` ignores SIGINT
    for a moment, as C's system() does while its child runs)."""
    while True:
        time.sleep(_RECHECK_SECONDS)
        with _lock:
            if _held is None:
                return
            os.kill(os.getpid(), _held)


@contextmanager
def signals_deferred() -> Iterator[None]:
    """A section that a signal must not cut in two (a staging folder being made or removed, a swap): a
    SIGINT or SIGTERM arriving inside it is held like one inside an import and raised just after it. Without
    `signals_as_exceptions` installed (pigi used as a library), Python's own handling applies."""
    global _deferring
    _deferring += 1
    try:
        yield
    finally:
        _deferring -= 1


def _on_signal(signum: int, frame: FrameType | None) -> None:
    global _held
    if _deferring or inside_import(frame):
        # Held, and sent again shortly by a helper thread; raised then if no import runs any more.
        # (No SIGALRM for this: pytest-timeout and others own that one.)
        if _held is None:
            _held = signum
            threading.Thread(target=_send_again_until_raised, name="pigi-held-signal", daemon=True).start()
        return
    with _lock:  # the helper sends nothing after this: a held signal is raised once
        held, _held = _held, None
    if (held or signum) == signal.SIGTERM:
        raise Terminated
    raise KeyboardInterrupt


@contextmanager
def signals_as_exceptions() -> Iterator[None]:
    """SIGINT -> KeyboardInterrupt, SIGTERM -> Terminated, both held while an import runs. Outside the main
    thread (where Python allows no handlers) signals are left alone."""
    try:
        previous = {s: signal.signal(s, _on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        global _held
        with _lock:
            _held = None
        for s, h in previous.items():
            signal.signal(s, h)
