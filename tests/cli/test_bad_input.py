"""Bad input through the real CLI, as a user meets it: a subprocess per case.

Every case must exit with its code (2 for usage and config errors), print exactly one line on stderr,
no traceback, and leave a folder of decoy files (the user's thesis, a file, a marked pigi output with a
file of the user's in it, a dataset root) byte-for-byte as it was. None of these cases needs planning,
so each fails in about a second.
"""

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from pigi_sapien.storage.guard import MARKER

REPO = Path(__file__).resolve().parents[2]
TASK = str(REPO / "tasks" / "one_fridge_table_in.yaml")
PICK = str(REPO / "tasks" / "one_fridge_table_pick.yaml")


def _snapshot(root: Path) -> dict[str, tuple[str, int]]:
    """Every path under root (hidden ones too) with its content hash (files) and permission bits."""
    found = {}
    for path in sorted(root.rglob("*")):
        digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() and not path.is_symlink() else "-"
        found[str(path.relative_to(root))] = (digest, path.lstat().st_mode)
    return found


@pytest.fixture
def decoys(tmp_path: Path) -> Path:
    """A working directory full of things pigi must never touch."""
    (tmp_path / "thesis" / "chapter1").mkdir(parents=True)
    (tmp_path / "thesis" / "chapter1" / "draft.tex").write_text("three years of work\n")
    (tmp_path / "thesis" / ".git").mkdir()
    (tmp_path / "file.txt").write_text("a file of the user's\n")
    marked = tmp_path / "earlier_run"
    marked.mkdir()
    (marked / "scene.png").write_bytes(b"png")
    (marked / MARKER).write_text(json.dumps({"pigi_output": 1, "command": "render", "files": ["scene.png"]}))
    (marked / "notes.md").write_text("the user's notes, put into a pigi output folder\n")
    dataset = tmp_path / "partnet"
    (dataset / "Fridge" / "10905").mkdir(parents=True)
    (dataset / "Fridge" / "10905" / "mobility.urdf").write_text("<robot name='real'/>\n")
    (tmp_path / "link").symlink_to(tmp_path / "thesis")
    (tmp_path / "home").mkdir()
    (tmp_path / "home" / ".bashrc").write_text("export PS1='$ '\n")
    _write_inputs(tmp_path / "inputs")
    return tmp_path


def _write_inputs(d: Path) -> None:
    d.mkdir()
    (d / "latin1.yaml").write_bytes("task: caf\xe9\ngoal: {kind: holding}\n".encode("latin-1"))
    (d / "deep.yaml").write_text("task: t\ngoal: " + "[" * 3000 + "]" * 3000 + "\n")
    (d / "control.yaml").write_text('task: "a\x07b"\ngoal: {kind: holding}\n')
    (d / "empty_pool.yaml").write_text("task: t\ngoal: {kind: holding}\nassets: {foods: {models: []}}\n")
    (d / "crowded.yaml").write_text("task: t\ngoal: {kind: holding}\nscene: {foods_per_fridge: [40, 40]}\n")
    (d / "crowded_table.yaml").write_text(
        "task: t\ngoal: {kind: holding, start: table}\nscene: {foods_per_fridge: [0, 0], foods_per_table: [30, 30]}\n"
    )
    (d / "negative_distance.yaml").write_text("task: t\ngoal: {kind: holding}\nscene: {robot_distance: [-1.0, 0.5]}\n")
    (d / "bad_field.yaml").write_text("task: t\ngoal: {kind: fly}\n")
    (d / "corrupt.json").write_text('{"status": "solved", "skel')
    (d / "list.json").write_text("[1, 2, 3]\n")
    (d / "unsolved.json").write_text(json.dumps({"status": "timeout", "attempts": []}))
    root = d / "bad_catalog"
    root.mkdir()
    (root / "catalog.json").write_text(json.dumps({"models": [1, 2]}))
    (d / "bad_catalog.yaml").write_text(f"task: t\ngoal: {{kind: holding}}\nassets: {{root: '{root}'}}\n")
    (d / "cache_file").write_text("not a folder\n")
    good = "name: e\nmode: replay\nsets: [one_fridge_table_pick]\n"
    (d / "eval_good.yaml").write_text(good + "planners: [baseline]\n")
    (d / "eval_unknown_planner.yaml").write_text(good + "planners: [baseline, pigi9]\n")
    (d / "eval_unknown_set.yaml").write_text("name: e\nmode: live\nsets: [kitchen9]\nplanners: [baseline]\n")
    (d / "eval_no_mode.yaml").write_text("name: e\nsets: [one_fridge_table_pick]\nplanners: [baseline]\n")
    (d / "eval_bad_problems.yaml").write_text(good + "planners: [baseline]\nproblems: -3\n")
    (d / "eval_live_cheapest.yaml").write_text(
        "name: e\nmode: live\nsets: [one_fridge_table_pick]\nplanners: [baseline, cheapest]\n"
    )
    (d / "eval_missing_model.yaml").write_text(
        good + "planners: [{name: mine, planner: pigi, checkpoint: /nonexistent/piginet.pt}]\n"
    )
    (d / "mini_on_floor.yaml").write_text(
        "task: t\ngoal: {kind: holding}\nscene: {tables: 2, fridge_tables: [], floor_fridges: 1}\n"
    )


# (id, arguments, exit code, a fragment of the one line). Paths are relative to the decoy folder.
CASES = [
    # Data loss: a command replaces only a folder it wrote, whole.
    ("render-into-user-folder", ["render", TASK, "--out", "thesis"], 2, "pigi did not write"),
    ("render-onto-file", ["render", TASK, "--out", "file.txt"], 2, "is a file"),
    ("plan-into-user-folder", ["plan", PICK, "--out", "thesis"], 2, "pigi did not write"),
    ("execute-no-folder", ["execute", "nowhere"], 2, "not a folder"),
    ("execute-a-user-folder", ["execute", "thesis"], 2, "no spec.json"),
    ("demo-into-user-folder", ["demo", "--out", "thesis"], 2, "pigi did not write"),
    ("render-into-marked-folder-with-user-file", ["render", TASK, "--out", "earlier_run"], 2, "notes.md"),
    ("render-into-working-directory", ["render", TASK, "--out", "."], 2, "working directory"),
    ("render-empty-out", ["render", TASK, "--out", ""], 2, "--out is empty"),
    ("render-into-parent", ["render", TASK, "--out", ".."], 2, "a parent of the working directory"),
    ("render-into-root", ["render", TASK, "--out", "/"], 2, "a parent of"),
    ("render-into-home", ["render", TASK, "--out", "home"], 2, "home directory"),
    ("render-into-repository", ["render", TASK, "--out", str(REPO)], 2, "pigi repository"),
    ("render-through-link", ["render", TASK, "--out", "link"], 2, "symbolic link"),
    ("generate-into-user-folder", ["assets", "generate", "--root", "thesis"], 2, "pigi did not write"),
    ("generate-into-dataset", ["assets", "generate", "--root", "partnet"], 2, "pigi did not write"),
    ("generate-onto-file", ["assets", "generate", "--root", "file.txt"], 2, "is a file"),
    ("generate-uncreatable", ["assets", "generate", "--root", "/proc/pigi-root"], 2, "cannot be created"),
    ("generate-under-file", ["assets", "generate", "--root", "file.txt/sub"], 2, "is a file"),
    ("pddl-into-user-folder", ["skeletons", TASK, "--pddl", "thesis"], 2, "pigi did not write"),
    # Fail before the work: paths are checked before sampling, planning or rendering.
    ("plan-out-in-proc", ["plan", PICK, "--out", "/proc/pigi-out"], 2, "cannot be created"),
    ("plan-out-under-file", ["plan", PICK, "--out", "file.txt/sub"], 2, "is a file"),
    ("render-out-under-file", ["render", TASK, "--out", "file.txt/sub"], 2, "is a file"),
    ("pddl-under-file", ["skeletons", TASK, "--pddl", "file.txt/sub"], 2, "is a file"),
    ("pddl-in-proc", ["skeletons", TASK, "--pddl", "/proc/pigi-pddl"], 2, "cannot be created"),
    ("demo-timeout-zero", ["demo", "--timeout", "0", "--out", "new_demo"], 2, "--timeout"),
    # Tracebacks that are now one line.
    ("yaml-not-utf8", ["render", "inputs/latin1.yaml", "--out", "o"], 2, "not UTF-8"),
    ("yaml-too-deep", ["render", "inputs/deep.yaml", "--out", "o"], 2, "nested too deeply"),
    ("yaml-control-character", ["render", "inputs/control.yaml", "--out", "o"], 2, "invalid YAML"),
    ("yaml-bad-field", ["render", "inputs/bad_field.yaml", "--out", "o"], 2, "field 'goal.kind'"),
    ("task-missing", ["render", "inputs/nope.yaml", "--out", "o"], 2, "not found"),
    ("task-is-folder", ["render", "inputs", "--out", "o"], 2, "is a folder"),
    ("render-negative-seed", ["render", TASK, "--seed", "-1", "--out", "o"], 2, "non-negative"),
    ("skeletons-negative-seed", ["skeletons", TASK, "--seed", "-3"], 2, "non-negative"),
    ("plan-negative-seed", ["plan", PICK, "--seed", "-1", "--out", "o"], 2, "non-negative"),
    ("seed-not-a-number", ["render", TASK, "--seed", "abc", "--out", "o"], 2, "must be an integer"),
    ("empty-model-pool", ["render", "inputs/empty_pool.yaml", "--out", "o"], 2, "assets.foods.models"),
    (
        "oracle-corrupt-json",
        ["plan", PICK, "--planner", "oracle", "--oracle", "inputs/corrupt.json", "--out", "o"],
        2,
        "not valid JSON",
    ),
    (
        "oracle-json-list",
        ["plan", PICK, "--planner", "oracle", "--oracle", "inputs/list.json", "--out", "o"],
        2,
        "found a list",
    ),
    (
        "oracle-unsolved",
        ["plan", PICK, "--planner", "oracle", "--oracle", "inputs/unsolved.json", "--out", "o"],
        2,
        "did not solve",
    ),
    (
        "oracle-missing",
        ["plan", PICK, "--planner", "oracle", "--oracle", "inputs/none.json", "--out", "o"],
        2,
        "not found",
    ),
    ("oracle-not-given", ["plan", PICK, "--planner", "oracle", "--out", "o"], 2, "needs --oracle"),
    ("catalog-wrong-shape", ["render", "inputs/bad_catalog.yaml", "--out", "o"], 2, "malformed catalog entry"),
    ("list-catalog-wrong-shape", ["assets", "list", "--root", "inputs/bad_catalog"], 2, "malformed catalog entry"),
    ("list-missing-root", ["assets", "list", "--root", "inputs/no_such_root"], 2, "asset root not found"),
    ("unknown-planner", ["plan", PICK, "--planner", "pigi9", "--out", "o"], 2, "invalid choice"),
    # Counts and seeds beyond what the tool supports (they used to end in MemoryError / OverflowError).
    ("generate-n-1e18", ["generate", PICK, "-n", "1000000000000000000", "--out", "o"], 2, "-n: must be at most"),
    ("generate-n-1e30", ["generate", PICK, "-n", str(10**30), "--out", "o"], 2, "-n: must be at most"),
    ("generate-seed-1e30", ["generate", PICK, "-n", "2", "--seed", str(10**30), "--out", "o"], 2, "32-bit"),
    (
        "generate-last-seed-past-32-bit",
        ["generate", PICK, "-n", "5", "--seed", "4294967294", "--out", "o"],
        2,
        "32-bit",
    ),
    ("generate-a-million-workers", ["generate", PICK, "-n", "1", "--workers", "1000000", "--out", "o"], 2, "at most"),
    ("generate-10000-digits", ["generate", PICK, "-n", "9" * 10000, "--out", "o"], 2, "at most 40 digits"),
    ("plan-seed-1e30", ["plan", PICK, "--seed", str(10**30), "--out", "o"], 2, "32-bit"),
    ("plan-timeout-1e300", ["plan", PICK, "--timeout", "1e300", "--out", "o"], 2, "at most"),
    ("skeletons-k-1e18", ["skeletons", PICK, "-k", "1000000000000000000"], 2, "-k: must be at most"),
    ("skeletons-max-length-1e6", ["skeletons", PICK, "--max-length", "1000000"], 2, "--max-length: must be at most"),
    # Bad input that used to be accepted silently: refused, or honoured.
    ("skeleton-seconds-negative", ["plan", PICK, "--skeleton-seconds", "-1", "--out", "o"], 2, "--skeleton-seconds"),
    ("timeout-nan", ["plan", PICK, "--timeout", "nan", "--out", "o"], 2, "finite"),
    ("timeout-inf", ["plan", PICK, "--timeout", "inf", "--out", "o"], 2, "finite"),
    ("timeout-negative", ["plan", PICK, "--timeout", "-5", "--out", "o"], 2, "above 0"),
    ("k-zero", ["plan", PICK, "-k", "0", "--out", "o"], 2, "at least 1"),
    ("max-length-zero", ["skeletons", TASK, "--max-length", "0"], 2, "at least 1"),
    ("max-length-negative", ["skeletons", TASK, "--max-length", "-2"], 2, "at least 1"),
    ("foods-that-do-not-fit", ["render", "inputs/crowded.yaml", "--out", "o"], 2, "fits only"),
    ("table-foods-that-do-not-fit", ["render", "inputs/crowded_table.yaml", "--out", "o"], 2, "fits only"),
    ("negative-robot-distance", ["render", "inputs/negative_distance.yaml", "--out", "o"], 2, "robot_distance"),
    ("mini-fridge-on-the-floor", ["render", "inputs/mini_on_floor.yaml", "--out", "o"], 2, "only mini fridges"),
    ("check-missing-root", ["assets", "check", "inputs/no_such_root"], 2, "asset root not found"),
    ("check-empty-root", ["assets", "check", ""], 2, "ROOT is empty"),
    ("check-unknown-model", ["assets", "check", str(REPO / "partnet_assets"), "Fridge/nope"], 2, "unknown model id"),
    ("check-without-root", ["assets", "check"], 2, "usage"),
    # pigi eval: a bad experiment file or output folder is one line, before any worker starts.
    ("eval-unknown-planner", ["eval", "inputs/eval_unknown_planner.yaml", "--out", "o"], 2, "field 'planners'"),
    ("eval-unknown-set", ["eval", "inputs/eval_unknown_set.yaml", "--out", "o"], 2, "unknown task set 'kitchen9'"),
    ("eval-no-mode", ["eval", "inputs/eval_no_mode.yaml", "--out", "o"], 2, "field 'mode'"),
    ("eval-negative-problems", ["eval", "inputs/eval_bad_problems.yaml", "--out", "o"], 2, "field 'problems'"),
    ("eval-live-replay-only", ["eval", "inputs/eval_live_cheapest.yaml", "--out", "o"], 2, "replay only"),
    ("eval-missing-model", ["eval", "inputs/eval_missing_model.yaml", "--out", "o"], 2, "no checkpoint"),
    ("eval-missing-file", ["eval", "inputs/none.yaml", "--out", "o"], 2, "not found"),
    ("eval-into-user-folder", ["eval", "inputs/eval_good.yaml", "--out", "thesis"], 2, "pigi did not write"),
    ("eval-into-render-output", ["eval", "inputs/eval_good.yaml", "--out", "earlier_run"], 2, "notes.md"),
    ("eval-problems-zero", ["eval", "inputs/eval_good.yaml", "--problems", "0", "--out", "o"], 2, "at least 1"),
    ("eval-report-user-folder", ["eval", "report", "thesis"], 2, "not a pigi eval output folder"),
    ("eval-report-without-folder", ["eval", "report"], 2, "give the evaluation folder"),
    ("eval-extra-argument", ["eval", "inputs/eval_good.yaml", "o"], 2, "unexpected argument"),
    ("missing-arguments", ["render"], 2, "usage"),
    ("unknown-command", ["fly"], 2, "invalid choice"),
]


def _pigi(cwd: Path, args: list[str], env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    # The home-directory case runs with HOME at the decoy home (libraries would write caches there otherwise).
    home = {"HOME": str(cwd / "home")} if "home" in args else {}
    full_env = {**os.environ, **home, **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "pigi_sapien.cli.main", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=full_env,
        timeout=120,
    )


def _assert_one_clean_line(result: subprocess.CompletedProcess[str], code: int, fragment: str) -> None:
    lines = result.stderr.strip().splitlines()
    assert result.returncode == code, result.stderr
    assert "Traceback" not in result.stderr
    assert len(lines) == 1, result.stderr
    assert fragment in lines[0], lines[0]


@pytest.mark.parametrize(("args", "code", "fragment"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_and_touches_nothing(decoys: Path, args: list[str], code: int, fragment: str) -> None:
    before = _snapshot(decoys)
    result = _pigi(decoys, args)
    _assert_one_clean_line(result, code, fragment)
    assert _snapshot(decoys) == before  # nothing written, nothing removed, nothing left behind
    assert result.stdout == ""  # refused before any work reported anything


def test_unusable_cache_folder(decoys: Path) -> None:
    before = _snapshot(decoys)
    result = _pigi(decoys, ["prepare"], env={"PIGI_CACHE_DIR": str(decoys / "inputs" / "cache_file")})
    _assert_one_clean_line(result, 2, "cache folder")
    assert _snapshot(decoys) == before


def test_closed_pipe_is_quiet(decoys: Path) -> None:
    """`pigi assets list | head`: the reader goes away; no BrokenPipeError traceback."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "pigi_sapien.cli.main", "assets", "list", "--root", str(REPO / "partnet_assets")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=decoys,
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # like `head` exiting before pigi writes
    stderr = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141
    assert stderr == ""
