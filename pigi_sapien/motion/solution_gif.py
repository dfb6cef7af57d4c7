"""A solution as an animated GIF: the timed trajectory replayed on a fresh copy of its scene (poses set,
the grasped food carried by its grasp), for `pigi plan` and the evaluation report."""

import io
from typing import Any, cast

import imageio.v2 as imageio
import numpy as np
import sapien

from pigi_sapien.motion.context import Context
from pigi_sapien.motion.refine import BoundPlan
from pigi_sapien.motion.solution import TimedSegment, to_json
from pigi_sapien.world.builder import build_scene
from pigi_sapien.world.replay import replay_frames
from pigi_sapien.world.spec import SceneSpec


def solution_gif(
    spec_json: str, plan: BoundPlan, timed: list[TimedSegment], ctx: Context, fps: float = 8.0, shrink: int = 1
) -> bytes:
    """GIF bytes at `fps` frames per simulated second, every `shrink`-th pixel (a small one for a report)."""
    fresh = build_scene(SceneSpec.from_json(spec_json))
    grasps = []
    for action in plan.actions:
        if action.name == "pick":
            g = plan.values[action.values[2]]
            grasps.append((action.objects[0], sapien.Pose(g[:3], g[3:7])))
    segments = cast(list[dict[str, object]], to_json(timed, ctx.world.joint_names)["segments"])
    frames: list[Any] = list(
        replay_frames(
            fresh, segments, ctx.world.joint_names, grasps, lambda q: ctx.world.end_effector_pose(np.asarray(q)), fps
        )
    )
    frames = [f[::shrink, ::shrink] for f in frames]
    buffer = io.BytesIO()
    imageio.mimsave(buffer, frames, format="GIF", duration=1 / fps, loop=0)
    return buffer.getvalue()
