"""A solved plan executed under physics: the timed trajectory followed through the environment's joint
controllers, the simulator stepping, the food moved only by contact and friction, doors by the hand.

    report = execute_plan(PlanFolder.read(path), gif=out / "execution.gif")
    report.success, report.failure          # evaluate()'s verdict; the first segment that went wrong, and why

The environment is the task's ManiSkill3 one (`envs`), reset to the plan's recorded scene, in
`agent.EXECUTION_MODE`: at every control step (1/CONTROL_FREQ s) the reference's joint positions and
velocities at the step's end are the targets (`reference.Reference`); the gripper squeezes what it closes
on. After the last segment the robot holds still for `settle` seconds and `evaluate()` says whether the goal
holds (`world.goal_state`). `monitor.Monitor` checks each segment on the way.
"""

import io
import logging
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pigi_sapien.execution.monitor import Contact, Monitor, SegmentOutcome
from pigi_sapien.execution.plan_folder import PlanFolder
from pigi_sapien.execution.reference import Reference
from pigi_sapien.robot.model import FETCH

log = logging.getLogger(__name__)

CONTROLLED = ("base", "torso", "arm", "head", "gripper")  # the execution mode's controllers, in action order


@dataclass(frozen=True)
class ExecutionSettings:
    # Metres the fingers are driven past the planned closing value (`reference`): with mani-skill's gripper
    # stiffness (1000 N/m) the pads press 20 N each into what they hold (Fetch's fingers are rated 60 N). At
    # 10 N three of the first 28 executions let the food slip on the lift (a box held at an angle, a
    # cucumber held above its middle), at 20 N none did.
    squeeze: float = 0.02
    grip: bool = True  # False: the fingers never close (a check that success needs the grasp)
    settle: float = 1.0  # seconds held still after the last segment, before evaluate()
    gif_fps: float = 5.0  # frames per simulated second in the GIF (0: no GIF)
    gif_shrink: int = 2  # every n-th pixel of the scene camera's picture


@dataclass
class ExecutionReport:
    task: str
    seed: int
    success: bool
    goal: str  # evaluate()'s reading of the goal at the end
    failure: dict[str, Any] | None  # the first segment whose check failed: index, kind, cause
    food_offset: float | None  # metres from the planned placement (or grasp, for a holding goal) at the end
    tracking: dict[str, float]  # the largest tracking error per joint group (m for the base's x, y; else rad, m)
    sideways_speed: float  # m/s: the plan's fastest base motion across the base's heading
    unexpected_contacts: list[dict[str, Any]] = field(default_factory=list)
    segments: list[dict[str, Any]] = field(default_factory=list)
    simulated_seconds: float = 0.0
    wall_seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def execute_plan(
    folder: PlanFolder, gif: Path | None = None, settings: ExecutionSettings = ExecutionSettings()
) -> ExecutionReport:
    import gymnasium as gym

    import pigi_sapien.envs  # noqa: F401  (registers the environments and the agent)
    from pigi_sapien.envs.agent import EXECUTION_MODE
    from pigi_sapien.envs.kitchen import CONTROL_FREQ, KitchenEnv
    from pigi_sapien.envs.registry import env_id

    began = time.perf_counter()
    spec = folder.spec
    env = gym.make(
        env_id(spec.task),
        obs_mode="none",
        control_mode=EXECUTION_MODE,
        render_mode="rgb_array" if gif is not None and settings.gif_fps > 0 else None,
    )
    try:
        kitchen = env.unwrapped
        assert isinstance(kitchen, KitchenEnv)
        env.reset(seed=spec.seed, options={"spec": spec})
        built = kitchen.built
        assert built is not None
        reference = Reference(folder, settings.squeeze, settings.grip)
        monitor = Monitor(built, folder)
        robot_names = [j.name for j in kitchen.agent.robot.get_active_joints()]
        # Indices into the plan's joint order, found once (the loop below runs 60 times a simulated second).
        columns = {g: [folder.joint_names.index(j) for j in FETCH.group(g)] for g in CONTROLLED}
        groups = {g: columns[g] for g in ("base", "torso", "arm")}
        robot_order = np.array([robot_names.index(n) for n in folder.joint_names])
        dt = 1.0 / CONTROL_FREQ
        steps = math.ceil((reference.duration + settings.settle) / dt)
        every = max(1, round(CONTROL_FREQ / settings.gif_fps)) if gif is not None and settings.gif_fps > 0 else 0
        frames: list[np.ndarray] = []
        outcomes: list[SegmentOutcome] = []
        tracking = {g: 0.0 for g in groups}
        segment_tracking = dict(tracking)
        current = -1
        for step in range(steps):
            target = reference.at((step + 1) * dt)
            if target.segment != current:
                if current >= 0:
                    outcomes.append(monitor.end(folder.segments[current], segment_tracking))
                current = target.segment
                monitor.begin(folder.segments[current])
                segment_tracking = {g: 0.0 for g in groups}
            env.step(_action(target.position, target.velocity, target.fingers, columns))
            q = kitchen.agent.robot.get_qpos()[0].numpy()
            here = q[robot_order]
            for group, index in groups.items():  # not the gripper: it is driven past the plan on purpose
                error = float(np.abs(_wrap(here[index] - target.position[index], group)).max())
                segment_tracking[group] = max(segment_tracking[group], error)
                tracking[group] = max(tracking[group], error)
            monitor.step(folder.segments[current])
            if every and step % every == 0:
                frames.append(np.asarray(env.render())[0][:: settings.gif_shrink, :: settings.gif_shrink])
        outcomes.append(monitor.end(folder.segments[current], segment_tracking))
        state = kitchen.goal_state()
        failed = next((o for o in outcomes if not o.ok), None)
        failure = None
        if failed is not None:
            failure = {"segment": failed.index, "kind": failed.kind, "cause": failed.note}
        elif not state.holds:
            failure = {"segment": None, "kind": "end", "cause": f"goal: {state.reason}"}
        report = ExecutionReport(
            task=spec.task,
            seed=spec.seed,
            success=state.holds,
            goal=state.reason,
            failure=failure,
            food_offset=_food_offset(monitor, folder),
            tracking={g: round(v, 4) for g, v in tracking.items() if g != "gripper"},
            sideways_speed=round(reference.sideways_speed(), 4),
            unexpected_contacts=[_contact_json(c) for c in monitor.contacts.values()],
            segments=[
                {"index": o.index, "kind": o.kind, "ok": o.ok, "note": o.note, "tracking": o.tracking} for o in outcomes
            ],
            simulated_seconds=round(steps * dt, 3),
            wall_seconds=round(time.perf_counter() - began, 2),
        )
        if gif is not None and frames:
            gif.write_bytes(_gif_bytes(frames, settings.gif_fps))
        return report
    finally:
        env.close()


def _action(position: np.ndarray, velocity: np.ndarray, fingers: float, columns: dict[str, list[int]]) -> np.ndarray:
    """The execution mode's action: positions and velocities of base, torso and arm, the head's positions,
    the gripper's one target (`agent.PlanFetch`); `columns`: each group's joints in the plan's order."""
    parts: list[np.ndarray] = []
    for group in CONTROLLED:
        index = columns[group]
        if group == "gripper":
            parts.append(np.array([fingers]))
        elif group == "head":
            parts.append(position[index])
        else:
            parts.append(np.concatenate([position[index], velocity[index]]))
    return np.concatenate(parts).astype(np.float32)


def _wrap(error: np.ndarray, group: str) -> np.ndarray:
    if group != "base":
        return error
    out = np.array(error, dtype=float)
    out[2] = (out[2] + np.pi) % (2 * np.pi) - np.pi  # yaw
    return out


def _food_offset(monitor: Monitor, folder: PlanFolder) -> float | None:
    """How far the goal's food ends from where the plan put it: its last placement, or, for a holding goal,
    its place in the hand."""
    goal = folder.spec.goal
    holds = [h for h in folder.holds if h.food == goal.object]
    if not holds:
        return None
    last = holds[-1]
    if last.placement is not None:
        return round(monitor.placement_offset(last), 4)
    in_hand = monitor.in_gripper(goal.object)
    return round(float(np.linalg.norm(np.asarray((last.grasp * in_hand).p))), 4)


def _contact_json(contact: Contact) -> dict[str, Any]:
    return {**asdict(contact), "impulse": round(contact.impulse, 4)}


def _gif_bytes(frames: list[np.ndarray], fps: float) -> bytes:
    import imageio.v2 as imageio

    buffer = io.BytesIO()
    imageio.mimsave(buffer, list[Any](frames), format="GIF", duration=1 / fps, loop=0)
    return buffer.getvalue()
