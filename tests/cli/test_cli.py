import json
import subprocess
import sys
from pathlib import Path

import pytest

from pigi_sapien.cli.main import main
from pigi_sapien.storage import MARKER

REPO = Path(__file__).resolve().parents[2]


def _pigi(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pigi_sapien.cli.main", *args], capture_output=True, text=True, cwd=REPO, timeout=300
    )


def test_render_writes_everything(tmp_path: Path) -> None:
    out = tmp_path / "scene"
    assert main(["render", "tasks/one_fridge_table_in.yaml", "--seed", "2", "--out", str(out)]) == 0
    for name in ("scene.png", "segmentation.png", "spec.json", "segments.json"):
        assert (out / name).is_file()
    segments = json.loads((out / "segments.json").read_text())
    crops = {p.stem.replace("__", ":") for p in (out / "crops").glob("*.png")}
    assert crops == set(segments)
    assert json.loads((out / "spec.json").read_text())["seed"] == 2


@pytest.mark.parametrize(
    ("yaml_text", "message"),
    [
        ("task: t\ngoal: {kind: fly}\n", "field 'goal.kind'"),
        ("task: t\ngoal: {kind: holding}\nassets: {foods: {models: [Food/unobtainium]}}\n", "unknown model id"),
        ("task: [\n", "invalid YAML"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, yaml_text: str, message: str) -> None:
    task = tmp_path / "task.yaml"
    task.write_text(yaml_text)
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("earlier results")
    (out / MARKER).write_text(json.dumps({"pigi_output": 1, "command": "render", "files": ["keep.txt"]}))
    result = _pigi("render", str(task), "--out", str(out))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in result.stderr
    assert (out / "keep.txt").read_text() == "earlier results"  # existing outputs survive


def test_broken_urdf_in_a_model_root_exits_2(tmp_path: Path) -> None:
    root = tmp_path / "root"
    model = root / "Fridge" / "broken"
    model.mkdir(parents=True)
    (model / "mobility.urdf").write_text("<robot><link name='a'>")
    task = tmp_path / "task.yaml"
    task.write_text(
        f"task: t\ngoal: {{kind: holding}}\nassets: {{fridges: {{root: '{root}', models: [Fridge/broken]}}}}\n"
    )
    result = _pigi("render", str(task), "--out", str(tmp_path / "o"))
    assert result.returncode == 2
    assert "not valid XML" in result.stderr and "Traceback" not in result.stderr


def test_usage_error_exits_2() -> None:
    result = _pigi("render")
    assert result.returncode == 2 and "usage" in result.stderr


def test_help_lists_subcommands() -> None:
    result = _pigi("--help")
    assert result.returncode == 0
    for cmd in ("render", "demo", "prepare", "assets"):
        assert cmd in result.stdout
