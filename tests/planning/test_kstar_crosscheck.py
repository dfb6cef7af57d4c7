"""Cross-check FORBID-SEARCH against the K* top-quality planner (kstar-planner on PyPI).

Both enumerate every plan up to a length on the same abstraction (`domain.pddl`); K* knows nothing of
our search, so agreement on the exact plan sets checks completeness and distinctness. State loops are
allowed on both sides (K* returns them), and plans whose strict prefix already reaches the goal are
dropped from K*'s set (such a prefix is itself one of its plans).
"""

import tempfile
from pathlib import Path

import pytest

from pigi_sapien.config.task import load_task
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.domain.pddl import to_pddl_domain, to_pddl_problem
from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton, is_free
from pigi_sapien.planning.forbid_search import ForbidSearch
from pigi_sapien.world.sampler import layout_spec
from tests.domain.builders import L, one_door_problem

planners = pytest.importorskip("kstar_planner.planners")

Plan = tuple[tuple[str, ...], ...]


def _ours(problem: Problem, length: int) -> set[Plan]:
    out = set()
    for s in ForbidSearch(problem, max_length=length, forbid_state_loops=False).next_batch(100_000):
        out.add(_key(s))
    return out


def _key(s: Skeleton) -> Plan:
    rows = []
    for a in s.actions:
        if a.name in ("pick", "place"):
            rows.append((a.name, *a.objects, "new" if is_free(a.values[0]) else a.values[0]))
        else:
            rows.append(a.tuple)
    return tuple(rows)


def _kstar(problem: Problem, length: int, shortest: int) -> set[Plan]:
    folder = Path(tempfile.mkdtemp())
    (folder / "domain.pddl").write_text(to_pddl_domain())
    (folder / "problem.pddl").write_text(to_pddl_problem(problem, slots=length // 4 + 1))
    result = planners.run_planner(
        [
            str(folder / "domain.pddl"),
            str(folder / "problem.pddl"),
            "--search",
            # q bounds plan cost relative to the optimum; keep every plan up to `length` actions.
            f"kstar(blind(), k=1000000, q={length / shortest}, find_unordered_plans=false, dump_plan_files=false, "
            "json_file_to_dump=PLANS_JSON_NAME)",
        ]
    )
    assert not result.get("planner_error"), result.get("planner_error")
    plans = set()
    for plan in result["plans"]:
        rows: list[tuple[str, ...]] = []
        for text in plan["actions"]:
            name, *args = text.split()
            args = [a.replace("__", ":") for a in args]
            if name == "pull_open":
                rows.append(("pull_open", args[0]))
            elif name == "pick":
                rows.append(("pick", args[0], args[1], "new" if args[2].startswith("np_") else args[2]))
            elif name.startswith("place"):
                rows.append(("place", args[0], args[1], "new" if name.startswith("place_new") else args[2]))
            else:
                rows.append((name,))
        if len(rows) <= length:
            plans.add(tuple(rows))
    # Keep plans that end on a manipulation and have no strict prefix that is also a plan.
    return {p for p in plans if p[-1] != ("move",) and not any(p[:i] in plans for i in range(2, len(p), 2))}


@pytest.mark.parametrize("length", [6, 8])
def test_same_plans_as_kstar_on_the_one_door_problem(length: int) -> None:
    for goal in ((L("Holding", "tomato1"),), (L("On", "tomato1", "table1"),), (L("In", "cheese1", "fridge1:space1"),)):
        problem = one_door_problem(goal, cheese=True)
        ours = _ours(problem, length)
        assert ours == _kstar(problem, length, min(len(p) for p in ours))


def test_same_plans_as_kstar_on_a_sampled_problem() -> None:
    problem = problem_from_spec(layout_spec(load_task(Path("tasks/one_fridge_table_pick.yaml")), 2))
    ours = _ours(problem, 10)
    theirs = _kstar(problem, 10, min(len(p) for p in ours))
    assert len(ours) > 40
    assert ours == theirs
