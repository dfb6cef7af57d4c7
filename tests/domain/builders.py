"""Small hand-built problems for the symbolic tests (no simulator, no asset loading)."""

from pigi_sapien.domain.problem import ObjectInfo, Problem
from pigi_sapien.domain.terms import Literal


def L(predicate: str, *args: str) -> Literal:
    return Literal(predicate, tuple(args))


def one_door_problem(goal: tuple[Literal, ...] | None = None, door_open: bool = False, cheese: bool = False) -> Problem:
    """fridge1 (one door, one space) on table1; tomato1 inside the fridge; optionally cheese1 on table1."""
    objects: tuple[ObjectInfo, ...] = (
        ObjectInfo("table1", "table"),
        ObjectInfo("fridge1", "fridge"),
        ObjectInfo("fridge1:door1", "door", "fridge1"),
        ObjectInfo("fridge1:space1", "space", "fridge1"),
        ObjectInfo("tomato1", "food"),
    )
    init = {
        L("Table", "table1"),
        L("Fridge", "fridge1"),
        L("Door", "fridge1:door1"),
        L("HasHandle", "fridge1:door1"),
        L("IsJoint", "fridge1:door1", "fridge1"),
        L("Space", "fridge1:space1"),
        L("IsSpaceOf", "fridge1:space1", "fridge1"),
        L("Food", "tomato1"),
        L("Graspable", "tomato1"),
        L("Containable", "tomato1", "fridge1:space1"),
        L("Stackable", "tomato1", "table1"),
        L("Pose", "tomato1", "p0"),
        L("AtPose", "tomato1", "p0"),
        L("Supported", "tomato1", "p0", "fridge1:space1"),
        L("In", "tomato1", "fridge1:space1"),
        L("Position", "fridge1:door1", "a0"),
        L("AtPosition", "fridge1:door1", "a0"),
        L("Open" if door_open else "Closed", "fridge1:door1"),
        L("HandEmpty"),
        L("BConf", "q0"),
        L("AtBConf", "q0"),
    }
    if cheese:
        objects = (*objects, ObjectInfo("cheese1", "food"))
        init |= {
            L("Food", "cheese1"),
            L("Graspable", "cheese1"),
            L("Containable", "cheese1", "fridge1:space1"),
            L("Stackable", "cheese1", "table1"),
            L("Pose", "cheese1", "p1"),
            L("AtPose", "cheese1", "p1"),
            L("Supported", "cheese1", "p1", "table1"),
            L("On", "cheese1", "table1"),
        }
    values: tuple[tuple[str, tuple[float, ...]], ...] = (
        ("a0", (0.7 if door_open else 0.0, 0.0, 2.0, 0.0)),
        ("p0", (0.1, 0.2, 0.8, 1, 0, 0, 0)),
        ("q0", (0.0, -1.0, 1.57, 0.1)),
    )
    if cheese:
        values = (*values, ("p1", (0.3, 0.0, 0.5, 1, 0, 0, 0)))
    return Problem("one_door", objects, tuple(sorted(init)), goal or (L("Holding", "tomato1"),), values)
