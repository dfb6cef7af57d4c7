"""The shipped experiments (eval/*.yaml) load, name registered task sets and shipped models, and the
experiment model refuses what it cannot run, naming the field."""

from pathlib import Path

import pytest

from pigi_sapien.config.registry import TASK_SETS
from pigi_sapien.errors import ConfigError
from pigi_sapien.eval.spec import VARIANTS, Experiment, checkpoint_path, load_experiment
from pigi_sapien.paths import EVAL_DIR

EXPERIMENTS = sorted(EVAL_DIR.glob("*.yaml"))


def test_the_paper_s_experiments_are_shipped() -> None:
    assert {p.stem for p in EXPERIMENTS} >= {"replay", "tasks", "tasks_plain", "generalisation", "ablations"}


@pytest.mark.parametrize("path", EXPERIMENTS, ids=[p.stem for p in EXPERIMENTS])
def test_a_shipped_experiment_loads_and_its_models_exist(path: Path) -> None:
    experiment = load_experiment(path)
    assert experiment.name == path.stem
    for name in experiment.sets:
        for variant in experiment.planners:
            model = checkpoint_path(variant, TASK_SETS[name].task)
            assert model is None or model.is_file(), model


def test_every_variant_runs_in_replay_and_the_live_ones_in_live() -> None:
    replay = Experiment.model_validate({"name": "x", "mode": "replay", "sets": ["all"], "planners": list(VARIANTS)})
    assert len(replay.sets) == len(TASK_SETS) and len(replay.runs) == len(VARIANTS)
    live = [v for v in VARIANTS if v != "cheapest"]
    both = Experiment.model_validate(
        {"name": "x", "mode": "live", "sets": ["two_fridge_in"], "planners": live, "refinement": ["ours", "plain"]}
    )
    assert len(both.runs) == 2 * len(live)
    assert both.gif_planner == "pigi"
    assert both.with_overrides(3, 10.0).problems == 3 and both.with_overrides(None, 10.0).timeout == 10.0


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("name: x\nmode: replay\nsets: [all]\nplanners: [baseline, baseline]\n", "two planners share a name"),
        ("name: x\nmode: replay\nsets: [two_fridge_in, two_fridge_in]\nplanners: [baseline]\n", "field 'sets'"),
        ("name: x\nmode: fast\nsets: [all]\nplanners: [baseline]\n", "field 'mode'"),
        ("name: x\nmode: replay\nsets: []\nplanners: [baseline]\n", "field 'sets'"),
        ("name: x\nmode: replay\nsets: [all]\nplanners: [{name: m, planner: fly}]\n", "unknown planner 'fly'"),
        ("name: x\nmode: replay\nsets: [all]\nplanners: [baseline]\ntimeout: 0\n", "field 'timeout'"),
        ("name: x/y\nmode: replay\nsets: [all]\nplanners: [baseline]\n", "field 'name'"),
        ("name: x\nmode: replay\nsets: [all]\nplanners: [baseline]\nworkers: 2\n", "field 'workers'"),
    ],
)
def test_a_bad_experiment_names_its_field(tmp_path: Path, text: str, field: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=field):
        load_experiment(path)
