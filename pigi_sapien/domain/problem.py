"""`Problem` = objects O, initial state I (with continuous values) and goal G, as pure data."""

import json
from dataclasses import dataclass
from typing import Any

from pigi_sapien.domain.terms import Literal
from pigi_sapien.errors import PigiError

OBJECT_KINDS = ("food", "table", "fridge", "door", "space")


class DomainError(PigiError):
    """A problem refers to something that does not exist or cannot be expressed in the domain."""


@dataclass(frozen=True, order=True)
class ObjectInfo:
    name: str  # "tomato1", "fridge1", "fridge1:door1", "fridge1:space1", "table2"
    kind: str
    parent: str | None = None  # a door's or space's fridge
    model: str | None = None  # catalog key of its model, for the learner


@dataclass(frozen=True)
class Problem:
    name: str
    objects: tuple[ObjectInfo, ...]
    init: tuple[Literal, ...]
    goal: tuple[Literal, ...]
    # Continuous values of the initial symbols: poses "p0" -> (x, y, z, qw, qx, qy, qz), door positions
    # "a0" -> (angle, lower, upper, closed), base configurations "q0" -> (x, y, yaw, torso).
    values: tuple[tuple[str, tuple[float, ...]], ...] = ()

    def __post_init__(self) -> None:
        names = [o.name for o in self.objects]
        if len(set(names)) != len(names):
            raise DomainError(f"problem {self.name!r}: duplicate object names")
        for obj in self.objects:
            if obj.kind not in OBJECT_KINDS:
                raise DomainError(f"object {obj.name!r} has unknown kind {obj.kind!r}")
        known = set(names) | {s for s, _ in self.values}
        for lit in self.init:
            for arg in lit.args:
                if arg not in known:
                    raise DomainError(f"initial literal {lit} names unknown object or value {arg!r}")
        if not self.goal:
            raise DomainError(f"problem {self.name!r} has an empty goal")
        for lit in self.goal:
            for arg in lit.args:
                if arg not in set(names):
                    raise DomainError(f"goal {lit} names unknown object {arg!r}")

    def object(self, name: str) -> ObjectInfo:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise DomainError(f"unknown object {name!r}")

    def of_kind(self, kind: str) -> list[ObjectInfo]:
        return [o for o in self.objects if o.kind == kind]

    def value(self, symbol: str) -> tuple[float, ...]:
        return dict(self.values)[symbol]

    def holds(self, predicate: str) -> list[tuple[str, ...]]:
        return [lit.args for lit in self.init if lit.predicate == predicate]

    def with_goal(self, goal: tuple[Literal, ...]) -> "Problem":
        return Problem(self.name, self.objects, self.init, goal, self.values)

    def to_json(self) -> str:
        return json.dumps(
            {
                "name": self.name,
                "objects": [o.__dict__ for o in self.objects],
                "init": [lit.to_json() for lit in self.init],
                "goal": [lit.to_json() for lit in self.goal],
                "values": {s: list(v) for s, v in self.values},
            },
            indent=1,
        )

    @staticmethod
    def from_json(text: str) -> "Problem":
        d: dict[str, Any] = json.loads(text)
        return Problem(
            d["name"],
            tuple(ObjectInfo(**o) for o in d["objects"]),
            tuple(Literal.from_json(x) for x in d["init"]),
            tuple(Literal.from_json(x) for x in d["goal"]),
            tuple((s, tuple(float(x) for x in v)) for s, v in d["values"].items()),
        )
