"""The task configuration: which models, how the kitchen is laid out, what the goal is."""

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from pigi_sapien.config.loading import load_yaml_model


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ModelPool(Strict):
    """Where a kind of model comes from: a PartNet-Mobility root and, optionally, explicit model keys."""

    root: str | None = None  # default: assets.root; relative paths are relative to the repository
    models: list[str] | None = Field(None, min_length=1)  # e.g. ["MiniFridge/10797"]; default: the catalog's split
    split: Literal["train", "heldout", "unseen_category", "all"] | None = None


class AssetsConfig(Strict):
    root: str = "partnet_assets"
    split: Literal["train", "heldout", "unseen_category", "all"] = "train"
    fridges: ModelPool = ModelPool()
    foods: ModelPool = ModelPool()
    tables: ModelPool = ModelPool()
    # The category the movable objects ("foods" in the problem) are drawn from: staplers make the paper's
    # unseen-category split (with foods.split: unseen_category).
    movable: Literal["food", "stapler", "bottle"] = "food"


IntRange = tuple[int, int]


class SceneConfig(Strict):
    tables: int = Field(2, ge=1, le=4)
    fridge_tables: list[int] = Field(default_factory=lambda: [1], description="1-based tables carrying a fridge")
    # Full-size fridges standing on the floor at the end of the table row (mini fridges go on tables).
    floor_fridges: int = Field(0, ge=0, le=2)
    foods_per_fridge: IntRange = (1, 2)
    foods_per_table: IntRange = (0, 1)
    door_closed_probability: float = Field(0.5, ge=0.0, le=1.0)
    robot_distance: tuple[float, float] = (0.75, 1.05)  # base centre to the table row's front edge, metres
    settle_seconds: float = Field(1.0, gt=0.0, le=5.0)
    max_attempts: int = Field(20, ge=1)

    @model_validator(mode="after")
    def _check(self) -> "SceneConfig":
        for t in self.fridge_tables:
            if not 1 <= t <= self.tables:
                raise ValueError(f"fridge_tables names table {t}, but there are {self.tables} tables")
        for name in ("foods_per_fridge", "foods_per_table"):
            lo, hi = getattr(self, name)
            if not 0 <= lo <= hi:
                raise ValueError(f"{name} must be [min, max] with 0 <= min <= max")
        lo_d, hi_d = self.robot_distance
        if not 0.3 <= lo_d <= hi_d <= 3.0:
            raise ValueError("robot_distance must be [min, max] metres with 0.3 <= min <= max <= 3.0")
        return self


class GoalConfig(Strict):
    kind: Literal["holding", "on", "in"]
    start: Literal["fridge", "table"] = "fridge"  # where the goal's food starts
    target: Literal["same_fridge", "other_fridge", "any_fridge", "table"] | None = None

    @model_validator(mode="after")
    def _check(self) -> "GoalConfig":
        if self.kind == "holding" and self.target is not None:
            raise ValueError("a 'holding' goal takes no target")
        if self.kind != "holding" and self.target is None:
            raise ValueError(f"a '{self.kind}' goal needs a target")
        return self


class CameraConfig(Strict):
    width: int = Field(512, ge=32, le=4096)
    height: int = Field(384, ge=32, le=4096)
    fovy_deg: float = Field(50.0, gt=5, lt=150)
    # From the table row's centre, above the robot; the camera backs off along it until the row fits.
    eye_offset: tuple[float, float, float] = (-0.7, -2.1, 2.1)
    target_height: float = 0.6
    crop_size: int = Field(96, ge=16, le=512)


class TaskConfig(Strict):
    task: str
    description: str = ""
    assets: AssetsConfig = AssetsConfig()
    scene: SceneConfig = SceneConfig()
    goal: GoalConfig
    camera: CameraConfig = CameraConfig()

    @model_validator(mode="after")
    def _check(self) -> "TaskConfig":
        fridges = len(self.scene.fridge_tables) + self.scene.floor_fridges
        if self.goal.start == "fridge" and fridges == 0:
            raise ValueError("goal.start is 'fridge' but the scene has no fridge")
        if self.goal.target == "other_fridge" and fridges < 2:
            raise ValueError("goal.target 'other_fridge' needs two fridges")
        if (
            self.goal.start == "table"
            and self.scene.tables - len(self.scene.fridge_tables) < 1
            and self.scene.foods_per_table[1] == 0
        ):
            raise ValueError("goal.start is 'table' but no table can hold food")
        return self


def load_task(path: Path) -> TaskConfig:
    return load_yaml_model(path, TaskConfig)
