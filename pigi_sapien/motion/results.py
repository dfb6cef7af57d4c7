"""What binding an action yields: path segments for the solution, bound values, or a named failure."""

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from pigi_sapien.motion.context import Snapshot
from pigi_sapien.motion.kinematics import IKResult

HandCheck = Callable[[np.ndarray, float], bool]  # (configuration, door angle) -> the hand is where it must be


@dataclass
class Segment:
    kind: str  # "move", "approach", "lift", "pull", "retreat"
    path: np.ndarray  # (n, dof) configurations, mplib joint order
    held: str | None = None  # food carried along this segment
    door: tuple[str, str, float, float] | None = None  # (fridge, joint, from angle, to angle) for pulls
    door_angles: np.ndarray | None = None  # for pulls: the door's angle at each configuration of `path`
    # The scene as the path was checked (for checking corner blends later), and how it was checked.
    state: "Snapshot | None" = None
    ignore_held: bool = False  # the held food may touch things (lifting it off its support)
    tolerate: str | None = None  # a door the hand may touch (it holds its handle)
    keep: HandCheck | None = None  # what a blend must also keep (a pull: the hand on the handle)


@dataclass
class Binding:
    """Continuous values for one manipulation (and the move before it) and the motions that realise it."""

    values: dict[str, list[float]]  # free symbol -> value ("?q2" -> configuration, "?p1" -> pose, ...)
    segments: list[Segment]
    changed: frozenset[str] = frozenset()  # scene objects whose state this binding changed (a door, a food)


@dataclass
class Failure:
    reason: str  # "no IK", "collision with <object>", "no motion plan", "unstable placement", ...
    counts: dict[str, int] = field(default_factory=dict)  # how often each cause stopped a sample
    # Set when every sample failed because of these scene objects' current state alone, whatever the robot's
    # configuration (e.g. the hand alone hits a closed door at every grasp). Rebinding earlier actions that
    # leave them unchanged cannot help, so SAMPLE-PLAN backjumps past those actions.
    blockers: frozenset[str] | None = None

    @staticmethod
    def summarise(
        results: list[IKResult], extra: dict[str, int] | None = None, blockers: Iterable[str] | None = None
    ) -> "Failure":
        """The most common cause: the obstacle hit by most samples, else other causes, else no IK.

        With `blockers` (the failure is independent of the robot), the failure's blockers are those
        objects and every obstacle the results hit."""
        failure = Failure._most_common(results, extra)
        if blockers is not None:
            failure.blockers = frozenset({*blockers, *(c.obstacle for r in results for c in r.collisions)})
        return failure

    @staticmethod
    def _most_common(results: list[IKResult], extra: dict[str, int] | None) -> "Failure":
        counts: dict[str, int] = dict(extra or {})
        for r in results:
            keys = (
                sorted({c.obstacle for c in r.collisions})
                if r.reason == "collision"
                else ["too wide to grasp" if r.reason == "too wide" else "no IK"]
            )
            for key in keys:
                counts[key] = counts.get(key, 0) + 1
        collided = {k: v for k, v in counts.items() if k not in ("no IK", "too wide to grasp", *(extra or {}))}
        if collided:
            return Failure(f"collision with {max(collided, key=lambda k: collided[k])}", counts)
        others = {k: v for k, v in counts.items() if k != "no IK"}
        if others:
            return Failure(max(others, key=lambda k: others[k]), counts)
        return Failure("no IK" if counts else "no samples", counts)
