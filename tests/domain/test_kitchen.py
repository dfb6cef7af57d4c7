import pytest

from pigi_sapien.domain.kitchen import InapplicableAction, satisfied, simulate
from pigi_sapien.domain.terms import Action, Skeleton
from tests.domain.builders import L, one_door_problem


def _plan(*actions: Action) -> Skeleton:
    return Skeleton(actions)


def test_pick_from_a_closed_fridge_is_symbolically_allowed() -> None:
    # Door blocking is geometry's business, not the domain's.
    p = one_door_problem()
    states = simulate(
        p,
        _plan(
            Action("move", (), ("q0", "?q1")),
            Action("pick", ("tomato1", "fridge1:space1"), ("p0", "?q1", "?g1", "?t1")),
        ),
    )
    assert satisfied(p.goal, states[-1])


def test_manipulation_needs_a_move_first() -> None:
    with pytest.raises(InapplicableAction, match="preceded by a move"):
        simulate(one_door_problem(), _plan(Action("pick", ("tomato1", "fridge1:space1"), ("p0", "q0", "?g1", "?t1"))))


def test_a_door_is_pulled_once() -> None:
    pull = Action("pull_open", ("fridge1:door1",), ("a0", "?a1", "?q1", "?g1", "?t1"))
    again = Action("pull_open", ("fridge1:door1",), ("?a1", "?a2", "?q2", "?g2", "?t2"))
    with pytest.raises(InapplicableAction, match="at most once"):
        simulate(
            one_door_problem(),
            _plan(Action("move", (), ("q0", "?q1")), pull, Action("move", (), ("?q1", "?q2")), again),
        )


def test_a_door_is_pulled_by_its_handle() -> None:
    p = one_door_problem()
    handless = p.__class__(p.name, p.objects, tuple(x for x in p.init if x.predicate != "HasHandle"), p.goal, p.values)
    pull = Action("pull_open", ("fridge1:door1",), ("a0", "?a1", "?q1", "?g1", "?t1"))
    plan = _plan(Action("move", (), ("q0", "?q1")), pull)
    assert simulate(p, plan)
    with pytest.raises(InapplicableAction, match="HasHandle"):
        simulate(handless, plan)


def test_place_sets_in_or_on_and_back_at_the_initial_pose() -> None:
    p = one_door_problem()
    moves = [Action("move", (), (f"?q{i}" if i else "q0", f"?q{i + 1}")) for i in range(4)]
    plan = _plan(
        moves[0],
        Action("pick", ("tomato1", "fridge1:space1"), ("p0", "?q1", "?g1", "?t1")),
        moves[1],
        Action("place", ("tomato1", "table1"), ("?p1", "?q2", "?g1", "?t2")),
        moves[2],
        Action("pick", ("tomato1", "table1"), ("?p1", "?q3", "?g2", "?t3")),
        moves[3],
        Action("place", ("tomato1", "fridge1:space1"), ("p0", "?q4", "?g2", "?t4")),
    )
    states = simulate(p, plan)
    assert L("On", "tomato1", "table1") in states[4]
    assert L("In", "tomato1", "fridge1:space1") in states[-1] and L("AtPose", "tomato1", "p0") in states[-1]


def test_placing_back_needs_the_initial_region() -> None:
    with pytest.raises(InapplicableAction, match="Supported"):
        simulate(
            one_door_problem(),
            _plan(
                Action("move", (), ("q0", "?q1")),
                Action("pick", ("tomato1", "fridge1:space1"), ("p0", "?q1", "?g1", "?t1")),
                Action("move", (), ("?q1", "?q2")),
                Action("place", ("tomato1", "table1"), ("p0", "?q2", "?g1", "?t2")),
            ),
        )
