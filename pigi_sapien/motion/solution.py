"""A bound plan's motions as one time-stamped trajectory: each segment timed along its checked path
(`timing.parameterise`), corners blended where the blend is checked, segments meeting at rest."""

from dataclasses import dataclass

import numpy as np

from pigi_sapien.motion.blending import BlendCheck
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.paths import SWEEP_STEP, sweep_weights
from pigi_sapien.motion.refine import BoundPlan
from pigi_sapien.motion.results import Segment
from pigi_sapien.motion.timing import TimedPath, parameterise
from pigi_sapien.robot.model import FETCH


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


def time_plan(plan: BoundPlan, ctx: Context | None = None) -> list[TimedSegment]:
    """Time every segment exactly along its checked path. With the refinement context, corners are blended
    where the blend passes the collision check in the scene as that segment was planned (each segment's
    snapshot is restored for it; a pull's door follows the arc); the context ends as it was."""
    out: list[TimedSegment] = []
    clock = 0.0
    previous_end: np.ndarray | None = None
    final = ctx.snapshot() if ctx is not None else None
    try:
        for segment in plan.segments:
            if previous_end is not None and np.max(np.abs(previous_end - segment.path[0])) > 1e-6:
                # Every motion executed must have been checked: a gap between segments is a binding bug.
                raise RuntimeError(f"{segment.kind} segment does not start where the previous one ended")
            check = _blend_check(ctx, segment) if ctx is not None and segment.state is not None else None
            timed = parameterise(segment.path, check=check)
            angles = None
            if segment.door_angles is not None:
                angles = np.interp(timed.waypoint, np.arange(len(segment.door_angles)), segment.door_angles)
            out.append(
                TimedSegment(
                    segment.kind, clock, timed.times, timed.positions, segment.held, segment.door, angles, timed
                )
            )
            clock += timed.duration
            previous_end = segment.path[-1]
    finally:
        if ctx is not None and final is not None:
            ctx.restore(final)
    return out


def _blend_check(ctx: Context, segment: Segment) -> BlendCheck:
    """Collision checks for a segment's corner blends, in the scene as the segment was planned."""
    assert segment.state is not None
    ctx.restore(segment.state)
    world = ctx.world
    door = segment.door
    door_index = None
    if door is not None and segment.door_angles is not None:
        art = ctx.built.articulations[door[0]]
        door_index = [j.name for j in art.active_joints].index(door[1])

    def is_free(q: np.ndarray, w: float) -> bool:
        if door_index is not None and segment.door_angles is not None:
            assert door is not None
            art = ctx.built.articulations[door[0]]
            qd = art.get_qpos()
            angle = float(np.interp(w, np.arange(len(segment.door_angles)), segment.door_angles))
            qd[door_index] = angle
            ctx.set_articulation(door[0], qd)
            world.sync_object(door[0])
            if segment.keep is not None and not segment.keep(q, angle):
                return False  # the blend would take the hand off the handle it pulls
        hits = world.collisions(q, ignore_held=segment.ignore_held)
        return not [c for c in hits if not (c.obstacle == segment.tolerate and c.robot_link in FETCH.holding_links)]

    limits = world.planner.joint_limits
    lower, upper = np.clip(limits[:, 0], -np.pi, np.pi), np.clip(limits[:, 1], -np.pi, np.pi)
    return BlendCheck(is_free, np.array(sweep_weights(world)), SWEEP_STEP, lower, upper)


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
