"""`pigi plan`: sample (or load) a kitchen problem, plan with BATCH-SORTED-TAMP, write the solution."""

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import imageio.v2 as imageio
import numpy as np
import sapien

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.errors import PigiError
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.refine import BoundPlan, Budget, sample_plan
from pigi_sapien.motion.solution import TimedSegment, time_plan, to_json
from pigi_sapien.output_dir import atomic_output_dir
from pigi_sapien.planning.scorers import BaselineScorer, OracleScorer, Scorer, ThresholdRule
from pigi_sapien.planning.tamp import TampResult, batch_sorted_tamp
from pigi_sapien.world.builder import build_scene
from pigi_sapien.world.realise import realise
from pigi_sapien.world.replay import replay_frames
from pigi_sapien.world.spec import SceneSpec

log = logging.getLogger(__name__)
PLANNERS = ("baseline", "oracle")


@dataclass
class PlanOptions:
    planner: str = "baseline"
    k: int = 100
    timeout: float = 300.0
    rule: ThresholdRule = "paper"
    skeleton_seconds: float = 40.0
    skeleton_samples: int = 150
    oracle: Path | None = None  # a plan.json whose solution skeleton the Oracle knows is feasible
    gif: bool = True


def make_scorer(options: PlanOptions) -> Scorer:
    if options.planner == "baseline":
        return BaselineScorer()
    if options.planner == "oracle":
        if options.oracle is None or not options.oracle.is_file():
            raise PigiError("--planner oracle needs --oracle PLAN.json (a solved plan of this problem)")
        data = json.loads(options.oracle.read_text())
        feasible = tuple(tuple(a) for a in data["skeleton"]["tuples"])
        return OracleScorer(frozenset({feasible}))
    raise PigiError(f"unknown planner {options.planner!r}; choose from {', '.join(PLANNERS)}")


def plan_problem(config: TaskConfig, seed: int, options: PlanOptions, out: Path) -> TampResult[BoundPlan]:
    scorer = make_scorer(options)
    realised = realise(config, seed)
    problem = problem_from_spec(realised.spec)
    ctx = Context.create(realised.built, seed)
    budget = Budget(options.skeleton_seconds, options.skeleton_samples)

    def refine(skeleton):  # type: ignore[no-untyped-def]
        bound = sample_plan(ctx, problem, skeleton, budget)
        return (bound, "") if isinstance(bound, BoundPlan) else (None, str(bound))

    result = batch_sorted_tamp(problem, scorer, refine, k=options.k, timeout=options.timeout, rule=options.rule)
    _write(out, realised.spec.to_json(), problem.to_json(), result, ctx, options)
    return result


def _write(
    out: Path, spec_json: str, problem_json: str, result: TampResult[BoundPlan], ctx: Context, options: PlanOptions
) -> None:
    with atomic_output_dir(out) as tmp:
        (tmp / "spec.json").write_text(spec_json + "\n")
        (tmp / "problem.json").write_text(problem_json + "\n")
        summary = {
            "status": result.status,
            "seconds": {
                "search": result.search_seconds,
                "scoring": result.scoring_seconds,
                "refinement": result.refine_seconds,
                "total": result.total_seconds,
            },
            "skeletons_found": result.skeletons_found,
            "batches": result.batches,
            "false_positives": result.false_positives,
            "attempts": [
                {
                    "skeleton": a.skeleton.compact,
                    "length": len(a.skeleton),
                    "score": a.score,
                    "feasible": a.feasible,
                    "seconds": a.seconds,
                    "failure": a.reason,
                }
                for a in result.attempts
            ],
        }
        if result.plan is not None:
            plan = result.plan
            timed = time_plan(plan)
            summary["skeleton"] = {**plan.skeleton.to_json(), "tuples": [list(t) for t in plan.skeleton.tuples]}
            summary["actions"] = [str(a) for a in plan.actions]
            summary["values"] = plan.values
            (tmp / "trajectory.json").write_text(json.dumps(to_json(timed, ctx.world.joint_names)) + "\n")
            if options.gif:
                _gif(tmp / "solution.gif", spec_json, plan, timed, ctx)
        (tmp / "plan.json").write_text(json.dumps(summary, indent=1) + "\n")


def _gif(path: Path, spec_json: str, plan: BoundPlan, timed: list[TimedSegment], ctx: Context) -> None:
    fresh = build_scene(SceneSpec.from_json(spec_json))
    grasps = {}
    for action in plan.actions:
        if action.name == "pick":
            g = plan.values[action.values[2]]
            grasps[action.objects[0]] = sapien.Pose(g[:3], g[3:7])
    segments = cast(list[dict[str, object]], to_json(timed, ctx.world.joint_names)["segments"])
    frames: list[Any] = list(
        replay_frames(
            fresh, segments, ctx.world.joint_names, grasps, lambda q: ctx.world.end_effector_pose(np.asarray(q))
        )
    )
    imageio.mimsave(path, frames, duration=1 / 8, loop=0)
