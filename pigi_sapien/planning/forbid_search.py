"""FORBID-SEARCH: distinct plan skeletons in non-decreasing length, never one returned before.

The search runs on a compiled, tuple-based copy of the kitchen abstraction (`domain.kitchen`): a state
is where each food is (region and pose symbol), which food is held and which doors have been pulled.
For a length bound L it enumerates, depth first and in a fixed order, every plan of exactly L actions
that reaches the goal only at its last action and never revisits an abstract state, pruning with an
exact lower bound on the manipulations still needed. Plans come out in canonical form (free parameters
numbered by first appearance), so identity is exact-sequence identity up to renaming.

NEW-PARAMETERS: when no skeleton of the current length is left, `search()` returns None; the caller
calls `new_parameters()`, which widens the bound by one manipulation (two actions: a move and the
manipulation, with the new optimistic poses, angles, grasps and configurations they need). `bound` and
`exhausted_up_to` tell callers that there are no more skeletons up to a given length.
"""

import logging
from collections.abc import Iterator
from dataclasses import dataclass

from pigi_sapien.domain.kitchen import check_goal
from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Action, Skeleton

log = logging.getLogger(__name__)

# Internal manipulation records: ("pull", door) | ("pick", food, region, pose) | ("place", food, region, pose)
Step = tuple[str, int, str, str]
State = tuple[tuple[tuple[str, str], ...], int, int]  # (food locations, held food or -1, pulled-doors bitmask)


@dataclass(frozen=True)
class _Compiled:
    foods: tuple[str, ...]
    init_locations: tuple[tuple[str, str], ...]  # (region, pose symbol) per food
    regions: tuple[tuple[str, ...], ...]  # regions each food can be placed in, in a fixed order
    doors: tuple[str, ...]
    door_positions: tuple[str, ...]
    holding_goal: int  # food index, or -1
    place_goals: tuple[tuple[int, str], ...]  # (food index, region)


def _compile(problem: Problem) -> _Compiled:
    check_goal(problem)
    foods = tuple(o.name for o in problem.of_kind("food"))
    index = {f: i for i, f in enumerate(foods)}
    at_pose = {f: p for f, p in problem.holds("AtPose")}
    supported = {(f, p): r for f, p, r in problem.holds("Supported")}
    locations = tuple((supported[(f, at_pose[f])], at_pose[f]) for f in foods)
    placeable = set(problem.holds("Containable")) | set(problem.holds("Stackable"))
    region_order = [o.name for o in problem.objects if o.kind in ("table", "space")]
    regions = tuple(tuple(r for r in region_order if (f, r) in placeable) for f in foods)
    handled = {d for (d,) in problem.holds("HasHandle")}
    doors = tuple(o.name for o in problem.of_kind("door") if o.name in handled)  # the doors that can be pulled
    positions = {d: a for d, a in problem.holds("AtPosition")}
    holding = [index[lit.args[0]] for lit in problem.goal if lit.predicate == "Holding"]
    places = tuple((index[lit.args[0]], lit.args[1]) for lit in problem.goal if lit.predicate in ("In", "On"))
    return _Compiled(
        foods, locations, regions, doors, tuple(positions[d] for d in doors), holding[0] if holding else -1, places
    )


class ForbidSearch:
    def __init__(self, problem: Problem, max_length: int = 30, forbid_state_loops: bool = True) -> None:
        self.problem = problem
        self.c = _compile(problem)
        self.max_length = max_length
        self.forbid_state_loops = forbid_state_loops
        self.forbidden: set[Skeleton] = set()
        self.returned = 0
        start = self._initial_state()
        self.bound = 2 * self._remaining(start)
        self.exhausted_up_to = self.bound - 2  # no plan is shorter than the minimum
        self._stream: Iterator[Skeleton] = self._enumerate(self.bound)

    # --- public interface (Algorithm 1) -------------------------------------------------------------
    def search(self) -> Skeleton | None:
        """The next skeleton of the current length not returned or forbidden before, or None."""
        for skeleton in self._stream:
            if skeleton not in self.forbidden:
                self.forbidden.add(skeleton)
                self.returned += 1
                return skeleton
        self.exhausted_up_to = self.bound
        return None

    def new_parameters(self) -> bool:
        """Widen the bound by one manipulation; False once `max_length` is reached."""
        if self.bound + 2 > self.max_length:
            return False
        self.exhausted_up_to = max(self.exhausted_up_to, self.bound)
        log.debug("no more skeletons up to length %d; new parameters for length %d", self.bound, self.bound + 2)
        self.bound += 2
        self._stream = self._enumerate(self.bound)
        return True

    def forbid(self, skeleton: Skeleton) -> None:
        self.forbidden.add(skeleton.canonical())

    def next_batch(self, k: int) -> list[Skeleton]:
        """Up to k skeletons, widening the bound as needed (fewer only when `max_length` is exhausted)."""
        batch: list[Skeleton] = []
        while len(batch) < k:
            skeleton = self.search()
            if skeleton is not None:
                batch.append(skeleton)
            elif not self.new_parameters():
                break
        return batch

    # --- the abstraction -----------------------------------------------------------------------------
    def _initial_state(self) -> State:
        return (self.c.init_locations, -1, 0)

    def _remaining(self, state: State) -> int:
        """Manipulations still needed, ignoring doors (exact for one goal literal; admissible always)."""
        locations, held, _ = state
        need = 0
        picks_needed = False
        for food, region in self.c.place_goals:
            if held == food:
                need += 1
            elif locations[food][0] != region:
                need += 2
                picks_needed = True
        if self.c.holding_goal >= 0 and held != self.c.holding_goal:
            need += 1
            picks_needed = True
        if held >= 0 and picks_needed and all(held != f for f, _ in self.c.place_goals):
            need += 1  # put the held food down first
        return need

    def _satisfied(self, state: State) -> bool:
        return self._remaining(state) == 0

    def _successors(self, state: State, placed: dict[tuple[int, str], int]) -> Iterator[tuple[Step, State]]:
        locations, held, pulled = state
        if held < 0:
            for d in range(len(self.c.doors)):
                if not pulled >> d & 1:
                    yield ("pull", d, "", ""), (locations, held, pulled | 1 << d)
            for f, (region, pose) in enumerate(locations):
                new_locations = (*locations[:f], ("", ""), *locations[f + 1 :])
                yield ("pick", f, region, pose), (new_locations, f, pulled)
        else:
            f = held
            init_region, init_pose = self.c.init_locations[f]
            for region in self.c.regions[f]:
                k = placed.get((f, region), 0) + 1
                pose = f"?p:{f}:{region}:{k}"
                new_locations = (*locations[:f], (region, pose), *locations[f + 1 :])
                yield ("place", f, region, pose), (new_locations, -1, pulled)
                if region == init_region:
                    back = (*locations[:f], (region, init_pose), *locations[f + 1 :])
                    yield ("place", f, region, init_pose), (back, -1, pulled)

    def _enumerate(self, length: int) -> Iterator[Skeleton]:
        if length % 2:
            return
        target = length // 2
        start = self._initial_state()
        steps: list[Step] = []
        visited = {start}
        placed: dict[tuple[int, str], int] = {}

        def dfs(state: State, depth: int) -> Iterator[Skeleton]:
            if depth == target:
                if self._satisfied(state):
                    yield self._skeleton(steps)
                return
            if depth > 0 and self._satisfied(state):
                return  # the goal was reached early: the longer plan is not a new way to reach it
            if depth + self._remaining(state) > target:
                return
            for step, nxt in self._successors(state, placed):
                if self.forbid_state_loops and nxt in visited:
                    continue
                key = (step[1], step[2])
                if step[0] == "place" and step[3].startswith("?"):
                    placed[key] = placed.get(key, 0) + 1
                steps.append(step)
                visited.add(nxt)
                yield from dfs(nxt, depth + 1)
                visited.discard(nxt)
                steps.pop()
                if step[0] == "place" and step[3].startswith("?"):
                    placed[key] -= 1

        yield from dfs(start, 0)

    def _skeleton(self, steps: list[Step]) -> Skeleton:
        """Interleave moves and name the free parameters by first appearance (the canonical form)."""
        counters = {"q": 0, "g": 0, "t": 0, "a": 0, "p": 0}

        def fresh(kind: str) -> str:
            counters[kind] += 1
            return f"?{kind}{counters[kind]}"

        actions: list[Action] = []
        base = "q0"
        grasp = ""
        poses: dict[str, str] = {}
        for kind, index, region, pose in steps:
            new_base = fresh("q")
            actions.append(Action("move", (), (base, new_base)))
            base = new_base
            if kind == "pull":
                door = self.c.doors[index]
                a_new, g, t = fresh("a"), fresh("g"), fresh("t")
                actions.append(Action("pull_open", (door,), (self.c.door_positions[index], a_new, base, g, t)))
            elif kind == "pick":
                symbol = poses.get(pose, pose)
                grasp = fresh("g")
                actions.append(Action("pick", (self.c.foods[index], region), (symbol, base, grasp, fresh("t"))))
            else:
                if pose.startswith("?"):
                    poses[pose] = fresh("p")
                symbol = poses.get(pose, pose)
                actions.append(Action("place", (self.c.foods[index], region), (symbol, base, grasp, fresh("t"))))
        return Skeleton(tuple(actions))
