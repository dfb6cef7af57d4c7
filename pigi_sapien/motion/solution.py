"""A bound plan's motions as one time-stamped trajectory: toppra per segment, ruckig joins between them."""

from dataclasses import dataclass

import numpy as np

from pigi_sapien.motion.refine import BoundPlan
from pigi_sapien.motion.timing import join, parameterise


@dataclass
class TimedSegment:
    kind: str
    start: float  # seconds from the plan's start
    times: np.ndarray  # relative to `start`
    positions: np.ndarray  # (n, dof), mplib joint order
    held: str | None
    door: tuple[str, str, float, float] | None


def time_plan(plan: BoundPlan) -> list[TimedSegment]:
    out: list[TimedSegment] = []
    clock = 0.0
    previous_end: np.ndarray | None = None
    for segment in plan.segments:
        if previous_end is not None and np.max(np.abs(previous_end - segment.path[0])) > 1e-9:
            bridge = join(previous_end, segment.path[0])
            out.append(TimedSegment("join", clock, bridge.times, bridge.positions, segment.held, None))
            clock += bridge.duration
        timed = parameterise(segment.path)
        out.append(TimedSegment(segment.kind, clock, timed.times, timed.positions, segment.held, segment.door))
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
            }
            for s in segments
        ],
    }
