"""Where a binding attempt is in a skeleton's search, its seed, and the memo that shares it between skeletons.

SAMPLE-PLAN binds a skeleton's manipulations depth first, each with a few retries. An attempt is named by
the skeleton up to and including its action (canonical: free parameters renamed by first appearance), the
next manipulation when the action is a pick (its grasp must suit that place), and the retry index taken at
every level above it. Each attempt draws from a generator seeded by that name and the problem's seed, so
its outcome depends on nothing else: not on which skeletons were refined before, nor in what order. That
makes a skeleton's label a function of the problem and the skeleton, and lets skeletons that share a prefix
share that prefix's attempts: the first skeleton computes them, the others look them up (`BindMemo`).
"""

import hashlib
from dataclasses import dataclass, field

import numpy as np

from pigi_sapien.domain.terms import Action, Skeleton
from pigi_sapien.motion.collision_world import CheckLog
from pigi_sapien.motion.context import Snapshot
from pigi_sapien.motion.results import Binding, Failure


def attempt_name(canonical: Skeleton, index: int, after: Action | None, path: tuple[int, ...]) -> str:
    """The attempt's name: the canonical prefix, the pick's next action, the retry at each level."""
    prefix = " ".join(str(a) for a in canonical.actions[: index + 1])
    ahead = str(after) if after is not None and canonical.actions[index].name == "pick" else ""
    return f"{prefix} | {ahead} | {'.'.join(map(str, path))}"


def attempt_rng(seed: int, name: str) -> np.random.Generator:
    """A generator for one attempt: stable across processes and machines (not Python's salted hash)."""
    digest = hashlib.sha256(name.encode()).digest()
    return np.random.default_rng([seed, int.from_bytes(digest[:8], "little")])


@dataclass
class Remembered:
    result: Binding | Failure
    after: Snapshot | None  # the scene once the binding is made (None for a failure: the scene is restored)
    log: CheckLog  # what its checks met (for the conflict sets)
    samples: int  # samples it drew (the budget counts them as if they were drawn again)
    seconds: float = 0.0  # what computing it took (what each recall saves)


@dataclass
class BindMemo:
    """Attempts of one problem's skeletons, by name. Valid for one scene and one seed only."""

    seed: int
    attempts: dict[str, Remembered] = field(default_factory=dict)
    hits: int = 0
    saved_seconds: float = 0.0  # computing time the recalled attempts took when first made

    def get(self, name: str) -> Remembered | None:
        found = self.attempts.get(name)
        if found is not None:
            self.hits += 1
            self.saved_seconds += found.seconds
        return found

    def put(self, name: str, remembered: Remembered) -> None:
        self.attempts[name] = remembered
