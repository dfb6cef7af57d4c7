"""Ctrl-C and SIGTERM at any moment of a fresh `pigi generate` or `pigi plan`: exit 130 / 143, pigi's line
last on stderr (no traceback, no leaked-semaphore warning after it), nothing half-written left.

The moments are set by evidence, not by guessed sleeps: either the signal is sent from inside a given
import (a meta-path hook in the child, so it lands exactly there, e.g. inside trimesh's
`except BaseException` around `import trimesh.path`), or after the child's signal handlers are in place
(read from /proc/PID/status), at offsets past that; whatever the machine's load, each run is one valid
moment of start-up and the property must hold at every one.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import IO

import pytest

REPO = Path(__file__).resolve().parents[2]
TASK = str(REPO / "tasks" / "two_fridge_pick.yaml")
LINES = {
    signal.SIGINT: ("pigi: interrupted; unfinished output removed", 130),
    signal.SIGTERM: ("pigi: terminated; unfinished output removed", 143),
}

# The child: `pigi ARGS...` with the signal sent to itself while MODULE is being imported.
DURING_IMPORT = """
import os, signal, sys
module, signum = sys.argv[1], int(sys.argv[2])

class SignalDuringImport:
    def find_spec(self, name, path=None, target=None):
        if name == module:
            sys.meta_path.remove(self)
            print(f"signal {signum} sent while importing {module}", file=sys.stderr, flush=True)
            os.kill(os.getpid(), signum)  # handled at the next bytecode: still inside the import
        return None

sys.meta_path.insert(0, SignalDuringImport())
sys.argv = ["pigi", *sys.argv[3:]]
from pigi_sapien.cli.entry import entry
entry()
"""


def _commands(out: Path) -> dict[str, list[str]]:
    return {
        "generate": ["generate", TASK, "-n", "1", "--skeletons", "2", "--workers", "1", "--out", str(out)],
        "plan": ["plan", TASK, "--no-gif", "--out", str(out)],
    }


def _check_clean_stop(result_code: int, stderr: str, signum: int, out: Path) -> None:
    line, code = LINES[signal.Signals(signum)]
    assert result_code == code, stderr
    assert "Traceback" not in stderr and "leaked" not in stderr, stderr
    assert stderr.strip().splitlines()[-1] == line, stderr  # pigi's line is the last thing printed
    assert not out.exists(), sorted(p.name for p in out.iterdir())  # nothing labelled or planned: nothing kept
    assert [p.name for p in out.parent.iterdir() if p.name != "stderr.txt"] == []  # no staging, lock or parent


@pytest.mark.parametrize(
    ("command", "module"),
    [
        ("generate", "trimesh.path"),  # inside trimesh's `except BaseException`: used to be swallowed
        ("plan", "trimesh.path"),
        ("plan", "scipy.spatial"),  # deep inside trimesh's import of scipy (the NameError of a half import)
        ("generate", "toppra"),
        ("plan", "sapien"),
    ],
)
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_inside_an_import_is_raised_after_it(tmp_path: Path, command: str, module: str, signum: int) -> None:
    out = tmp_path / "run" / "out"
    out.parent.mkdir()
    args = _commands(out)[command]
    result = subprocess.run(
        [sys.executable, "-c", DURING_IMPORT, module, str(int(signum)), *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=600,
    )
    assert f"while importing {module}" in result.stderr  # the hook fired: the moment was the one asked for
    _check_clean_stop(result.returncode, result.stderr, signum, out)


def _handlers_installed(pid: int) -> bool:
    """pigi's handler for SIGTERM is in place (the caught-signals mask in /proc)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    caught = int(next(line.split()[1] for line in status.splitlines() if line.startswith("SigCgt:")), 16)
    return bool(caught >> (signal.SIGTERM - 1) & 1)


# The moments, each after a piece of evidence: (what the child shows, then seconds more)
MOMENTS = [
    ("generate", "handlers", 0.0, signal.SIGINT),
    ("generate", "handlers", 1.0, signal.SIGTERM),
    ("generate", "handlers", 3.0, signal.SIGINT),  # the window: 3-4 s into a fresh run, deferred imports
    ("generate", "0/1 [", 0.5, signal.SIGTERM),  # the progress bar is up: the workers start and label
    ("generate", "0/1 [", 0.5, signal.SIGINT),
    ("plan", "handlers", 0.5, signal.SIGTERM),
    ("plan", "INFO pigi_sapien.planning.tamp: failed", 0.0, signal.SIGINT),  # mid-refinement
]


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux's /proc")
@pytest.mark.parametrize(("command", "evidence", "offset", "signum"), MOMENTS)
def test_a_signal_at_a_moment_of_start_up_stops_cleanly(
    tmp_path: Path, command: str, evidence: str, offset: float, signum: int
) -> None:
    out = tmp_path / "run" / "out"
    out.parent.mkdir()
    args = {
        # one problem of 50 skeletons: tens of seconds of labelling after the bar appears
        "generate": ["generate", TASK, "-n", "1", "--workers", "1", "--out", str(out)],
        # Baseline refines five infeasible skeletons of this problem before one binds (its recorded labels)
        "plan": ["-v", "plan", TASK, "--seed", "100007", "--no-gif", "--out", str(out)],
    }[command]
    with (out.parent / "stderr.txt").open("w+") as err:
        proc = subprocess.Popen(
            [sys.executable, "-m", "pigi_sapien.cli", *args], stdout=subprocess.DEVNULL, stderr=err, cwd=REPO
        )
        deadline = time.monotonic() + 300
        while not (_handlers_installed(proc.pid) if evidence == "handlers" else evidence in _read(err)):
            assert proc.poll() is None and time.monotonic() < deadline, f"no {evidence!r} before the run ended"
            time.sleep(0.005)
        time.sleep(offset)  # any moment from here on must give the same clean stop
        assert proc.poll() is None, f"the run ended before the signal: {_read(err)}"
        os.kill(proc.pid, signum)
        code = proc.wait(timeout=600)
        stderr = _read(err)
    _check_clean_stop(code, stderr, signum, out)


def _read(err: IO[str]) -> str:
    err.seek(0)
    return err.read()
