"""SAMPLE-PLAN on real scenes: geometry, not rules, decides which skeletons bind."""

from pathlib import Path

import numpy as np
import pytest
import sapien

from pigi_sapien.config.task import load_task
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Skeleton
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.door_arc import HANDLE_TOLERANCE, DoorFrame, set_door
from pigi_sapien.motion.pick import bind_pick
from pigi_sapien.motion.place import bind_place
from pigi_sapien.motion.pull import WIDE_OPEN, bind_pull
from pigi_sapien.motion.refine import BoundPlan, Budget, RefineFailure, sample_plan
from pigi_sapien.motion.results import Binding, Failure
from pigi_sapien.motion.solution import time_plan
from pigi_sapien.planning.forbid_search import ForbidSearch
from pigi_sapien.world.realise import Realised, realise


def _realise(task: str, seed: int, closed: bool = False) -> Realised:
    config = load_task(Path(f"tasks/{task}.yaml"))
    if closed:
        config = config.model_copy(update={"scene": config.scene.model_copy(update={"door_closed_probability": 1.0})})
    return realise(config, seed)


def test_closed_door_skeleton_fails_and_the_door_skeleton_binds() -> None:
    realised = _realise("one_fridge_table_pick", 2)
    problem = problem_from_spec(realised.spec)
    ctx = Context.create(realised.built, 0)
    short, with_door = ForbidSearch(problem).next_batch(2)
    assert short.compact.startswith("move pick") and "pull_open(fridge1:door1)" in with_door.compact
    failed = sample_plan(ctx, problem, short, Budget(seconds=30))
    assert isinstance(failed, RefineFailure)
    assert failed.reason.startswith("collision with fridge1:door1") and failed.action_index == 1
    bound = sample_plan(ctx, problem, with_door, Budget(seconds=60))
    assert isinstance(bound, BoundPlan), bound
    assert {"q1*", "a1*", "q2*", "g2*"} <= set(bound.values)
    assert [str(a) for a in bound.actions][1] == "pull_open(fridge1:door1; a0, a1*, q1*, g1*, t1*)"
    # The door really is open in the simulation, at the bound angle, and the food is in hand.
    door = DoorFrame(ctx, "fridge1", "door1")
    angle = float(realised.built.articulations["fridge1"].get_qpos()[door.index])
    assert angle == pytest.approx(bound.values["a1*"][0], abs=0.03)
    assert ctx.held is not None and ctx.held.food == realised.spec.goal.object
    timed = time_plan(bound)
    starts = [s.start for s in timed]
    assert starts == sorted(starts) and timed[-1].start + timed[-1].times[-1] > 5.0
    assert all(np.all(np.diff(s.times) > 0) for s in timed if len(s.times) > 1)
    kinds = [s.kind for s in timed]
    # The gripper opens, the robot moves, approaches, closes on the handle, pulls, lets go and backs off.
    assert kinds[:7] == ["open", "move", "approach", "close", "pull", "release", "retreat"]
    # Between the arc's IK solutions too, the hand stays on the handle: in the door's frame the gripper
    # keeps its grasp within the two solutions' IK tolerances (not only at the solutions).
    pull = next(s for s in bound.segments if s.kind == "pull")
    assert pull.door_angles is not None

    def in_door(q: np.ndarray, angle: float) -> np.ndarray:
        gripper = ctx.world.end_effector_pose(q).to_transformation_matrix()
        return (np.linalg.inv(door.motion(angle)) @ gripper)[:3, 3]

    grasp = in_door(pull.path[0], pull.door_angles[0])
    for k in range(len(pull.path) - 1):
        for f in np.linspace(0.0, 1.0, 9):
            q = pull.path[k] + f * (pull.path[k + 1] - pull.path[k])
            angle = pull.door_angles[k] + f * (pull.door_angles[k + 1] - pull.door_angles[k])
            assert np.linalg.norm(in_door(q, angle) - grasp) < 2 * HANDLE_TOLERANCE


def test_placing_into_a_closed_fridge_hits_its_door_and_reach_is_geometric() -> None:
    realised = _realise("one_fridge_table_in", 0, closed=True)
    ctx = Context.create(realised.built, 0)
    food, target = realised.spec.goal.object, realised.spec.goal.target or ""
    start = ctx.snapshot()
    for seed in range(8):
        # A level hand: one from above meets the compartment's ceiling before the door.
        ctx.restore(start)
        ctx.rng = np.random.default_rng(seed)
        picked = bind_pick(ctx, food, realised.spec.object(food).support or "")
        assert isinstance(picked, Binding), picked
        assert ctx.held is not None
        if (
            abs(float((realised.built.actors[food].pose * ctx.held.grasp_in_object).to_transformation_matrix()[2, 0]))
            < 0.7
        ):
            break
    blocked = bind_place(ctx, food, target)
    assert isinstance(blocked, Failure) and blocked.reason.startswith("collision with fridge1:door"), blocked
    # A placement 2.4 m up fails for reach (IK), not because some rule forbids it.
    table = realised.spec.object("table2").pose.p
    too_high = bind_place(ctx, food, "table2", fixed=sapien.Pose([table[0], 0.0, 2.4]))
    assert isinstance(too_high, Failure) and too_high.reason == "no IK", too_high


def test_a_door_swinging_into_food_is_detected() -> None:
    realised = _realise("one_fridge_table_in", 1, closed=True)
    ctx = Context.create(realised.built, 0)
    door = DoorFrame(ctx, "fridge1", "door1")
    food = next(o.name for o in realised.spec.objects if o.kind == "food" and o.support == "table1")
    # 10 cm in front of the handle, at its height: inside the door's swing (the check is geometric,
    # so it does not matter that nothing would hold the food up there).
    spot = door.handle(door.door.closed) + 0.1 * door.normal(door.door.closed) - np.array([0.0, 0.0, 0.03])
    ctx.set_actor_pose(food, sapien.Pose(list(spot)))
    ctx.world.sync([food])
    result = bind_pull(ctx, "fridge1", "door1")
    assert isinstance(result, Failure) and food in result.counts, result


def _pull_the_other_fridge_then_pick() -> tuple[Realised, Problem, str, str, Skeleton]:
    """two_fridge_pick with every door closed, and its skeleton that opens a door of the fridge the food
    is not in, then picks the food: (scene, problem, food, the food's fridge, skeleton)."""
    realised = _realise("two_fridge_pick", 0, closed=True)
    problem = problem_from_spec(realised.spec)
    food = realised.spec.goal.object
    fridge = (realised.spec.object(food).support or "").split(":")[0]
    other = next(o.name for o in realised.spec.objects if o.kind == "fridge" and o.name != fridge)
    skeleton = next(
        s
        for s in ForbidSearch(problem).next_batch(40)
        if [a.name for a in s.actions] == ["move", "pull_open", "move", "pick"]
        and s.actions[1].objects[0].startswith(f"{other}:")
    )
    return realised, problem, food, fridge, skeleton


def test_a_door_open_wider_than_a_pull_leaves_it_is_not_pulled_and_draws_nothing(shared_partnet: Path) -> None:
    realised = _realise("two_fridge_in_real", 8)  # fridge2: Fridge/11846, doors opening to 3.14 rad
    ctx = Context.create(realised.built, 0)
    door = DoorFrame(ctx, "fridge2", "door1")
    sign = float(np.sign(door.door.open_limit - door.door.closed))
    for angle, refused in ((WIDE_OPEN - 0.05, False), (WIDE_OPEN + 0.05, True)):
        set_door(ctx, door, door.door.closed + sign * angle)
        samples = ctx.samples
        result = bind_pull(ctx, "fridge2", "door1")
        wide = isinstance(result, Failure) and result.reason == "door already open wider than a pull leaves it"
        assert wide == refused, result
        if isinstance(result, Failure) and refused:
            assert result.blockers == frozenset({door.name}) and ctx.samples == samples


def test_a_blocked_pick_jumps_back_past_a_pull_that_cannot_help() -> None:
    realised, problem, _, fridge, skeleton = _pull_the_other_fridge_then_pick()
    ctx = Context.create(realised.built, 0)
    jumped = sample_plan(ctx, problem, skeleton, Budget(seconds=60))
    assert isinstance(jumped, RefineFailure) and jumped.reason.startswith(f"collision with {fridge}:door"), jumped
    # Opening the other fridge cannot unblock this one: its pull is bound once, never rebound.
    assert jumped.action_index == 3 and jumped.bindings == 1 and jumped.ended == "blockers"
    plain = sample_plan(ctx, problem, skeleton, Budget(seconds=60, backjump=False))
    assert isinstance(plain, RefineFailure) and plain.bindings == 2 and plain.ended == "retries"


def test_refinement_is_deterministic_for_a_seed() -> None:
    bound = []
    for _ in range(2):
        realised = _realise("one_fridge_table_pick", 2)
        problem = problem_from_spec(realised.spec)
        ctx = Context.create(realised.built, 0)
        result = sample_plan(ctx, problem, ForbidSearch(problem).next_batch(2)[1], Budget(seconds=60))
        assert isinstance(result, BoundPlan), result
        bound.append(result)
    assert bound[0].values == bound[1].values
    assert [s.kind for s in bound[0].segments] == [s.kind for s in bound[1].segments]
    assert all(np.array_equal(a.path, b.path) for a, b in zip(bound[0].segments, bound[1].segments, strict=True))


def test_a_deadline_stops_refinement_inside_a_binder_and_restores_the_scene() -> None:
    """The planner's overall timeout reaches into refinement: checks past the deadline stop it at once."""
    import time

    realised = _realise("one_fridge_table_pick", 2)
    problem = problem_from_spec(realised.spec)
    ctx = Context.create(realised.built, 0)
    with_door = ForbidSearch(problem).next_batch(2)[1]
    before = ctx.snapshot()
    start = time.perf_counter()
    failed = sample_plan(ctx, problem, with_door, Budget(seconds=60), deadline=start + 0.05)
    assert time.perf_counter() - start < 10.0  # stopped by the deadline, not the 60 s budget (margin for load)
    assert isinstance(failed, RefineFailure) and failed.reason.startswith("stopped at the planning timeout")
    assert failed.ended == "timeout"
    assert ctx.world.deadline is None  # later refinements are not cut short
    assert np.allclose(ctx.q, before.q) and ctx.held is None
    bound = sample_plan(ctx, problem, with_door, Budget(seconds=60))  # the same skeleton still binds after it
    assert isinstance(bound, BoundPlan)


def test_a_pick_failing_on_its_own_scene_jumps_back_past_a_pull_that_cannot_help() -> None:
    """A robot-dependent failure (no blockers) whose checks never met the other fridge: rebinding that
    fridge's pull would only draw again on the same scene, so the conflict set ends the skeleton."""
    realised, problem, food, fridge, skeleton = _pull_the_other_fridge_then_pick()
    ctx = Context.create(realised.built, 0)
    art = realised.built.articulations[fridge]
    ctx.set_articulation(fridge, np.array([j.limit[0][1] for j in art.active_joints]))  # every door wide open
    # The food out of any reach, two metres above its fridge: the open hand meets nothing, IK fails.
    body = realised.built.actors[food].find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
    body.set_kinematic(True)
    above = np.asarray(realised.built.actors[food].pose.p) + np.array([0.0, 0.0, 2.0])
    ctx.set_actor_pose(food, sapien.Pose(list(above)))
    ctx.world.sync()
    jumped = sample_plan(ctx, problem, skeleton, Budget(seconds=60))
    assert isinstance(jumped, RefineFailure) and jumped.action_index == 3, jumped
    assert jumped.bindings == 1  # the pull of the other fridge was bound once, never rebound
    assert jumped.ended == "conflicts"
    plain = sample_plan(ctx, problem, skeleton, Budget(seconds=60, backjump=False))
    assert isinstance(plain, RefineFailure) and plain.bindings == 2 and plain.ended == "retries"


def test_the_time_cap_is_reported_apart_from_the_sample_budget() -> None:
    realised = _realise("one_fridge_table_pick", 2)
    problem = problem_from_spec(realised.spec)
    ctx = Context.create(realised.built, 0)
    with_door = ForbidSearch(problem).next_batch(2)[1]
    capped = sample_plan(ctx, problem, with_door, Budget(seconds=0.05))
    assert isinstance(capped, RefineFailure) and capped.reason.startswith("time cap of 0.05 s reached"), capped
    assert capped.ended == "time cap"
    spent = sample_plan(ctx, problem, with_door, Budget(seconds=60, samples=0))
    assert isinstance(spent, RefineFailure) and spent.reason.startswith("budget exhausted"), spent
    assert spent.ended == "samples"


def test_without_prechecks_a_shut_fridge_costs_samples_and_the_door_skeleton_still_binds() -> None:
    """Plain refinement (`Budget.prechecks` off, the paper's setting): a pick from a shut fridge is not
    refused before any IK but tried sample by sample until every one of them collides, and the skeleton
    that opens the door first still binds, to a plan whose every segment is checked as before."""
    realised = _realise("one_fridge_table_pick", 2)
    problem = problem_from_spec(realised.spec)
    ctx = Context.create(realised.built, 0)
    short, with_door = ForbidSearch(problem).next_batch(2)
    checked = sample_plan(ctx, problem, short, Budget(seconds=30))
    plain = sample_plan(ctx, problem, short, Budget(seconds=60, backjump=False, prechecks=False))
    assert isinstance(checked, RefineFailure) and isinstance(plain, RefineFailure)
    assert checked.samples == 0 and checked.ended == "blockers"  # refused at once: the door is shut
    assert plain.samples >= 3 and plain.ended == "retries"  # every pick attempt drawn and tried
    assert plain.action_index == 1 and "fridge1:door1" in plain.reason, plain
    assert ctx.prechecks is False
    bound = sample_plan(ctx, problem, with_door, Budget(seconds=60, backjump=False, prechecks=False))
    assert isinstance(bound, BoundPlan), bound
    assert ctx.held is not None and ctx.held.food == realised.spec.goal.object
    timed = time_plan(bound, ctx)
    assert [s.kind for s in timed][:7] == ["open", "move", "approach", "close", "pull", "release", "retreat"]
