"""PIGINet's input sequence: one token per action of the skeleton, per goal literal, per initial literal,
in that order (pure data: no torch here).

A token names its word (the action or predicate), the objects it mentions and the continuous values it
mentions (symbols: initial ones such as `p0` with numbers in the `Problem`, free `?` parameters without).
What the ablation switches remove is removed here, so the model never sees it.
"""

import hashlib
import random
from dataclasses import dataclass
from typing import Literal

from pigi_sapien.domain.problem import Problem
from pigi_sapien.domain.terms import Action, Skeleton, is_free
from pigi_sapien.learning.settings import ModelSettings

Part = Literal[0, 1, 2]
PLAN: Part = 0
GOAL: Part = 1
INIT: Part = 2

# The kinds of continuous value, by the letter a symbol starts with (after `?` for free ones).
VALUE_KINDS = ("p", "a", "q", "g", "t")  # pose, door angle, base configuration, grasp, trajectory
KNOWN_KINDS = {"p": "pose", "a": "angle", "q": "conf"}


@dataclass(frozen=True)
class Token:
    part: Part
    index: int  # the action's place in the plan (plan tokens); 0 for goal and initial tokens
    word: str  # action or predicate name
    objects: tuple[str, ...]
    values: tuple[str, ...]


def value_kind(symbol: str) -> str:
    return symbol[1] if is_free(symbol) else symbol[0]


def _kept_values(symbols: tuple[str, ...], settings: ModelSettings) -> tuple[str, ...]:
    if settings.values == "none":
        return ()
    dropped = {"no_poses": "p", "no_angles": "a"}.get(settings.values)
    return tuple(s for s in symbols if value_kind(s) != dropped)


def problem_seed(problem: Problem) -> int:
    """A stable seed from a problem's name: the order of initial tokens when nothing is random (scoring)."""
    return int.from_bytes(hashlib.sha256(problem.name.encode()).digest()[:8], "little")


def plan_token(index: int, action: Action, settings: ModelSettings) -> Token:
    return Token(PLAN, index, action.name, action.objects, _kept_values(action.values, settings))


def context_tokens(
    problem: Problem, settings: ModelSettings, rng: random.Random | None = None
) -> tuple[tuple[Token, ...], tuple[Token, ...]]:
    """The goal tokens and every initial token, shuffled (by `rng`, else by the problem's stable seed):
    the same for every skeleton of a problem when nothing is random, so a scorer builds them once."""
    known = {symbol for symbol, _ in problem.values}
    goal = tuple(Token(GOAL, 0, lit.predicate, lit.args, ()) for lit in problem.goal)
    init: list[Token] = []
    if settings.init:
        dropped = settings.dropped_init()
        for lit in problem.init:
            if lit.predicate in dropped:
                continue
            objects = tuple(a for a in lit.args if a not in known)
            values = _kept_values(tuple(a for a in lit.args if a in known), settings)
            init.append(Token(INIT, 0, lit.predicate, objects, values))
        (rng or random.Random(problem_seed(problem))).shuffle(init)
    return goal, tuple(init)


def init_room(plan: int, goal: int, settings: ModelSettings) -> int:
    """How many initial tokens follow `plan` actions and `goal` goal tokens: plan and goal are never cut."""
    return max(settings.max_tokens - plan - goal, 0)


def tokenize(
    problem: Problem, skeleton: Skeleton, settings: ModelSettings, rng: random.Random | None = None
) -> tuple[Token, ...]:
    """The sequence for (I, pi, G). Initial tokens are shuffled (by `rng`, else by the problem's own stable
    seed, so scoring is deterministic) and cut so that the sequence has at most `max_tokens` tokens; the
    plan and the goal are never cut."""
    plan = tuple(plan_token(i, a, settings) for i, a in enumerate(skeleton.actions))
    goal, init = context_tokens(problem, settings, rng)
    return (*plan, *goal, *init[: init_room(len(plan), len(goal), settings)])
