"""Experiments: what `pigi eval` runs, as typed YAML (`eval/*.yaml`), validated like task configs (one line
naming the field, exit 2).

    name: tasks
    mode: live                      # or replay
    sets: [two_fridge_pick, ...]    # task sets of config.registry (or [all])
    planners: [baseline, pigi, pigi01, pigi_all, oracle]
    refinement: [ours, plain]       # live: today's SAMPLE-PLAN, and the paper's plain one
    problems: 50                    # the first N problems of each test set (default: all)

A planner is a name of `VARIANTS` or a mapping `{name, planner, checkpoint}` (an ablation's model).
"""

from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from pigi_sapien.config.loading import load_yaml_model
from pigi_sapien.config.registry import TASK_SETS
from pigi_sapien.planning.registry import PLANNERS, PlannerDefaults
from pigi_sapien.planning.scorers import ThresholdRule

_DEFAULTS = PlannerDefaults()
Mode = Literal["replay", "live"]
Refinement = Literal["ours", "plain"]
# Replay only: the cheapest feasible skeleton of the recorded batch, a lower bound on any ordering.
REPLAY_ONLY = ("cheapest",)


class Variant(BaseModel):
    """A planner as the evaluation runs it: a `PLANNERS` name and, for the learned ones, its model."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = Field(pattern=r"^[a-z0-9_]+$", max_length=40)
    planner: str
    # "task": the task's shipped model (its base task's for a split); "all": PIGI-all; or a checkpoint path
    checkpoint: str = "task"

    @field_validator("planner")
    @classmethod
    def _known(cls, value: str) -> str:
        if value not in PLANNERS and value not in REPLAY_ONLY:
            raise ValueError(f"unknown planner {value!r}; choose from {', '.join([*PLANNERS, *REPLAY_ONLY])}")
        return value

    @property
    def learned(self) -> bool:
        return self.planner in PLANNERS and PLANNERS[self.planner].learned


VARIANTS: dict[str, Variant] = {
    v.name: v
    for v in (
        Variant(name="baseline", planner="baseline"),
        Variant(name="pigi", planner="pigi"),
        Variant(name="pigi01", planner="pigi01"),
        Variant(name="pigi_all", planner="pigi", checkpoint="all"),
        Variant(name="pigi01_all", planner="pigi01", checkpoint="all"),
        Variant(name="oracle", planner="oracle"),
        Variant(name="cheapest", planner="cheapest"),
    )
}


class Experiment(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$", max_length=80)
    description: str = ""
    mode: Mode
    sets: tuple[str, ...] = Field(min_length=1)
    planners: tuple[Variant, ...] = Field(min_length=1)
    refinement: tuple[Refinement, ...] = ("ours",)
    problems: int | None = Field(default=None, ge=1, le=100_000)  # per test set, its first N; None: all
    timeout: float = Field(default=_DEFAULTS.timeout, gt=0, le=1e6)  # live: planning seconds per problem
    k: int = Field(default=_DEFAULTS.k, ge=1, le=10_000)
    rule: ThresholdRule = _DEFAULTS.rule
    # live: solution GIFs of the first N problems of each set, by the first learned planner (else the first)
    gifs: int = Field(default=1, ge=0, le=100)

    @field_validator("sets", mode="before")
    @classmethod
    def _sets(cls, value: Any) -> Any:
        if value == ["all"] or value == "all":
            return tuple(TASK_SETS)
        if isinstance(value, list):
            for name in value:
                if name not in TASK_SETS:
                    raise ValueError(f"unknown task set {name!r}; choose from all, {', '.join(TASK_SETS)}")
            if len(set(value)) != len(value):
                raise ValueError("a task set is named twice")
        return value

    @field_validator("planners", mode="before")
    @classmethod
    def _planners(cls, value: Any) -> Any:
        if not isinstance(value, list):
            return value
        out = []
        for item in value:
            if isinstance(item, str):
                if item not in VARIANTS:
                    raise ValueError(f"unknown planner {item!r}; choose from {', '.join(VARIANTS)} or give a mapping")
                out.append(VARIANTS[item])
            else:
                out.append(item)
        return out

    @model_validator(mode="after")
    def _consistent(self) -> "Experiment":
        names = [p.name for p in self.planners]
        if len(set(names)) != len(names):
            raise ValueError("two planners share a name")
        if self.mode == "live":
            replay_only = [p.name for p in self.planners if p.planner in REPLAY_ONLY]
            if replay_only:
                raise ValueError(f"{', '.join(replay_only)}: replay only (it needs every skeleton's recorded effort)")
        if len(set(self.refinement)) != len(self.refinement):
            raise ValueError("refinement: a kind is named twice")
        return self

    def with_overrides(self, problems: int | None, timeout: float | None) -> "Experiment":
        """The experiment with the command line's --problems and --timeout."""
        update: dict[str, Any] = {}
        if problems is not None:
            update["problems"] = problems
        if timeout is not None:
            update["timeout"] = timeout
        return self.model_validate({**self.model_dump(), **update})

    @property
    def gif_planner(self) -> str:
        return next((p.name for p in self.planners if p.learned), self.planners[0].name)

    @property
    def runs(self) -> list[tuple[Variant, Refinement]]:
        """Every (planner, refinement) a problem is planned with; replay has one refinement, the recorded."""
        kinds: tuple[Refinement, ...] = self.refinement if self.mode == "live" else ("ours",)
        return [(p, r) for r in kinds for p in self.planners]


def load_experiment(path: Path) -> Experiment:
    return load_yaml_model(path, Experiment)


def checkpoint_path(variant: Variant, task: str) -> Path | None:
    """The checkpoint a learned variant scores `task` with (None for the others). Relative paths are the
    repository's, so an experiment file means the same from any working directory."""
    if not variant.learned:
        return None
    from pigi_sapien.learning.scorer import ALL_TASKS, shipped_checkpoint
    from pigi_sapien.paths import CHECKPOINTS_DIR, REPO_DIR

    if variant.checkpoint == "task":
        return shipped_checkpoint(task)
    if variant.checkpoint == ALL_TASKS:
        return CHECKPOINTS_DIR / ALL_TASKS / "piginet.pt"
    path = Path(variant.checkpoint).expanduser()
    return path if path.is_absolute() else REPO_DIR / path


def repo_relative(path: Path) -> str:
    """`path` relative to the repository when it lies inside it, else as it is."""
    from pigi_sapien.paths import REPO_DIR

    try:
        return path.resolve().relative_to(REPO_DIR.resolve()).as_posix()
    except ValueError:
        return str(path)
