"""PDDL for the kitchen domain and its problems: documentation, and the cross-check against K*.

The PDDL makes the optimistic values explicit: each (food, region) pair gets `slots` new pose objects
used in order (`np_<food>_<region>_<k>`), each door one new angle object, and a `CanMove` flag makes a
move precede every manipulation. Grasps, trajectories and base configurations never constrain the
abstraction, so they are left out of the PDDL's action arguments.
"""

from pigi_sapien.domain.kitchen import PREDICATES
from pigi_sapien.domain.problem import Problem


def _name(symbol: str) -> str:
    return symbol.replace(":", "__").replace("?", "")


def to_pddl_domain() -> str:
    preds = "\n".join(f"    ({name} {' '.join(args)})".replace(" )", ")") for name, args in PREDICATES.items())
    extra = (
        "    (NewPose ?o ?p ?r ?k)\n    (UsedSlot ?k)\n    (NextSlot ?k1 ?k2)\n    (FirstSlot ?k)\n    (NewAngle ?d ?a)"
    )
    return f"""(define (domain kitchen)
  (:requirements :strips :negative-preconditions)
  (:predicates
{preds}
{extra})
  (:action move
    :parameters ()
    :precondition (CanMove)
    :effect (not (CanMove)))
  (:action pull_open
    :parameters (?d ?a1 ?a2)
    :precondition (and (not (CanMove)) (Door ?d) (HasHandle ?d) (AtPosition ?d ?a1) (NewAngle ?d ?a2) (HandEmpty)
                       (not (Pulled ?d)))
    :effect (and (CanMove) (Pulled ?d) (Open ?d) (not (Closed ?d)) (AtPosition ?d ?a2) (not (AtPosition ?d ?a1))))
  (:action pick
    :parameters (?o ?r ?p)
    :precondition (and (not (CanMove)) (HandEmpty) (AtPose ?o ?p) (Supported ?o ?p ?r))
    :effect (and (CanMove) (Holding ?o) (not (HandEmpty)) (not (AtPose ?o ?p)) (not (In ?o ?r)) (not (On ?o ?r))))
  (:action place_new_space
    :parameters (?o ?r ?p ?k ?kprev)
    :precondition (and (not (CanMove)) (Holding ?o) (Containable ?o ?r) (NewPose ?o ?p ?r ?k)
                       (not (UsedSlot ?p)) (NextSlot ?kprev ?k) (UsedSlot ?kprev))
    :effect (and (CanMove) (HandEmpty) (not (Holding ?o)) (AtPose ?o ?p) (Supported ?o ?p ?r) (In ?o ?r)
                 (UsedSlot ?p)))
  (:action place_new_table
    :parameters (?o ?r ?p ?k ?kprev)
    :precondition (and (not (CanMove)) (Holding ?o) (Stackable ?o ?r) (NewPose ?o ?p ?r ?k)
                       (not (UsedSlot ?p)) (NextSlot ?kprev ?k) (UsedSlot ?kprev))
    :effect (and (CanMove) (HandEmpty) (not (Holding ?o)) (AtPose ?o ?p) (Supported ?o ?p ?r) (On ?o ?r)
                 (UsedSlot ?p)))
  (:action place_back_space
    :parameters (?o ?r ?p)
    :precondition (and (not (CanMove)) (Holding ?o) (Space ?r) (Pose ?o ?p) (Supported ?o ?p ?r))
    :effect (and (CanMove) (HandEmpty) (not (Holding ?o)) (AtPose ?o ?p) (In ?o ?r)))
  (:action place_back_table
    :parameters (?o ?r ?p)
    :precondition (and (not (CanMove)) (Holding ?o) (Table ?r) (Pose ?o ?p) (Supported ?o ?p ?r))
    :effect (and (CanMove) (HandEmpty) (not (Holding ?o)) (AtPose ?o ?p) (On ?o ?r))))
"""


def to_pddl_problem(problem: Problem, slots: int = 2) -> str:
    """The problem with `slots` optimistic poses per (food, region) and one new angle per door.

    Slot usage is ordered (the k-th new pose of a food in a region needs the (k-1)-th used), matching the
    fresh, first-appearance numbering of the Python search. `slot_<food>_<region>_0` is a used sentinel.
    """
    objects = {_name(o.name) for o in problem.objects} | {_name(s) for s, _ in problem.values}
    init = {f"({lit.predicate} {' '.join(_name(a) for a in lit.args)})".replace(" )", ")") for lit in problem.init}
    init.add("(CanMove)")
    regions = {o.name for o in problem.objects if o.kind in ("table", "space")}
    placeable = {(f, r) for f, r in problem.holds("Containable") + problem.holds("Stackable") if r in regions}
    for food, region in sorted(placeable):
        base = f"{_name(food)}_{_name(region)}"
        objects.add(f"np_{base}_0")
        init.add(f"(UsedSlot np_{base}_0)")
        for k in range(1, slots + 1):
            pose = f"np_{base}_{k}"
            objects.add(pose)
            init.add(f"(NewPose {_name(food)} {pose} {_name(region)} {pose})")
            init.add(f"(NextSlot np_{base}_{k - 1} {pose})")
    for door in problem.of_kind("door"):
        angle = f"na_{_name(door.name)}"
        objects.add(angle)
        init.add(f"(NewAngle {_name(door.name)} {angle})")
    goal = " ".join(f"({lit.predicate} {' '.join(_name(a) for a in lit.args)})" for lit in problem.goal)
    return (
        f"(define (problem {_name(problem.name)}) (:domain kitchen)\n"
        f"  (:objects {' '.join(sorted(objects))})\n"
        "  (:init\n    " + "\n    ".join(sorted(init)) + ")\n"
        f"  (:goal (and {goal})))\n"
    )
