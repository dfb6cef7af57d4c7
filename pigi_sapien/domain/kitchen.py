"""The kitchen domain's vocabulary (the paper's Tables 1 and 2) and its reference semantics.

Actions, with discrete arguments before the semicolon and continuous ones after it:
- move(q, ?q')                              drive the base (and torso/arm) to a new configuration
- pull_open(door; a, ?a', q, ?g, ?t)        grasp a door's handle and swing it to a new angle
- pick(food, region; p, q, ?g, ?t)          take food resting at pose p in a region (table or space)
- place(food, region; p', q, g, ?t)         put held food down at pose p' in a region

Rules of the abstraction (what the symbolic planner knows):
- every manipulation is preceded by exactly one move, so a skeleton alternates move and manipulation
  and ends on the manipulation that achieves the goal;
- a door is pulled by its handle (`HasHandle`, found when the model is prepared), at most once per plan,
  from its initial position (open or closed) to a free angle; a door without a handle stays as it is;
  an initially open door may be opened further or left alone;
- place uses a fresh optimistic pose in the region, or the food's initial pose when it goes back to
  its initial region;
- door blocking is NOT modelled: nothing here says that a closed door prevents a pick, or that an open
  door is in the way. Refinement finds that out from geometry; the learner learns it.

`apply` implements these rules on sets of literals; it is the reference the fast search in
`planning.forbid_search` is tested against.
"""

from collections.abc import Iterable

from pigi_sapien.domain.problem import DomainError, Problem
from pigi_sapien.domain.terms import Action, Literal, Skeleton, is_free

PREDICATES: dict[str, tuple[str, ...]] = {
    # static types and relations
    "Food": ("?o",),
    "Graspable": ("?o",),
    "Table": ("?r",),
    "Space": ("?r",),
    "Fridge": ("?x",),
    "Door": ("?d",),
    "HasHandle": ("?d",),  # a door the hand can pull: one without a handle is never pulled
    "IsJoint": ("?d", "?x"),
    "IsSpaceOf": ("?r", "?x"),
    "Containable": ("?o", "?r"),
    "Stackable": ("?o", "?r"),
    "Pose": ("?o", "?p"),
    "Position": ("?d", "?a"),
    "BConf": ("?q",),
    "IsClosedPosition": ("?d", "?a"),
    # fluents
    "Supported": ("?o", "?p", "?r"),
    "AtPose": ("?o", "?p"),
    "In": ("?o", "?r"),
    "On": ("?o", "?r"),
    "Holding": ("?o",),
    "AtGrasp": ("?o", "?g"),
    "HandEmpty": (),
    "AtPosition": ("?d", "?a"),
    "Closed": ("?d",),
    "Open": ("?d",),
    "Pulled": ("?d",),
    "AtBConf": ("?q",),
    "CanMove": (),
}

ACTIONS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "move": ((), ("?q1", "?q2")),
    "pull_open": (("?d",), ("?a1", "?a2", "?q", "?g", "?t")),
    "pick": (("?o", "?r"), ("?p", "?q", "?g", "?t")),
    "place": (("?o", "?r"), ("?p", "?q", "?g", "?t")),
}

GOAL_PREDICATES = ("Holding", "In", "On")


class InapplicableAction(DomainError):
    pass


def check_goal(problem: Problem) -> None:
    for lit in problem.goal:
        if lit.predicate not in GOAL_PREDICATES:
            raise DomainError(f"goal {lit}: only {', '.join(GOAL_PREDICATES)} goals are supported")
        food = problem.object(lit.args[0])
        if food.kind != "food":
            raise DomainError(f"goal {lit}: {food.name!r} is a {food.kind}, not food")
        if lit.predicate == "In" and problem.object(lit.args[1]).kind != "space":
            raise DomainError(f"goal {lit}: {lit.args[1]!r} is not a space")
        if lit.predicate == "On" and problem.object(lit.args[1]).kind != "table":
            raise DomainError(f"goal {lit}: {lit.args[1]!r} is not a table")


def _need(state: frozenset[Literal], lit: Literal, action: Action) -> None:
    if lit not in state:
        raise InapplicableAction(f"{action}: precondition {lit} does not hold")


def _one(state: frozenset[Literal], predicate: str, first: str | None = None) -> Literal | None:
    for lit in state:
        if lit.predicate == predicate and (first is None or lit.args[0] == first):
            return lit
    return None


def apply(problem: Problem, state: frozenset[Literal], action: Action, used: set[str]) -> frozenset[Literal]:
    """The state after `action`; `used` collects free symbols already bound (fresh ones must be new)."""
    add: set[Literal] = set()
    drop: set[Literal] = set()
    if action.name == "move":
        q1, q2 = action.values
        _need(state, Literal("AtBConf", (q1,)), action)
        _need(state, Literal("CanMove"), action)
        if not is_free(q2) or q2 in used:
            raise InapplicableAction(f"{action}: the new base configuration must be a fresh free parameter")
        drop |= {Literal("AtBConf", (q1,)), Literal("CanMove")}
        add.add(Literal("AtBConf", (q2,)))
    else:
        if Literal("CanMove") in state:
            raise InapplicableAction(f"{action}: every manipulation is preceded by a move")
        add.add(Literal("CanMove"))
        if action.name == "pull_open":
            (door,) = action.objects
            a1, a2, q, _, _ = action.values
            for lit in (
                Literal("Door", (door,)),
                Literal("HasHandle", (door,)),
                Literal("AtPosition", (door, a1)),
                Literal("HandEmpty"),
                Literal("AtBConf", (q,)),
            ):
                _need(state, lit, action)
            if Literal("Pulled", (door,)) in state:
                raise InapplicableAction(f"{action}: a door is pulled at most once per plan")
            if not is_free(a2) or a2 in used:
                raise InapplicableAction(f"{action}: the new door angle must be a fresh free parameter")
            drop |= {Literal("AtPosition", (door, a1)), Literal("Closed", (door,))}
            add |= {Literal("AtPosition", (door, a2)), Literal("Open", (door,)), Literal("Pulled", (door,))}
        elif action.name == "pick":
            food, region = action.objects
            p, q, g, _ = action.values
            for lit in (
                Literal("AtPose", (food, p)),
                Literal("Supported", (food, p, region)),
                Literal("HandEmpty"),
                Literal("AtBConf", (q,)),
            ):
                _need(state, lit, action)
            drop |= {
                Literal("AtPose", (food, p)),
                Literal("HandEmpty"),
                Literal("In", (food, region)),
                Literal("On", (food, region)),
            }
            add |= {Literal("Holding", (food,)), Literal("AtGrasp", (food, g))}
        elif action.name == "place":
            food, region = action.objects
            p, q, g, _ = action.values
            for lit in (Literal("Holding", (food,)), Literal("AtGrasp", (food, g)), Literal("AtBConf", (q,))):
                _need(state, lit, action)
            kind = problem.object(region).kind
            relation = "Containable" if kind == "space" else "Stackable"
            _need(state, Literal(relation, (food, region)), action)
            if is_free(p):
                if p in used:
                    raise InapplicableAction(f"{action}: a new pose must be a fresh free parameter")
                add.add(Literal("Supported", (food, p, region)))  # certified optimistically
            else:
                _need(state, Literal("Supported", (food, p, region)), action)
            drop |= {Literal("Holding", (food,)), Literal("AtGrasp", (food, g))}
            add |= {
                Literal("AtPose", (food, p)),
                Literal("HandEmpty"),
                Literal("In" if kind == "space" else "On", (food, region)),
            }
        else:
            raise InapplicableAction(f"unknown action {action.name!r}")
    used.update(v for v in action.values if is_free(v))
    return (state - drop) | add


def satisfied(goal: Iterable[Literal], state: frozenset[Literal]) -> bool:
    return all(lit in state for lit in goal)


def simulate(problem: Problem, skeleton: Skeleton) -> list[frozenset[Literal]]:
    """Every state along the skeleton, initial state first; raises InapplicableAction on a bad step."""
    used: set[str] = set()
    states = [frozenset(problem.init) | {Literal("CanMove")}]
    for action in skeleton.actions:
        states.append(apply(problem, states[-1], action, used))
    return states
