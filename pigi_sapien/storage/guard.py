"""What pigi may replace: only folders it wrote itself, and only whole.

Every output folder pigi writes carries a marker file (`.pigi-output.json`: the command, the version,
the time, and every file it wrote). `check_target` refuses, before any work starts, a path that holds
anything else: a file, a link, a non-empty folder without the marker, a marked folder into which
someone has put files of their own, the working directory or one of its parents, the home directory,
the repository or a parent of a protected place. The message names the path and says what to do.
"""

import json
import os
from dataclasses import dataclass
from pathlib import Path

from pigi_sapien.errors import PigiError
from pigi_sapien.paths import REPO_DIR

MARKER = ".pigi-output.json"


class OutputError(PigiError):
    """An output path pigi must not write, or cannot create."""


@dataclass(frozen=True)
class Target:
    path: Path  # absolute, not resolved (a link at the path itself is refused)
    option: str  # how the user named it, for messages: "--out", "--root"
    exists: bool


def read_marker(folder: Path) -> dict[str, object] | None:
    """The marker of a folder pigi wrote, or None."""
    try:
        data = json.loads((folder / MARKER).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or not isinstance(data.get("files"), list):
        return None
    return data


def listing(folder: Path) -> list[str]:
    """Every file and link under `folder`, as sorted relative POSIX paths (the marker excluded)."""
    found = []
    for dirpath, dirnames, filenames in os.walk(folder):
        base = Path(dirpath)
        for name in filenames + [d for d in dirnames if (base / d).is_symlink()]:
            rel = (base / name).relative_to(folder).as_posix()
            if rel != MARKER:
                found.append(rel)
    return sorted(found)


def _protected() -> list[tuple[Path, str]]:
    places = [(Path.cwd(), "the working directory"), (REPO_DIR, "the pigi repository")]
    home = os.environ.get("HOME")
    if home:
        places.append((Path(home), "the home directory"))
    return [(p.resolve(), what) for p, what in places]


def check_target(raw: str | Path, option: str = "--out") -> Target:
    """Refuse, with one line, any output path whose replacement could lose something pigi did not write."""
    text = str(raw)
    if not text.strip():
        raise OutputError(f"{option} is empty; give a new folder, e.g. {option} outputs/run1")
    path = Path(os.path.abspath(Path(text).expanduser()))
    resolved = path.resolve()
    for place, what in _protected():
        if resolved == place or resolved in place.parents:
            which = what if resolved == place else f"a parent of {what} ({place})"
            raise OutputError(f"{option} {text} is {which}; give a new folder inside it, e.g. {option} outputs/run1")
    if path.is_symlink():
        raise OutputError(f"{option} {text} is a symbolic link; give the folder itself or a new path")
    if path.exists():
        if not path.is_dir():
            raise OutputError(f"{option} {text} is a file; pigi replaces only folders it wrote: choose another path")
        _check_replaceable(path, text, option)
        return Target(path, option, True)
    _check_creatable(path, text, option)
    return Target(path, option, False)


def _check_replaceable(path: Path, text: str, option: str) -> None:
    try:
        entries = list(path.iterdir())
    except OSError as exc:
        raise OutputError(f"{option} {text}: cannot read the folder ({exc.strerror})") from None
    if not entries:
        return
    marker = read_marker(path)
    if marker is None:
        raise OutputError(
            f"{option} {text} is a folder pigi did not write (it has no {MARKER}); "
            "move its contents away or choose a new folder"
        )
    files = marker["files"]
    written = {str(f) for f in files} if isinstance(files, list) else set()
    foreign = [f for f in listing(path) if f not in written]
    if foreign:
        more = f" and {len(foreign) - 1} more" if len(foreign) > 1 else ""
        raise OutputError(
            f"{option} {text} holds {foreign[0]}{more}, which pigi did not write; move it away or choose a new folder"
        )


def _check_creatable(path: Path, text: str, option: str) -> None:
    """The nearest existing ancestor must be a writable folder (the folder itself is made later)."""
    ancestor = path.parent
    while not ancestor.exists():
        if ancestor.is_symlink():  # a dangling link
            raise OutputError(f"{option} {text}: {ancestor} is a broken symbolic link")
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputError(f"{option} {text} cannot be created: {ancestor} is a file")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {text} cannot be created: {ancestor} is not writable")
