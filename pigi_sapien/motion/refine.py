"""SAMPLE-PLAN: bind one skeleton's free parameters by sampling, with backtracking, under a budget.

Backtracking is conflict-directed: a failure that no robot configuration could avoid names the scene
objects that caused it (`Failure.blockers`, e.g. a closed door), and the search jumps back to the last
action that changed one of them, or gives up when none did.

When an action's retries have all failed otherwise, the same jump is made on its conflict set: the
objects the action involves (its food, every part of its fridge) and every object any of its checks met
(`CollisionWorld.log`). Its samples depend on nothing else, since base, grasp and IK seeds are drawn
afresh whatever the robot did before (`samplers.seed_at_base`), except the move from where the robot
stands and a table approach, which faces the food from there: a failure where a move found no path,
or on a table, backtracks chronologically. Rebinding an action that changed none of those objects would
only draw again from the same distribution on the same scene.

Each manipulation is bound together with the move before it (the move's target configuration is where
the manipulation starts). On failure the deepest action reached is reported with its most common
cause, e.g. `pick(tomato1, fridge1:space1): collision with fridge1:door1`.
"""

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import sapien

from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Action, Skeleton, is_free
from pigi_sapien.motion.bind_memo import BindMemo, Remembered, attempt_name, attempt_rng
from pigi_sapien.motion.collision_world import CheckLog, OutOfTime
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.pick import bind_pick
from pigi_sapien.motion.place import bind_place, placeable
from pigi_sapien.motion.pull import bind_pull
from pigi_sapien.motion.results import Binding, Failure, Segment

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Budget:
    seconds: float = 60.0  # per skeleton: a safety net (the samples decide), reported apart when hit
    samples: int = 200  # binder samples per skeleton
    retries: int = 2  # alternative bindings of an action before backtracking further
    # Conflict-directed backjumping on `Failure.blockers`; off, backtracking is purely chronological (every
    # earlier action is rebound `retries` times), as in a plain SAMPLE-PLAN.
    backjump: bool = True
    # The binders' robot-independent pre-checks before IK (`Context.prechecks`); off with backjumping in
    # plain refinement, the paper's setting, where a false positive costs its full sample budget.
    prechecks: bool = True


@dataclass
class BoundPlan:
    skeleton: Skeleton
    actions: list[Action]  # the skeleton with every free parameter replaced by a bound name
    values: dict[str, list[float]]  # bound name -> value
    segments: list[Segment]
    samples: int = 0  # binder samples drawn for it
    bindings: int = 0  # actions bound on the way (those later undone included)


@dataclass
class RefineFailure:
    skeleton: Skeleton
    action_index: int  # index into skeleton.actions of the action that could not be bound
    reason: str
    seconds: float
    counts: dict[str, int] = field(default_factory=dict)
    bindings: int = 0  # actions bound (and later undone) on the way
    ended: str = ""  # how the search gave up: one of ENDINGS
    samples: int = 0  # binder samples drawn for it

    def __str__(self) -> str:
        action = self.skeleton.actions[self.action_index]
        return f"{action.name}({', '.join(action.objects)}): {self.reason}"


NOTHING_BOUND = "nothing to bind"
# How a refinement that found no plan ended: no earlier action could change a failure's blockers (robot-
# independent), nor its conflict set; every retry of the first action failed; the sample budget was spent;
# the time cap (a safety net) or the planner's timeout stopped it.
ENDINGS = ("blockers", "conflicts", "retries", "samples", "time cap", "timeout")


class _OutOfBudget(Exception):
    """The skeleton's sample budget is spent."""


def _bind(ctx: Context, problem: Problem, action: Action, after: Action | None = None) -> Binding | Failure:
    """Bind one manipulation; `after` is the next one of the skeleton (a pick prefers grasps it can use)."""
    if action.name == "pull_open":
        fridge, door = action.objects[0].split(":")
        return bind_pull(ctx, fridge, door)
    if action.name == "pick":
        food = action.objects[0]
        into = after.objects[1] if after is not None and after.name == "place" and after.objects[0] == food else ""
        # Into a fridge: a grasp that fits it (a look-ahead by the hand check: a pre-check too).
        then = placeable(ctx, food, into) if ":" in into and ctx.prechecks else None
        return bind_pick(ctx, food, action.objects[1], then=then)
    if action.name == "place":
        food, region = action.objects
        pose_symbol = action.values[0]
        fixed = None
        if not is_free(pose_symbol):
            v = problem.value(pose_symbol)
            fixed = sapien.Pose(list(v[:3]), list(v[3:7]))
        return bind_place(ctx, food, region, fixed)
    return Failure(f"unknown action {action.name}")


def _involved(ctx: Context, action: Action) -> set[str]:
    """Scene objects an action's outcome depends on, besides those its checks meet: its own objects
    and, for a fridge, every part of that fridge (a door's angle shapes how its compartments are reached)."""
    out = set()
    for name in action.objects:
        out.add(name)
        if ":" in name:
            fridge = name.split(":")[0]
            out |= {n for n in ctx.built.segments if n == fridge or n.startswith(f"{fridge}:")}
    return out


def _history_free(action: Action, log: CheckLog) -> bool:
    """Whether a failed binding's samples did not depend on where earlier actions left the robot."""
    on_table = action.name in ("pick", "place") and ":" not in action.objects[1]
    return not log.failed_moves and not on_table


def sample_plan(
    ctx: Context,
    problem: Problem,
    skeleton: Skeleton,
    budget: Budget = Budget(),
    deadline: float | None = None,
    memo: BindMemo | None = None,
) -> BoundPlan | RefineFailure:
    """Bind the skeleton; the context's scene ends in the plan's final state on success, restored on failure.

    Each binding attempt draws from its own generator (`bind_memo.attempt_rng`), so the outcome does not
    depend on what was refined before. `memo` (one per problem) shares attempts between skeletons with a
    common prefix. `deadline` (a `time.perf_counter()` time, e.g. the planner's overall timeout) stops
    refinement there even in the middle of a binder, as does `budget.seconds`."""
    start = time.perf_counter()
    stop_at = start + budget.seconds if deadline is None else min(start + budget.seconds, deadline)
    if memo is not None and memo.seed != ctx.seed:
        raise ValueError(f"a memo of seed {memo.seed} used with a context of seed {ctx.seed}")
    canonical = skeleton.canonical()
    spent = 0  # samples drawn for this skeleton, remembered attempts included
    manipulations = [i for i, a in enumerate(skeleton.actions) if a.name != "move"]
    bindings: list[Binding] = []
    deepest: tuple[int, Failure] = (manipulations[0] if manipulations else 0, Failure(NOTHING_BOUND))
    initial = ctx.snapshot()
    ctx.prechecks = budget.prechecks
    bound_count = 0
    ended = "retries"  # how the last jump that gave up was decided (ENDINGS)

    def check_budget() -> None:
        if time.perf_counter() > stop_at:
            raise OutOfTime
        if spent > budget.samples:
            raise _OutOfBudget

    def culprit(blockers: frozenset[str]) -> int:
        """The deepest bound manipulation that changed one of the blockers (-1: none did)."""
        return max((j for j, b in enumerate(bindings) if b.changed & blockers), default=-1)

    def attempt(k: int, path: tuple[int, ...]) -> Binding | Failure:
        """Bind manipulation k on retry path `path`, or recall it; the scene as the binding leaves it."""
        nonlocal spent
        index = manipulations[k]
        after = skeleton.actions[manipulations[k + 1]] if k + 1 < len(manipulations) else None
        name = attempt_name(canonical, index, canonical.actions[manipulations[k + 1]] if after else None, path)
        known = memo.get(name) if memo is not None else None
        if known is not None:
            spent += known.samples
            if known.after is not None:
                ctx.restore(known.after)
            ctx.world.log = known.log
            return known.result
        ctx.world.log = CheckLog()
        ctx.rng = attempt_rng(ctx.seed, name)
        first, began = ctx.samples, time.perf_counter()
        result = _bind(ctx, problem, skeleton.actions[index], after)
        spent += ctx.samples - first
        kind, took = skeleton.actions[index].name, time.perf_counter() - began
        ctx.bind_seconds[kind] = ctx.bind_seconds.get(kind, 0.0) + took
        state = None
        if isinstance(result, Binding):
            # Continue from the scene as a snapshot restores it, recalled or not: restoring zeroes what a
            # snapshot does not hold (velocities, drive targets), and both ways must go on alike.
            state = ctx.snapshot()
            ctx.restore(state)
        if memo is not None:
            memo.put(name, Remembered(result, state, ctx.world.log, ctx.samples - first, took))
        return result

    def search(k: int, path: tuple[int, ...] = ()) -> int | None:
        """Bind manipulations k onward: None when all are bound, else the deepest level worth rebinding."""
        nonlocal deepest, bound_count, ended
        if k == len(manipulations):
            return None
        index = manipulations[k]
        action = skeleton.actions[index]
        conflicts: set[str] | None = set()  # None once a retry bound, or failed depending on the past
        for retry in range(budget.retries):
            check_budget()
            before = ctx.snapshot()
            result = attempt(k, (*path, retry))
            if isinstance(result, Failure):
                if index >= deepest[0]:
                    deepest = (index, result)
                ctx.restore(before)
                if result.blockers is not None and budget.backjump:
                    # Conflict-directed backjumping: retrying here, or rebinding actions that left the
                    # blockers as they were, samples from the same blocked set.
                    ended = "blockers"
                    return culprit(result.blockers)
                if conflicts is not None:
                    log = ctx.world.log
                    conflicts = conflicts | log.touched | _involved(ctx, action) if _history_free(action, log) else None
                continue
            conflicts = None
            bindings.append(result)
            bound_count += 1
            target = search(k + 1, (*path, retry))
            if target is None:
                return None
            bindings.pop()
            ctx.restore(before)
            if target < k:
                return target
        if conflicts is not None and budget.backjump:
            ended = "conflicts"
            return culprit(frozenset(conflicts))  # every retry failed on the same scene (module notes)
        ended = "retries"
        return k - 1

    ctx.world.deadline = stop_at
    try:
        found = search(0) is None
    except (_OutOfBudget, OutOfTime) as stop:
        found = False
        timed_out = deadline is not None and time.perf_counter() >= deadline and deadline < start + budget.seconds
        # The sample budget decides; the per-skeleton seconds are a safety net, reported apart when hit.
        ended = "timeout" if timed_out else "samples" if isinstance(stop, _OutOfBudget) else "time cap"
        why = {
            "timeout": "stopped at the planning timeout",
            "samples": "budget exhausted",
            "time cap": f"time cap of {budget.seconds:g} s reached",
        }[ended]
        started = deepest[1].reason != NOTHING_BOUND
        reason = f"{why} ({deepest[1].reason})" if started else why
        deepest = (deepest[0], Failure(reason, deepest[1].counts))
    finally:
        ctx.world.deadline = None
    seconds = time.perf_counter() - start
    if not found:
        ctx.restore(initial)
        reason, counts = deepest[1].reason, deepest[1].counts
        return RefineFailure(skeleton, deepest[0], reason, seconds, counts, bound_count, ended, spent)
    plan = _bound(skeleton, manipulations, bindings)
    plan.samples, plan.bindings = spent, bound_count
    return plan


def refiner(
    ctx: Context, problem: Problem, budget: Budget, share_prefixes: bool = True
) -> Callable[[Skeleton, float], tuple[BoundPlan | None, str]]:
    """SAMPLE-PLAN as BATCH-SORTED-TAMP's refine step: (skeleton, seconds left) -> (plan or None, reason).

    The seconds left before the planner's overall timeout cap this refinement too, so a run ends there.
    With `share_prefixes`, skeletons refined later recall the attempts of common prefixes (`BindMemo`)."""
    memo = BindMemo(ctx.seed) if share_prefixes else None

    def refine(skeleton: Skeleton, seconds_left: float) -> tuple[BoundPlan | None, str]:
        deadline = time.perf_counter() + seconds_left
        bound = sample_plan(ctx, problem, skeleton, budget, deadline=deadline, memo=memo)
        return (bound, "") if isinstance(bound, BoundPlan) else (None, str(bound))

    return refine


def bound_name(symbol: str) -> str:
    """`?p1` bound becomes `p1*`: starred, so it never reads like an initial value (`p1` is a food's pose)."""
    return f"{symbol[1:]}*"


def _bound(skeleton: Skeleton, manipulations: list[int], bindings: list[Binding]) -> BoundPlan:
    """Name every free parameter after the value bound to it (moves take their target from the next manipulation)."""
    values: dict[str, list[float]] = {}
    segments: list[Segment] = []
    for index, binding in zip(manipulations, bindings, strict=True):
        move, action = skeleton.actions[index - 1], skeleton.actions[index]
        roles = {"q": move.values[1]}
        for symbol in action.values:
            if is_free(symbol) and symbol[1] in ("a", "p", "g"):
                roles.setdefault(symbol[1], symbol)
        for role, symbol in roles.items():
            if role in binding.values and is_free(symbol):
                values[bound_name(symbol)] = binding.values[role]
        segments += binding.segments
    actions = [
        Action(a.name, a.objects, tuple(bound_name(v) if is_free(v) else v for v in a.values)) for a in skeleton.actions
    ]
    return BoundPlan(skeleton, actions, values, segments)
