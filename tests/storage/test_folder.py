"""OutputFolder: whole replacement of folders pigi wrote, cleanup of dead runs, and real kills."""

import fcntl
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pigi_sapien.storage import MARKER, OutputError, OutputFolder, exchange
from pigi_sapien.storage.folder import clean_stale
from pigi_sapien.storage.guard import listing, read_marker

REPO = Path(__file__).resolve().parents[2]


def _write(out: Path, text: str, files: int = 3) -> None:
    with OutputFolder.open(out, "test") as folder:
        (folder.staging / "sub").mkdir()
        for i in range(files):
            (folder.staging / "sub" / f"f{i}.txt").write_text(text)
        folder.commit()


def _whole(out: Path) -> str:
    """The one text every file of a whole output holds (fails on a mixed or half-written folder)."""
    marker = read_marker(out)
    assert marker is not None, f"{out} has no marker"
    assert marker["files"] == listing(out)
    texts = {(out / f).read_text() for f in listing(out)}
    assert len(texts) == 1, texts
    return texts.pop()


def _leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if ".pigi-" in p.name)


def test_replaces_its_own_folder_whole(tmp_path: Path) -> None:
    out = tmp_path / "results" / "run1"
    _write(out, "first")
    assert _whole(out) == "first"
    marker = read_marker(out)
    assert marker is not None and marker["command"] == "test" and marker["version"] and marker["created"]
    _write(out, "second", files=2)
    assert _whole(out) == "second" and len(listing(out)) == 2
    assert _leftovers(out.parent) == []


def test_folders_get_normal_permissions(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        _write(tmp_path / "out", "x")
    finally:
        os.umask(old)
    assert (tmp_path / "out").stat().st_mode & 0o777 == 0o755
    assert (tmp_path / "out" / "sub").stat().st_mode & 0o777 == 0o755


def test_a_failed_run_leaves_nothing(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b" / "out"
    with pytest.raises(RuntimeError), OutputFolder.open(out, "test") as folder:
        (folder.staging / "half.txt").write_text("half")
        raise RuntimeError("the work failed")
    assert list(tmp_path.iterdir()) == []  # the staging folder and the parents it made are gone
    _write(tmp_path / "kept", "old")
    with pytest.raises(KeyboardInterrupt), OutputFolder.open(tmp_path / "kept", "test") as folder:
        (folder.staging / "sub").mkdir()
        raise KeyboardInterrupt
    assert _whole(tmp_path / "kept") == "old" and _leftovers(tmp_path) == []


def test_a_file_put_into_the_target_meanwhile_stops_the_swap(tmp_path: Path) -> None:
    out = tmp_path / "out"
    _write(out, "old")
    with pytest.raises(OutputError, match=r"mine\.txt"), OutputFolder.open(out, "test") as folder:
        (out / "mine.txt").write_text("the user's")
        folder.commit()
    assert (out / "mine.txt").read_text() == "the user's"


def _dead_run(out: Path, token: str, locked_content: bytes = b"123 test\n") -> None:
    lock = out.parent / f".{out.name}.pigi-{token}.lock"
    lock.write_bytes(locked_content)
    (out.parent / f".{out.name}.pigi-{token}.tmp").mkdir()
    (out.parent / f".{out.name}.pigi-{token}.tmp" / "partial.txt").write_text("partial")


def test_leftovers_of_dead_runs_are_cleaned_and_live_ones_kept(tmp_path: Path) -> None:
    out = tmp_path / "out"
    _write(out, "old")
    _dead_run(out, "1-dead")
    _dead_run(out, "2-live")
    live = os.open(tmp_path / ".out.pigi-2-live.lock", os.O_RDWR)
    fcntl.flock(live, fcntl.LOCK_EX)  # as a running pigi holds it
    try:
        _write(out, "new")
        assert _leftovers(tmp_path) == [".out.pigi-2-live.lock", ".out.pigi-2-live.tmp"]
    finally:
        os.close(live)
    _write(out, "newer")
    assert _leftovers(tmp_path) == [] and _whole(out) == "newer"


def test_fallback_swap_recovers_a_run_killed_between_its_renames(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(exchange, "force_fallback", True)
    out = tmp_path / "out"
    _write(out, "old")
    _write(out, "new")  # the two-rename path works end to end
    assert _whole(out) == "new" and _leftovers(tmp_path) == []
    # A run that died after moving the old folder aside, before moving its new one in:
    _dead_run(out, "9-dead")
    os.replace(out, tmp_path / ".out.pigi-9-dead.old")
    assert not out.exists()
    clean_stale(out)  # what the next run does first
    assert _whole(out) == "new" and _leftovers(tmp_path) == []


LOOP = """
import sys
from pathlib import Path
from pigi_sapien.storage import OutputFolder, exchange
exchange.force_fallback = sys.argv[2] == "fallback"
out, run = Path(sys.argv[1]), sys.argv[3]
for generation in range(10**6):
    with OutputFolder.open(out, "test") as folder:
        for i in range(40):
            (folder.staging / f"f{i}.txt").write_text(f"run {run} generation {generation}")
        folder.commit()
    print(generation, flush=True)  # evidence for the test: this generation is in place
"""


@pytest.mark.parametrize("mode", ["exchange", "fallback"])
def test_kill_9_at_random_moments_never_loses_the_results(tmp_path: Path, mode: str) -> None:
    """Each run is killed after it has reported a random number of replacements (evidence, not a guessed
    import time), a random fraction of a replacement later: the folder is always whole, one generation."""
    out = tmp_path / "out"
    _write(out, "generation start", files=1)
    rng = np.random.default_rng(0)
    generations = set()
    for run in range(12):
        proc = subprocess.Popen(
            [sys.executable, "-c", LOOP, str(out), mode, str(run)], cwd=REPO, stdout=subprocess.PIPE
        )
        assert proc.stdout is not None
        for _ in range(int(rng.integers(1, 4))):
            assert proc.stdout.readline(), "the child stopped before replacing the folder"
        time.sleep(float(rng.uniform(0.0, 0.02)))  # somewhere inside a later replacement (each takes ms)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        proc.stdout.close()
        if mode == "fallback":
            clean_stale(out)  # the next run's first step: a kill between the two renames is undone
        generations.add(_whole(out))  # always there, always whole: one generation, every file listed
    clean_stale(out)
    assert _leftovers(tmp_path) == []
    assert len({g.split(" generation")[0] for g in generations}) == 12  # every run had replaced the folder


def test_real_render_killed_at_random_moments(tmp_path: Path) -> None:
    """`pigi render` killed with SIGKILL mid-run: the earlier results stay whole; the next run cleans up."""
    out = tmp_path / "scene"
    task = str(REPO / "tasks" / "one_fridge_table_pick.yaml")
    cmd = [sys.executable, "-m", "pigi_sapien.cli.main", "render", task, "--out", str(out)]
    subprocess.run(cmd, check=True, capture_output=True, timeout=300)
    before = {f: (out / f).read_bytes() for f in listing(out)}
    rng = np.random.default_rng(1)
    for _ in range(3):
        proc = subprocess.Popen([*cmd, "--seed", "1"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(float(rng.uniform(1.0, 6.0)))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        files = listing(out)
        assert read_marker(out) is not None and read_marker(out)["files"] == files  # type: ignore[index]
        seed = json.loads((out / "spec.json").read_text())["seed"]
        if seed == 0:
            assert {f: (out / f).read_bytes() for f in files} == before
    done = subprocess.run([*cmd, "--seed", "2"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads((out / "spec.json").read_text())["seed"] == 2
    assert _leftovers(tmp_path) == [] and (out / MARKER).is_file()
