from pathlib import Path

import pytest

from pigi_sapien.config.task import load_task
from pigi_sapien.errors import ConfigError


def test_every_task_config_loads(task_path: Path) -> None:
    config = load_task(task_path)
    assert config.task == task_path.stem


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("task: t\ngoal: {kind: fly}\n", "field 'goal.kind'"),
        ("task: t\ngoal: {kind: holding}\nscene: {tables: 9}\n", "field 'scene.tables'"),
        ("task: t\ngoal: {kind: holding}\nscene: {colour: red}\n", "field 'scene.colour'"),
        ("task: t\ngoal: {kind: in}\n", "needs a target"),
        ("task: t\ngoal: {kind: in, target: other_fridge}\n", "needs two fridges"),
        ("task: [unclosed\n", "invalid YAML"),
        ("- a list\n", "mapping at the top level"),
    ],
)
def test_bad_config_names_the_problem(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "task.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_task(path)
