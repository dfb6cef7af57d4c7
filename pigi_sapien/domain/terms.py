"""Pure, hashable terms: literals, actions and plan skeletons, each with a JSON round trip.

Continuous arguments are symbols: initial values such as `p0`, `q0`, `a1`, and optimistic free
parameters written with the `?` prefix as in the paper's Table 2 (`pick(tomato1, table1; p0, ?q2, ?g2, ?t2)`).
"""

from dataclasses import dataclass
from typing import Any


def is_free(symbol: str) -> bool:
    return symbol.startswith("?")


@dataclass(frozen=True, order=True)
class Literal:
    predicate: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.predicate}({', '.join(self.args)})"

    def to_json(self) -> list[Any]:
        return [self.predicate, list(self.args)]

    @staticmethod
    def from_json(data: list[Any]) -> "Literal":
        return Literal(str(data[0]), tuple(str(a) for a in data[1]))


@dataclass(frozen=True, order=True)
class Action:
    name: str
    objects: tuple[str, ...] = ()  # discrete arguments
    values: tuple[str, ...] = ()  # continuous arguments (symbols)

    def __str__(self) -> str:
        head = ", ".join(self.objects)
        tail = ", ".join(self.values)
        if head and tail:
            return f"{self.name}({head}; {tail})"
        return f"{self.name}({head or tail})"

    @property
    def tuple(self) -> tuple[str, ...]:
        """The learner's view: the action name and its discrete arguments, no continuous values."""
        return (self.name, *self.objects)

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "objects": list(self.objects), "values": list(self.values)}

    @staticmethod
    def from_json(data: dict[str, Any]) -> "Action":
        return Action(str(data["name"]), tuple(data["objects"]), tuple(data["values"]))


@dataclass(frozen=True)
class Skeleton:
    """A plan whose continuous arguments may be free (`?`). Equality is exact-sequence equality."""

    actions: tuple[Action, ...]

    def __len__(self) -> int:
        return len(self.actions)

    def __str__(self) -> str:
        return " ".join(str(a) for a in self.actions)

    @property
    def tuples(self) -> tuple[tuple[str, ...], ...]:
        return tuple(a.tuple for a in self.actions)

    @property
    def compact(self) -> str:
        """One line, continuous values dropped: `move pick(tomato1,table1) move place(...)`."""
        return " ".join(a.name if not a.objects else f"{a.name}({','.join(a.objects)})" for a in self.actions)

    def canonical(self) -> "Skeleton":
        """Free parameters renamed by order of first appearance, per kind (`?q1, ?q2, ... ?g1, ...`).

        A free parameter's kind is the letter after `?` (q conf, g grasp, t trajectory, a angle, p pose).

        Two skeletons that differ only by the names of their free parameters have the same canonical form.
        """
        renaming: dict[str, str] = {}
        counters: dict[str, int] = {}
        actions = []
        for action in self.actions:
            values = []
            for value in action.values:
                if is_free(value):
                    if value not in renaming:
                        kind = value[1]  # the letter after "?" names the kind: q, g, t, a, p
                        counters[kind] = counters.get(kind, 0) + 1
                        renaming[value] = f"?{kind}{counters[kind]}"
                    value = renaming[value]
                values.append(value)
            actions.append(Action(action.name, action.objects, tuple(values)))
        return Skeleton(tuple(actions))

    def to_json(self) -> dict[str, Any]:
        return {"actions": [a.to_json() for a in self.actions], "compact": self.compact, "length": len(self)}

    @staticmethod
    def from_json(data: dict[str, Any]) -> "Skeleton":
        return Skeleton(tuple(Action.from_json(a) for a in data["actions"]))
