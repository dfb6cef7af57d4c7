"""Benchmark the motion layer's building blocks on queries taken from real refinements.

1. Collision checks: the box-culled checker against mplib's PlanningWorld.collide_full, on random
   configurations in a kitchen (time per check, and how many answers differ: should be none).
2. IK: mplib's CLIK defaults against the step and iteration cap the project uses, on the IK queries that
   refining the first skeletons of a few problems asked (solved count and time per query).
3. Moves: on the moves those refinements asked for that a straight line cannot make, with the scene as
   it was at each: whole-body RRT-Connect (what `plan_path` does) at several step sizes, with and without
   sampling near a tree of few nodes (`rrt.RRTSettings.local_sigma`), and planning in
   stages (fold the arm, drive, unfold), each with three seeds (solved count, mean and median seconds);
   and mplib's OMPL RRT-Connect, with and without its path simplification, each path it finds re-checked
   at the 2 cm sweep the project uses (OMPL checks motions at its own, coarser resolution).

Queries are logged by wrapping the functions refinement calls, so they are the real distribution.
Run: `.venv/bin/python scripts/bench_motion.py` (about 10 minutes on 2 cores).
"""

import argparse
import itertools
import statistics
import time
from dataclasses import dataclass, replace

import numpy as np

from pigi_sapien.config.task import load_task
from pigi_sapien.data.session import planner_budget
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.motion import kinematics, paths, place, push
from pigi_sapien.motion.context import Context, Snapshot
from pigi_sapien.motion.refine import BoundPlan, sample_plan
from pigi_sapien.motion.rrt import RRTSettings
from pigi_sapien.paths import TASKS_DIR
from pigi_sapien.planning.forbid_search import ForbidSearch
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.realise import realise


@dataclass
class MoveQuery:
    snapshot: Snapshot
    start: np.ndarray
    goal: np.ndarray


def collision_checks(ctx: Context, n: int) -> None:
    world = ctx.world
    planning_world = world.planner.planning_world
    names = [f"{owner}/{i}" for i, owner in enumerate(world.obstacles.owners)]
    for name, obj in zip(names, world.obstacles.objects, strict=True):
        planning_world.set_normal_object(name, obj)
    rng = np.random.default_rng(0)
    limits = world.planner.joint_limits
    group = np.asarray(world.planner.move_group_joint_indices)
    configurations = []
    for _ in range(n):
        q = ctx.q.copy()
        q[group] += rng.normal(0.0, 0.6, len(group))
        configurations.append(np.clip(q, limits[:, 0], limits[:, 1]))

    def reference(q: np.ndarray) -> set[tuple[str, str]]:
        world.planner.robot.set_qpos(q, True)
        return {
            (r.link_name1, "self" if r.collision_type == "self" else r.object_name2.split("/")[0])
            for r in planning_world.collide_full()
        }

    differ = sum({(c.robot_link, c.obstacle) for c in world.collisions(q)} != reference(q) for q in configurations)
    t0 = time.perf_counter()
    for q in configurations:
        world.collisions(q)
    culled = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    for q in configurations:
        reference(q)
    full = (time.perf_counter() - t0) / n
    for name in names:
        planning_world.remove_normal_object(name)
    print(f"collision check: culled {culled * 1e3:.3f} ms, mplib collide_full {full * 1e3:.3f} ms, {differ}/{n} differ")


def log_queries(tasks: list[str], seeds: int, skeletons: int) -> tuple[list[tuple], list[tuple[Context, MoveQuery]]]:  # type: ignore[type-arg]
    """Refine the first skeletons of some problems, logging every CLIK call and every move asked for."""
    ik_calls: list[tuple] = []  # type: ignore[type-arg]
    moves: list[tuple[Context, MoveQuery]] = []
    current: list[Context] = []
    real_plan_path = paths.plan_path

    class Recorder:
        def __init__(self, model):  # type: ignore[no-untyped-def]
            self.model = model

        def compute_IK_CLIK_JL(self, index, goal, init, lower, upper, **kw):  # type: ignore[no-untyped-def]
            ik_calls.append((index, goal.copy(), init.copy(), lower.copy(), upper.copy()))
            return self.model.compute_IK_CLIK_JL(index, goal, init, lower, upper, **kw)

        def __getattr__(self, name):  # type: ignore[no-untyped-def]
            return getattr(self.model, name)

    def recording_plan_path(world, start, goal, rng):  # type: ignore[no-untyped-def]
        moves.append((current[0], MoveQuery(current[0].snapshot(), start.copy(), goal.copy())))
        return real_plan_path(world, start, goal, rng)

    # Picks and pulls move through `paths.open_and_move`, which calls `paths.plan_path` itself.
    for module in (paths, place, push):
        module.plan_path = recording_plan_path  # type: ignore[attr-defined]
    for task in tasks:
        for seed in range(seeds):
            realised = realise(load_task(TASKS_DIR / f"{task}.yaml"), seed)
            problem = problem_from_spec(realised.spec)
            ctx = Context.create(realised.built, seed)
            current[:] = [ctx]
            planner = ctx.world.planner
            model = planner.pinocchio_model
            planner.pinocchio_model = Recorder(model)
            budget = planner_budget()
            for skeleton in ForbidSearch(problem).next_batch(skeletons):
                if isinstance(sample_plan(ctx, problem, skeleton, budget), BoundPlan):
                    break
            planner.pinocchio_model = model
            ctx.restore(ctx.snapshot())
    for module in (paths, place, push):
        module.plan_path = real_plan_path  # type: ignore[attr-defined]
    return ik_calls, moves


def ik_settings(ctx: Context, calls: list[tuple]) -> None:  # type: ignore[type-arg]
    model = ctx.world.planner.pinocchio_model
    for label, kw in (
        ("mplib default (dt 0.1, 1000 iterations)", {}),
        (
            f"project (dt {kinematics.CLIK_STEP}, {kinematics.CLIK_ITERATIONS} iterations)",
            {"dt": kinematics.CLIK_STEP, "max_iter": kinematics.CLIK_ITERATIONS},
        ),
    ):
        solved = 0
        t0 = time.perf_counter()
        for index, goal, init, lower, upper in calls:
            q, _, _ = model.compute_IK_CLIK_JL(index, goal, init, lower, upper, **kw)
            model.compute_forward_kinematics(q)
            pose = model.get_link_pose(index)
            position = float(np.linalg.norm(pose[:3] - goal[:3]))
            angle = 2 * float(np.arccos(min(1.0, abs(float(np.dot(pose[3:], goal[3:]))))))
            solved += position <= kinematics.POSITION_TOLERANCE and angle <= kinematics.ANGLE_TOLERANCE
        per = (time.perf_counter() - t0) / max(1, len(calls))
        print(f"IK {label}: {solved}/{len(calls)} solved, {per * 1e3:.2f} ms per query")


def move_planners(moves: list[tuple[Context, MoveQuery]], only_project: bool = False) -> None:
    hard = []
    for ctx, move in moves:
        ctx.restore(move.snapshot)
        if paths.straight_path(ctx.world, move.start, move.goal)[0] is None:
            hard.append((ctx, move))
    print(f"moves: {len(moves)} asked for, {len(moves) - len(hard)} straight lines; the other {len(hard)}:")
    variants: list[tuple[str, object]] = [
        (f"whole-body RRT step {step}", RRTSettings(step=step, resolution=paths.SWEEP_STEP, max_iterations=1000))
        for step in (0.5, 1.0, 1.5, 2.0)
    ]
    variants += [
        (
            f"whole-body RRT step 1.5, trees checked at {coarse * 100:.0f} cm (lazy), path at 2 cm",
            RRTSettings(step=1.5, resolution=paths.SWEEP_STEP, max_iterations=1000, search_resolutions=(coarse,)),
        )
        for coarse in (0.08, 0.15, 0.25, 0.4)
    ]
    variants.append(("project (trees at 25 cm, then 8 cm), path at 2 cm", paths.MOVE))
    variants.append(
        ("project, but uniform samples only (none near a tree of few nodes)", replace(paths.MOVE, local_sigma=None))
    )
    variants.append(("staged: fold arm, drive, unfold (each 200 iterations), then whole body", "staged"))
    if only_project:
        variants = [v for v in variants if v[0].startswith("project")]
    for label, settings in variants:
        outcomes: list[tuple[bool, float]] = []
        for ctx, move in hard:
            for seed in range(3):
                ctx.restore(move.snapshot)
                rng = np.random.default_rng(seed)
                t0 = time.perf_counter()
                if settings == "staged":
                    found = staged(ctx, move, rng)
                else:
                    group = paths.GroupPlanner(ctx.world, paths.WHOLE_BODY, rng)
                    found = group.plan(move.start, move.goal, settings)  # type: ignore[arg-type]
                outcomes.append((found is not None, time.perf_counter() - t0))
        _report(label, outcomes)
    if not only_project:
        ompl(hard)


def _report(label: str, outcomes: list[tuple[bool, float]], extra: str = "") -> None:
    times = [t for _, t in outcomes]
    print(
        f"  {label}: {sum(ok for ok, _ in outcomes)}/{len(outcomes)} solved, "
        f"mean {statistics.mean(times):.2f} s, median {statistics.median(times):.2f} s{extra}"
    )


def ompl(hard: list[tuple[Context, MoveQuery]]) -> None:
    """mplib 0.1.1's OMPL RRT-Connect (what the project used first), its paths re-checked at the 2 cm sweep."""
    for simplify in (False, True):
        outcomes: list[tuple[bool, float]] = []
        colliding = 0
        for ctx, move in hard:
            ctx.restore(move.snapshot)
            world = ctx.world
            planning_world = world.planner.planning_world
            names = [f"{owner}/{i}" for i, owner in enumerate(world.obstacles.owners)]
            for name, obj in zip(names, world.obstacles.objects, strict=True):
                planning_world.set_normal_object(name, obj)
            group = np.asarray(world.planner.move_group_joint_indices)
            for _ in range(3):
                world.planner.robot.set_qpos(move.start, True)
                t0 = time.perf_counter()
                status, found = world.planner.planner.plan(
                    move.start[group], [move.goal[group]], time=1.5, range=0.15, no_simplification=not simplify
                )
                outcomes.append((status.startswith("Exact"), time.perf_counter() - t0))
                if outcomes[-1][0]:
                    full = np.tile(move.start, (len(found), 1))
                    full[:, group] = found
                    free = all(paths.straight_path(world, a, b)[0] is not None for a, b in itertools.pairwise(full))
                    colliding += not free
            for name in names:
                planning_world.remove_normal_object(name)
        label = f"OMPL RRT-Connect via mplib, {'simplified' if simplify else 'not simplified'}"
        _report(label, outcomes, f"; {colliding} of the paths found collide when checked at 2 cm")


def staged(ctx: Context, move: MoveQuery, rng: np.random.Generator) -> np.ndarray | None:
    """The alternative `plan_path` does not use: fold the arm (base fixed), drive, unfold; else whole body."""
    world = ctx.world
    arm = np.array([world.index(j) for j in FETCH.group("arm")])
    here, there = move.start.copy(), move.goal.copy()
    here[arm] = there[arm] = FETCH.keyframe("tucked").values(FETCH.group("arm"))
    stage = RRTSettings(resolution=paths.SWEEP_STEP, max_iterations=200)
    if not (world.collisions(here) or world.collisions(there)):
        legs = []
        for joints, a, b in (
            (FETCH.group("arm"), move.start, here),
            (FETCH.joints("base", "torso"), here, there),
            (FETCH.group("arm"), there, move.goal),
        ):
            leg = paths.GroupPlanner(world, joints, rng).plan(a, b, stage)
            if leg is None:
                break
            legs.append(leg)
        else:
            return np.concatenate(legs)
    return paths.GroupPlanner(world, paths.WHOLE_BODY, rng).plan(move.start, move.goal, paths.MOVE)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="*", default=["one_fridge_table_in", "two_fridge_in"])
    parser.add_argument("--seeds", type=int, default=3, help="problems per task whose refinements are logged")
    parser.add_argument("--skeletons", type=int, default=6, help="skeletons refined per problem, at most")
    parser.add_argument("--checks", type=int, default=500, help="random configurations for the collision check")
    parser.add_argument(
        "--only-project", action="store_true", help="moves: the project's planner with and without local samples only"
    )
    args = parser.parse_args()
    if args.seeds < 1 or args.skeletons < 1 or args.checks < 1:
        parser.error("--seeds, --skeletons and --checks must be positive")
    realised = realise(load_task(TASKS_DIR / "two_fridge_in.yaml"), 0)
    collision_checks(Context.create(realised.built, 0), args.checks)
    ik_calls, moves = log_queries(args.tasks, args.seeds, args.skeletons)
    ik_settings(moves[0][0] if moves else Context.create(realised.built, 0), ik_calls)
    move_planners(moves, args.only_project)


if __name__ == "__main__":
    main()
