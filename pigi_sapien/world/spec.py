"""`SceneSpec`: a kitchen problem as pure data (JSON round trip), built into SAPIEN by `builder`."""

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]  # w, x, y, z


@dataclass(frozen=True)
class Pose:
    p: Vec3
    q: Quat = (1.0, 0.0, 0.0, 0.0)

    @staticmethod
    def from_xyz_yaw(x: float, y: float, z: float, yaw: float) -> "Pose":
        return Pose((x, y, z), (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))

    @staticmethod
    def resting(x: float, y: float, z: float, yaw: float, rest: Quat) -> "Pose":
        """A yaw about the vertical applied after `rest` (the model-frame rotation onto a stable face)."""
        c, sz = math.cos(yaw / 2), math.sin(yaw / 2)
        w, a, b, d = rest
        # Hamilton product (c, 0, 0, sz) * (w, a, b, d)
        return Pose((x, y, z), (c * w - sz * d, c * a - sz * b, c * b + sz * a, c * d + sz * w))

    @property
    def yaw(self) -> float:
        w, _, _, z = self.q
        return 2 * math.atan2(z, w)


@dataclass(frozen=True)
class ModelRef:
    root: str  # as written in the task config (relative to the repository, or absolute)
    key: str  # "Category/model_id"


@dataclass(frozen=True)
class ObjectSpec:
    name: str  # "fridge1", "table2", "tomato1"
    kind: str  # fridge, food, table, stapler, bottle
    model: ModelRef
    pose: Pose  # of the model's root link
    support: str | None = None  # "table1", "fridge1:space2", ... where it rests initially
    doors: tuple[tuple[str, float], ...] = ()  # (door name, joint value) for fridges


@dataclass(frozen=True)
class RobotSpec:
    base: tuple[float, float, float]  # x, y, yaw
    torso: float
    arm: tuple[float, ...]


@dataclass(frozen=True)
class GoalSpec:
    kind: str  # holding, on, in
    object: str
    target: str | None = None  # "table2" or "fridge2:space1"


@dataclass(frozen=True)
class CameraSpec:
    eye: Vec3
    target: Vec3
    width: int
    height: int
    fovy_deg: float
    crop_size: int


@dataclass(frozen=True)
class SceneSpec:
    task: str
    seed: int
    objects: tuple[ObjectSpec, ...]
    robot: RobotSpec
    goal: GoalSpec
    camera: CameraSpec
    attempt: int = 0  # which resample of this seed passed the physics check
    meta: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)

    def object(self, name: str) -> ObjectSpec:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise KeyError(name)

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=1)

    @staticmethod
    def from_json(text: str) -> "SceneSpec":
        d = json.loads(text)
        objects = tuple(
            ObjectSpec(
                o["name"],
                o["kind"],
                ModelRef(**o["model"]),
                _pose(o["pose"]),
                o["support"],
                tuple((n, float(v)) for n, v in o["doors"]),
            )
            for o in d["objects"]
        )
        r = d["robot"]
        robot = RobotSpec(tuple(r["base"]), r["torso"], tuple(r["arm"]))  # type: ignore[arg-type]
        c = d["camera"]
        camera = CameraSpec(
            tuple(c["eye"]),
            tuple(c["target"]),
            c["width"],
            c["height"],  # type: ignore[arg-type]
            c["fovy_deg"],
            c["crop_size"],
        )
        return SceneSpec(
            d["task"], d["seed"], objects, robot, GoalSpec(**d["goal"]), camera, d["attempt"], d.get("meta", {})
        )


def _pose(d: dict[str, Any]) -> Pose:
    return Pose(tuple(d["p"]), tuple(d["q"]))  # type: ignore[arg-type]
