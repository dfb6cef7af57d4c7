from pigi_sapien.domain.terms import Action, Literal, Skeleton


def _skeleton(names: dict[str, str]) -> Skeleton:
    return Skeleton(
        (
            Action("move", (), ("q0", names["q1"])),
            Action("pick", ("tomato1", "table1"), ("p0", names["q1"], names["g"], names["t1"])),
            Action("move", (), (names["q1"], names["q2"])),
            Action("place", ("tomato1", "fridge1:space1"), (names["p"], names["q2"], names["g"], names["t2"])),
        )
    )


def test_canonical_form_is_invariant_under_renaming() -> None:
    a = _skeleton({"q1": "?q7", "q2": "?q3", "g": "?g9", "t1": "?t4", "t2": "?t1", "p": "?p5"})
    b = _skeleton({"q1": "?qa", "q2": "?qb", "g": "?g_x", "t1": "?ty", "t2": "?tz", "p": "?pw"})
    assert a != b
    assert a.canonical() == b.canonical()
    assert str(a.canonical().actions[3]) == "place(tomato1, fridge1:space1; ?p1, ?q2, ?g1, ?t2)"


def test_canonical_form_keeps_distinct_parameters_distinct() -> None:
    same_grasp = _skeleton({"q1": "?q1", "q2": "?q2", "g": "?g1", "t1": "?t1", "t2": "?t2", "p": "?p1"})
    other = Skeleton(
        (*same_grasp.actions[:3], Action("place", ("tomato1", "fridge1:space1"), ("?p1", "?q2", "?g2", "?t2")))
    )
    assert same_grasp.canonical() != other.canonical()


def test_learner_view_strips_continuous_values() -> None:
    s = _skeleton({"q1": "?q1", "q2": "?q2", "g": "?g1", "t1": "?t1", "t2": "?t2", "p": "?p1"})
    assert s.tuples == (("move",), ("pick", "tomato1", "table1"), ("move",), ("place", "tomato1", "fridge1:space1"))
    assert s.compact == "move pick(tomato1,table1) move place(tomato1,fridge1:space1)"


def test_json_round_trips() -> None:
    s = _skeleton({"q1": "?q1", "q2": "?q2", "g": "?g1", "t1": "?t1", "t2": "?t2", "p": "?p1"})
    assert Skeleton.from_json(s.to_json()) == s
    lit = Literal("Supported", ("tomato1", "p0", "table2"))
    assert Literal.from_json(lit.to_json()) == lit
    assert hash(s) == hash(Skeleton.from_json(s.to_json()))
