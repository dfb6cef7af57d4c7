"""The `pigi` console script. It installs the signal handling before importing the rest of pigi, so that
Ctrl-C gives exit 130 and SIGTERM 143 at any moment after the interpreter has started."""

import os
import sys


def entry() -> None:
    """Ctrl-C and SIGTERM unwind `main` (every output folder's staging is removed on the way), then exit at
    once: freeing a SAPIEN scene that the signal caught half-built crashes in its destructor, which would
    turn exit 130/143 into a segfault."""
    from pigi_sapien.signals import Terminated, signals_as_exceptions

    try:
        with signals_as_exceptions():
            from pigi_sapien.cli.main import main  # a signal during this import is raised right after it

            code = main()
    except (KeyboardInterrupt, Terminated) as exc:
        what, code = ("terminated", 143) if isinstance(exc, Terminated) else ("interrupted", 130)
        print(f"pigi: {what}; unfinished output removed", file=sys.stderr)
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)
