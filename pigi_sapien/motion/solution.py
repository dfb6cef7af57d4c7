"""A bound plan's motions as one time-stamped trajectory: each segment timed exactly along its checked path
(`timing.parameterise`), segments meeting at rest where one ends and the next begins."""

from dataclasses import dataclass

import numpy as np

from pigi_sapien.motion.refine import BoundPlan
from pigi_sapien.motion.timing import TimedPath, parameterise


@dataclass
class TimedSegment:
    kind: str
    start: float  # seconds from the plan's start
    times: np.ndarray  # relative to `start`
    positions: np.ndarray  # (n, dof), mplib joint order
    held: str | None
    door: tuple[str, str, float, float] | None
    door_angles: np.ndarray | None = None  # the pulled door's angle at each sample (pull segments)
    timed: TimedPath | None = None  # the exact pieces, for checks at any resolution


def time_plan(plan: BoundPlan) -> list[TimedSegment]:
    out: list[TimedSegment] = []
    clock = 0.0
    previous_end: np.ndarray | None = None
    for segment in plan.segments:
        if previous_end is not None and np.max(np.abs(previous_end - segment.path[0])) > 1e-6:
            # Every motion executed must have been checked: a gap between segments is a binding bug.
            raise RuntimeError(f"{segment.kind} segment does not start where the previous one ended")
        timed = parameterise(segment.path)
        angles = None
        if segment.door_angles is not None:
            angles = np.interp(timed.waypoint, np.arange(len(segment.door_angles)), segment.door_angles)
        out.append(
            TimedSegment(segment.kind, clock, timed.times, timed.positions, segment.held, segment.door, angles, timed)
        )
        clock += timed.duration
        previous_end = segment.path[-1]
    return out


def to_json(segments: list[TimedSegment], joint_names: list[str]) -> dict[str, object]:
    return {
        "joint_names": joint_names,
        "duration": segments[-1].start + float(segments[-1].times[-1]) if segments else 0.0,
        "segments": [
            {
                "kind": s.kind,
                "start": s.start,
                "held": s.held,
                "door": list(s.door) if s.door else None,
                "times": [round(float(t), 4) for t in s.times],
                "positions": [[round(float(v), 5) for v in q] for q in s.positions],
                **({"door_angles": [round(float(a), 5) for a in s.door_angles]} if s.door_angles is not None else {}),
            }
            for s in segments
        ],
    }
