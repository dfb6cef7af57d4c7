"""`pigi plan`: sample (or load) a kitchen problem, plan with BATCH-SORTED-TAMP, write the solution."""

import json
import logging
from dataclasses import dataclass
from pathlib import Path

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.data.session import ProblemSession
from pigi_sapien.errors import PigiError
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.refine import BoundPlan, Budget
from pigi_sapien.motion.solution import TimedSegment, time_plan, to_json
from pigi_sapien.motion.solution_gif import solution_gif
from pigi_sapien.planners import create_scorer
from pigi_sapien.planning.registry import PLANNERS, PlannerDefaults
from pigi_sapien.planning.scorers import Scorer, ThresholdRule
from pigi_sapien.planning.tamp import TampResult

log = logging.getLogger(__name__)
_DEFAULTS = PlannerDefaults()


@dataclass
class PlanOptions:
    planner: str = "baseline"
    k: int = _DEFAULTS.k
    timeout: float = _DEFAULTS.timeout
    rule: ThresholdRule = _DEFAULTS.rule
    skeleton_seconds: float = _DEFAULTS.skeleton_seconds
    skeleton_samples: int = _DEFAULTS.skeleton_samples
    oracle: Path | None = None  # a plan.json whose solution skeleton the Oracle knows is feasible
    checkpoint: Path | None = None  # for the learned planners; default: the task's shipped model
    gif: bool = True


def make_scorer(options: PlanOptions, task: str) -> Scorer:
    """The scorer of `options.planner` (`planners.create_scorer`) for problems of `task`; a missing or bad
    --oracle or checkpoint fails here, before any scene is built."""
    if options.checkpoint is not None and options.planner in PLANNERS and not PLANNERS[options.planner].learned:
        raise PigiError(f"--checkpoint is for the learned planners, not {options.planner!r}")
    oracle = None
    if options.planner == "oracle":
        if options.oracle is None:
            raise PigiError("--planner oracle needs --oracle PLAN.json (a solved plan of this problem)")
        oracle = {read_solution_skeleton(options.oracle)}
    return create_scorer(options.planner, task, options.checkpoint, oracle)


def read_solution_skeleton(path: Path) -> tuple[tuple[str, ...], ...]:
    """The learner view (action tuples) of the skeleton that a solved `plan.json` bound."""
    where = f"--oracle {path}"
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise PigiError(f"{where}: file not found") from None
    except IsADirectoryError:
        raise PigiError(f"{where} is a folder; give the plan.json inside it") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PigiError(f"{where}: cannot read it ({exc})") from None
    except json.JSONDecodeError as exc:
        raise PigiError(f"{where}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(data, dict):
        raise PigiError(f"{where}: expected the JSON object that pigi plan writes, found a {type(data).__name__}")
    if data.get("status") != "solved" or "skeleton" not in data:
        raise PigiError(f"{where}: that run did not solve its problem (status {data.get('status')!r}); no skeleton")
    tuples = data["skeleton"].get("tuples") if isinstance(data["skeleton"], dict) else None
    if (
        not isinstance(tuples, list)
        or not tuples
        or not all(isinstance(t, list) and t and all(isinstance(x, str) for x in t) for t in tuples)
    ):
        raise PigiError(f"{where}: field 'skeleton.tuples' must be a non-empty list of string lists")
    return tuple(tuple(t) for t in tuples)


def plan_problem(
    config: TaskConfig, seed: int, options: PlanOptions, out: Path, scorer: Scorer | None = None
) -> TampResult[BoundPlan]:
    """Sample the problem, plan it, and write the results into the (staging) folder `out`. `scorer`:
    one the caller already made from `options` (made here otherwise)."""
    scorer = scorer if scorer is not None else make_scorer(options, config.task)
    session = ProblemSession.open(config, seed)
    budget = Budget(options.skeleton_seconds, options.skeleton_samples)
    result = session.plan(scorer, budget, k=options.k, timeout=options.timeout, rule=options.rule)
    _write(out, session.spec.to_json(), session.problem.to_json(), result, session.ctx, options)
    return result


def report(result: TampResult[BoundPlan], out: Path) -> None:
    """Print the time split, every refined skeleton with its failure, and the bound plan."""
    print(
        f"{result.status} in {result.total_seconds:.1f} s (search {result.search_seconds:.2f} s, "
        f"scoring {result.scoring_seconds:.2f} s, refinement {result.refine_seconds:.1f} s); "
        f"skeletons found {result.skeletons_found}, refined {len(result.attempts)}, "
        f"false positives {result.false_positives}"
        + (f", skipped {result.skipped} (found before the solution, not refined)" if result.plan is not None else "")
    )
    for attempt in result.attempts:
        mark = "ok " if attempt.feasible else "-- "
        print(
            f"  {mark}[{len(attempt.skeleton):2d}] {attempt.seconds:5.1f} s  {attempt.skeleton.compact}"
            + (f"\n        {attempt.reason}" if attempt.reason else "")
        )
    if result.plan is not None:
        print("plan:")
        for action in result.plan.actions:
            print(f"  {action}")
    print(f"wrote {out}")


def _write(
    tmp: Path, spec_json: str, problem_json: str, result: TampResult[BoundPlan], ctx: Context, options: PlanOptions
) -> None:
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
        "skipped": result.skipped,
        "attempts": [
            {
                "rank": a.rank,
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
        timed = time_plan(plan, ctx)  # corners blended where the blend is checked
        summary["skeleton"] = {**plan.skeleton.to_json(), "tuples": [list(t) for t in plan.skeleton.tuples]}
        summary["actions"] = [str(a) for a in plan.actions]
        summary["values"] = plan.values
        (tmp / "trajectory.json").write_text(json.dumps(to_json(timed, ctx.world.joint_names)) + "\n")
        if options.gif:
            _gif(tmp / "solution.gif", spec_json, plan, timed, ctx)
    (tmp / "plan.json").write_text(json.dumps(summary, indent=1) + "\n")


def _gif(path: Path, spec_json: str, plan: BoundPlan, timed: list[TimedSegment], ctx: Context) -> None:
    path.write_bytes(solution_gif(spec_json, plan, timed, ctx))
