"""A solved `pigi plan` output read back: the scene, the bound plan and its timed trajectory.

    folder = PlanFolder.read(Path("outputs/plan"))    # PigiError (one line) when it is not a solved plan
    folder.spec, folder.segments, folder.holds          # SceneSpec, the timed segments, each hold's grasp

Every field the executor needs is checked here, so a bad folder fails before a scene is built.
"""

import gzip
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import sapien

from pigi_sapien.errors import PigiError
from pigi_sapien.world.spec import SceneSpec


@dataclass(frozen=True)
class TimedSegment:
    """One motion of the trajectory (`motion.solution.to_json`'s segment)."""

    index: int
    kind: str  # open, move, approach, close, pull, release, retreat, lift, lower, rise, push
    start: float  # seconds from the plan's start
    times: np.ndarray  # relative to start
    positions: np.ndarray  # (n, dof), in `joint_names` order
    held: str | None
    door: tuple[str, str, float, float] | None  # (fridge, joint, angle at start, angle at end)

    @property
    def end(self) -> float:
        return self.start + float(self.times[-1])


@dataclass(frozen=True)
class Hold:
    """A pick and what followed it: the grasp (gripper pose in the food's frame) and, when the plan put the
    food down again, the placement it settled at in the planner's physics check."""

    food: str
    grasp: sapien.Pose
    placement: sapien.Pose | None


@dataclass(frozen=True)
class PlanFolder:
    path: Path
    spec: SceneSpec
    actions: tuple[str, ...]
    joint_names: tuple[str, ...]
    segments: tuple[TimedSegment, ...]
    holds: tuple[Hold, ...]

    @property
    def duration(self) -> float:
        return self.segments[-1].end if self.segments else 0.0

    @staticmethod
    def read(path: Path) -> "PlanFolder":
        if not path.is_dir():
            raise PigiError(f"{path}: not a folder (give the folder `pigi plan --out` wrote)")
        spec_text = _text(path, "spec.json")
        plan = _json(path, "plan.json")
        if plan.get("status") != "solved":
            status = plan.get("status")
            raise PigiError(f"{path}: the plan did not solve its problem (status {status!r}): nothing to execute")
        trajectory = _json(path, "trajectory.json")
        try:
            spec = SceneSpec.from_json(spec_text)
            names = tuple(str(n) for n in trajectory["joint_names"])
            segments = tuple(_segment(i, s, len(names)) for i, s in enumerate(trajectory["segments"]))
            actions = tuple(str(a) for a in plan["actions"])
            holds = holds_of(actions, plan["values"])
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise PigiError(f"{path}: not a plan folder pigi wrote ({type(exc).__name__}: {exc})") from None
        if not segments:
            raise PigiError(f"{path}/trajectory.json has no segments")
        return PlanFolder(path, spec, actions, names, segments, holds)


def _text(folder: Path, name: str) -> str:
    for candidate in (folder / name, folder / f"{name}.gz"):
        if candidate.is_file():
            raw = candidate.read_bytes()
            return (gzip.decompress(raw) if candidate.suffix == ".gz" else raw).decode()
    raise PigiError(f"{folder}: no {name} (is it a solved `pigi plan` output?)")


def _json(folder: Path, name: str) -> dict[str, Any]:
    try:
        data = json.loads(_text(folder, name))
    except json.JSONDecodeError as exc:
        raise PigiError(f"{folder}/{name}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(data, dict):
        raise PigiError(f"{folder}/{name}: expected a JSON object")
    return data


def _segment(index: int, raw: dict[str, Any], dof: int) -> TimedSegment:
    times = np.asarray(raw["times"], dtype=float)
    positions = np.asarray(raw["positions"], dtype=float)
    if times.ndim != 1 or positions.shape != (len(times), dof) or len(times) == 0:
        raise ValueError(f"segment {index}: times and positions do not match the {dof} joints")
    door = raw.get("door")
    return TimedSegment(
        index,
        str(raw["kind"]),
        float(raw["start"]),
        times,
        positions,
        raw.get("held"),
        (str(door[0]), str(door[1]), float(door[2]), float(door[3])) if door else None,
    )


def holds_of(actions: tuple[str, ...], values: dict[str, Any]) -> tuple[Hold, ...]:
    """Each pick's grasp and the placement of the place that ends the hold, in the plan's order (a food
    picked twice is held by two grasps). Actions read as `pick(food, region; pose, conf, grasp, traj)`."""
    holds: list[Hold] = []
    for action in actions:
        name, _, rest = action.partition("(")
        if ";" not in rest:
            continue  # move(q0, q1*): no objects
        objects, symbols = rest.rstrip(")").split(";")
        food = objects.split(",")[0].strip()
        args = [v.strip() for v in symbols.split(",")]
        if name == "pick":
            g = values[args[2]]
            holds.append(Hold(food, sapien.Pose(g[:3], g[3:7]), None))
        elif name == "place":
            p = values.get(args[0])
            open_hold = next(i for i in range(len(holds) - 1, -1, -1) if holds[i].food == food)
            placement = sapien.Pose(p[:3], p[3:7]) if p is not None else None
            holds[open_hold] = Hold(food, holds[open_hold].grasp, placement)
    return tuple(holds)
