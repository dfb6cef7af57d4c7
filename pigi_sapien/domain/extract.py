"""Extraction of a `Problem` (objects, initial literals with continuous values, goal) from a `SceneSpec`."""

from pigi_sapien.assets.catalog import entry_geometry, find_entry, resolve_root
from pigi_sapien.assets.geometry import ModelGeometry
from pigi_sapien.domain.kitchen import check_goal
from pigi_sapien.domain.problem import DomainError, ObjectInfo, Problem
from pigi_sapien.domain.terms import Literal
from pigi_sapien.world.spec import ObjectSpec, SceneSpec


def _geometry(obj: ObjectSpec) -> ModelGeometry:
    return entry_geometry(find_entry(resolve_root(obj.model.root), obj.model.key))


def _lit(predicate: str, *args: str) -> Literal:
    return Literal(predicate, tuple(args))


def problem_from_spec(spec: SceneSpec) -> Problem:
    objects: list[ObjectInfo] = []
    init: set[Literal] = {_lit("HandEmpty"), _lit("BConf", "q0"), _lit("AtBConf", "q0")}
    x, y, yaw = spec.robot.base
    values: dict[str, tuple[float, ...]] = {"q0": (x, y, yaw, spec.robot.torso)}
    tables = [o.name for o in spec.objects if o.kind == "table"]
    spaces: list[str] = []
    door_index = 0
    for obj in spec.objects:
        if obj.kind == "table":
            objects.append(ObjectInfo(obj.name, "table", None, obj.model.key))
            init.add(_lit("Table", obj.name))
        elif obj.kind == "fridge":
            objects.append(ObjectInfo(obj.name, "fridge", None, obj.model.key))
            init.add(_lit("Fridge", obj.name))
            geometry = _geometry(obj)
            angles = dict(obj.doors)
            for door in geometry.doors:
                name, symbol = f"{obj.name}:{door.name}", f"a{door_index}"
                door_index += 1
                value = angles.get(door.name, door.closed)
                objects.append(ObjectInfo(name, "door", obj.name, obj.model.key))
                values[symbol] = (value, door.lower, door.upper, door.closed)
                init |= {
                    _lit("Door", name),
                    _lit("IsJoint", name, obj.name),
                    _lit("Position", name, symbol),
                    _lit("AtPosition", name, symbol),
                }
                init.add(_lit("Closed", name) if abs(value - door.closed) < 1e-6 else _lit("Open", name))
                if door.handle_part:  # what a parallel gripper could hold (`assets/handles.py`)
                    init.add(_lit("HasHandle", name))
            for space in geometry.spaces:
                name = f"{obj.name}:{space.name}"
                spaces.append(name)
                objects.append(ObjectInfo(name, "space", obj.name, obj.model.key))
                init |= {_lit("Space", name), _lit("IsSpaceOf", name, obj.name)}
    pose_index = 0
    for obj in spec.objects:
        if obj.kind != "food":
            continue
        if obj.support is None:
            raise DomainError(f"food {obj.name!r} rests on nothing")
        symbol = f"p{pose_index}"
        pose_index += 1
        objects.append(ObjectInfo(obj.name, "food", None, obj.model.key))
        values[symbol] = (*obj.pose.p, *obj.pose.q)
        relation = "In" if ":" in obj.support else "On"
        init |= {
            _lit("Food", obj.name),
            _lit("Graspable", obj.name),
            _lit("Pose", obj.name, symbol),
            _lit("AtPose", obj.name, symbol),
            _lit("Supported", obj.name, symbol, obj.support),
            _lit(relation, obj.name, obj.support),
        }
        init |= {_lit("Containable", obj.name, s) for s in spaces}
        init |= {_lit("Stackable", obj.name, t) for t in tables}
    goal = spec.goal
    if goal.kind == "holding":
        goal_lits: tuple[Literal, ...] = (_lit("Holding", goal.object),)
    elif goal.kind in ("in", "on") and goal.target:
        goal_lits = (_lit("In" if goal.kind == "in" else "On", goal.object, goal.target),)
    else:
        raise DomainError(f"goal kind {goal.kind!r} is not supported")
    problem = Problem(
        f"{spec.task}_{spec.seed}", tuple(objects), tuple(sorted(init)), goal_lits, tuple(sorted(values.items()))
    )
    check_goal(problem)
    return problem
