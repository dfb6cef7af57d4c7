"""Swapping two folders in one step, so that a path is never missing or half-written.

On Linux, `renameat2(RENAME_EXCHANGE)` swaps two paths atomically: after a kill at any moment the path
holds either the old folder or the new one, whole. Where the kernel, the C library or the file system
lacks it, `swap` falls back to two renames that keep the old folder (under a name `recover` knows)
until the new one is in place.
"""

import ctypes
import errno
import logging
import os
from pathlib import Path

log = logging.getLogger(__name__)

_AT_FDCWD = -100
_RENAME_EXCHANGE = 2
_UNSUPPORTED = {errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP}
# Tests set this to exercise the two-rename fallback on a machine that has renameat2.
force_fallback = False


def _renameat2() -> "ctypes._NamedFuncPointer | None":
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        func = libc.renameat2
    except (OSError, AttributeError):
        return None
    func.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    func.restype = ctypes.c_int
    return func


_RENAMEAT2 = _renameat2()


def exchange(a: Path, b: Path) -> bool:
    """Atomically swap the folders at `a` and `b` (both must exist); False where the system cannot."""
    if _RENAMEAT2 is None or force_fallback:
        return False
    if _RENAMEAT2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in _UNSUPPORTED:
        log.debug("renameat2 unsupported here (%s); using two renames", os.strerror(code))
        return False
    raise OSError(code, os.strerror(code), str(a))


def swap(new: Path, out: Path, keep_old: Path) -> None:
    """Put `new` at `out`; the folder that was at `out` ends at `keep_old` (removed by the caller).

    `out` must exist. With renameat2 there is no moment without a whole folder at `out`. The fallback
    moves the old folder to `keep_old` first; a kill between the two renames leaves it there, and
    `recover` puts it back.
    """
    if exchange(new, out):
        os.replace(new, keep_old)  # `new` now holds the old folder
        return
    os.replace(out, keep_old)
    os.replace(new, out)


def recover(out: Path, keep_old: Path) -> None:
    """After a run died between the fallback's two renames: the old folder goes back to `out`."""
    if keep_old.is_dir() and not out.exists():
        log.warning("restoring %s from an interrupted replacement", out)
        os.replace(keep_old, out)
