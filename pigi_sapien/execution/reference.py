"""The timed trajectory as the targets a controller follows: joint positions and velocities at any time.

Between two samples the reference moves in a straight line at constant speed: the planner checked its
paths as straight joint-space pieces and timed them with samples on those pieces, so the interpolation
between samples stays on what was checked (`motion.solution`).

The gripper is the exception, on purpose: the plan closes the fingers exactly until the pads touch (a
kinematic grasp), which under physics would hold nothing. From a `close` segment until the next `release`
or `open`, the fingers are driven `squeeze` metres past the planned closing value, so the drive presses the
pads into what they hold, and what they hold stops them.
"""

from dataclasses import dataclass

import numpy as np

from pigi_sapien.execution.plan_folder import PlanFolder, TimedSegment
from pigi_sapien.robot.model import FETCH

GRIP_STARTS = ("close",)
GRIP_ENDS = ("release", "open")


@dataclass(frozen=True)
class Target:
    segment: int  # index of the segment the time falls in
    position: np.ndarray  # in the plan's joint order
    velocity: np.ndarray
    fingers: float  # the finger joint the gripper is driven to


class Reference:
    def __init__(self, folder: PlanFolder, squeeze: float, grip: bool = True) -> None:
        self.segments = folder.segments
        self.joint_names = folder.joint_names
        self.squeeze = squeeze
        self.grip = grip  # False: the fingers stay open wherever the plan closes them
        self.finger = folder.joint_names.index(FETCH.group("gripper")[0])
        self.gripping: list[bool] = []  # whether the hand holds something through each segment
        self.opened: list[float] = []  # the fingers' value before the last close (the hand left open)
        holding, opened = False, 0.0
        for segment in self.segments:
            if segment.kind in GRIP_STARTS:
                holding, opened = True, float(segment.positions[0, self.finger])
            elif segment.kind in GRIP_ENDS:
                holding = False
            self.gripping.append(holding and segment.kind not in GRIP_STARTS)
            self.opened.append(opened)
        self.starts = np.array([s.start for s in self.segments])

    @property
    def duration(self) -> float:
        return self.segments[-1].end

    def at(self, t: float) -> Target:
        """The target at time t (seconds from the plan's start); past the end, the last configuration."""
        index = int(np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.segments) - 1))
        segment = self.segments[index]
        local = t - segment.start
        times = segment.times
        if local >= times[-1] or len(times) == 1:
            position, velocity = segment.positions[-1], np.zeros(segment.positions.shape[1])
        else:
            k = int(np.clip(np.searchsorted(times, local, side="right") - 1, 0, len(times) - 2))
            span = times[k + 1] - times[k]
            w = (local - times[k]) / span if span > 0 else 1.0
            position = segment.positions[k] + w * (segment.positions[k + 1] - segment.positions[k])
            velocity = (segment.positions[k + 1] - segment.positions[k]) / span if span > 0 else np.zeros_like(position)
        return Target(index, position, velocity, self._fingers(segment, local, float(position[self.finger])))

    def _fingers(self, segment: TimedSegment, local: float, planned: float) -> float:
        if not self.grip and (self.gripping[segment.index] or segment.kind in GRIP_STARTS):
            return max(planned, self.opened[segment.index])
        if self.gripping[segment.index]:
            return planned - self.squeeze
        if segment.kind in GRIP_STARTS:  # closing: from the planned opening to past the planned closing
            progress = min(1.0, local / segment.times[-1]) if segment.times[-1] > 0 else 1.0
            return planned - self.squeeze * progress
        return planned

    def sideways_speed(self) -> float:
        """The fastest the plan moves the base sideways (m/s, across its heading): Fetch's wheels cannot."""
        x, y, yaw = (self.joint_names.index(j) for j in FETCH.group("base"))
        fastest = 0.0
        for segment in self.segments:
            if len(segment.times) < 2:
                continue
            dt = np.diff(segment.times)
            ok = dt > 0
            dq = np.diff(segment.positions, axis=0)[ok] / dt[ok, None]
            heading = segment.positions[:-1, yaw][ok]
            lateral = -dq[:, x] * np.sin(heading) + dq[:, y] * np.cos(heading)
            fastest = max(fastest, float(np.abs(lateral).max(initial=0.0)))
        return fastest
