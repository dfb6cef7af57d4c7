"""Live mode's worker: one test problem planned by every planner of the experiment, one after another, on
the scene the test set recorded (`ProblemSession.rebuild` from its `spec.json`, so every machine plans the
same problems), with `batch_sorted_tamp` as `pigi plan` runs it.

Each run gets a fresh session (scene, refinement caches), so no planner inherits another's work. A learned
planner sees the scene for the first time (`data.images.FreshScene`: crops rendered and encoded past the
disk caches), so its scoring time is what a new scene costs. The planners' order rotates from problem to
problem, so that a slow spell of the machine does not always fall on the same one. The models, encoders
and robot load once per worker, before the first problem.

Refinement "ours" is today's SAMPLE-PLAN (conflict-directed backjumping, shared prefixes remembered, the
binders' hand and body pre-checks before IK); "plain" turns all three off: every skeleton refined from
scratch with chronological backtracking, every sampled grasp, placement and base tried by IK.
"""

from typing import TYPE_CHECKING, Any

from pigi_sapien.config.registry import TASK_SETS
from pigi_sapien.config.task import TaskConfig, load_task
from pigi_sapien.data.store import DatasetFolder, open_dataset
from pigi_sapien.eval.rows import Row
from pigi_sapien.eval.spec import Experiment, Refinement, Variant, checkpoint_path
from pigi_sapien.motion.refine import BoundPlan
from pigi_sapien.planning.scorers import Scorer
from pigi_sapien.planning.tamp import TampResult

if TYPE_CHECKING:
    from pigi_sapien.data.session import ProblemSession

Job = tuple[str, int]
Done = tuple[str, int, list[Row], dict[str, Any]]


class LiveWorker:
    def __init__(self, experiment: dict[str, Any], threads: int = 1) -> None:
        import torch

        torch.set_num_threads(threads)
        self.experiment = Experiment.model_validate(experiment)
        self._folders: dict[str, DatasetFolder] = {}
        self._configs: dict[str, TaskConfig] = {}
        self._warm()

    def _warm(self) -> None:
        """Load what every problem needs before the first one: the models (and their encoders), the robot."""
        from pigi_sapien.learning.scorer import cached_checkpoint

        learned = False
        for set_name in self.experiment.sets:
            for variant in self.experiment.planners:
                path = checkpoint_path(variant, TASK_SETS[set_name].task)
                if path is not None:
                    cached_checkpoint(path)
                    learned = True
        if learned:  # the renderer and the image encoder start on a first scene (seconds), not inside a plan
            from pigi_sapien.data.images import FreshScene
            from pigi_sapien.learning.features import crop_features

            first = self.experiment.sets[0]
            record = self.folder(first).read(self.folder(first).seeds()[0])
            scene = FreshScene(record.spec_json)
            crop_features(scene.key, scene.crops(), 1, store=False)

    def folder(self, set_name: str) -> DatasetFolder:
        if set_name not in self._folders:
            self._folders[set_name] = open_dataset(TASK_SETS[set_name].test_set)
            self._configs[set_name] = load_task(TASK_SETS[set_name].config)
        return self._folders[set_name]

    def run(self, job: Job) -> Done:
        from pigi_sapien.world.spec import SceneSpec

        set_name, seed = job
        record = self.folder(set_name).read(seed)
        spec = SceneSpec.from_json(record.spec_json)
        first_feasible = next((label.skeleton for label in record.labels if label.label), None)
        runs = self.experiment.runs
        turn = seed % len(runs)
        rows: dict[int, Row] = {}
        attempts: dict[str, list[dict[str, Any]]] = {}
        gifs: dict[str, bytes] = {}
        for index in [*range(turn, len(runs)), *range(turn)]:
            variant, refinement = runs[index]
            solvable = first_feasible is not None
            if variant.planner == "oracle" and first_feasible is None:
                rows[index] = _no_oracle(set_name, seed, variant, refinement)
                continue
            oracle = {first_feasible.tuples} if first_feasible is not None else None
            result, session = self._plan(set_name, seed, spec, variant, refinement, oracle)
            rows[index] = live_row(set_name, seed, variant.name, refinement, result, solvable)
            if result.plan is not None and self._wants_gif(set_name, seed, variant, refinement):
                from pigi_sapien.motion.solution import time_plan
                from pigi_sapien.motion.solution_gif import solution_gif

                timed = time_plan(result.plan, session.ctx)
                name = f"{set_name}-{seed}-{variant.name}.gif"  # small: 2 frames a second, a third of the size
                gifs[name] = solution_gif(record.spec_json, result.plan, timed, session.ctx, fps=2, shrink=3)
            attempts[f"{variant.name}/{refinement}"] = [
                {"rank": a.rank, "length": len(a.skeleton), "feasible": a.feasible, "seconds": a.seconds}
                for a in result.attempts
            ]
        return set_name, seed, [rows[i] for i in range(len(runs))], {"attempts": attempts, "gifs": gifs}

    def _wants_gif(self, set_name: str, seed: int, variant: Variant, refinement: Refinement) -> bool:
        e = self.experiment
        first = refinement == e.refinement[0] and variant.name == e.gif_planner
        return first and seed in self.folder(set_name).seeds()[: e.gifs]

    def _plan(
        self,
        set_name: str,
        seed: int,
        spec: Any,
        variant: Variant,
        refinement: Refinement,
        oracle: set[tuple[tuple[str, ...], ...]] | None,
    ) -> "tuple[TampResult[BoundPlan], ProblemSession]":
        from pigi_sapien.data.images import FreshScene
        from pigi_sapien.data.session import ProblemSession, planner_budget
        from pigi_sapien.planners import create_scorer
        from pigi_sapien.planning.registry import PlannerDefaults

        task = TASK_SETS[set_name].task
        path = checkpoint_path(variant, task)
        scorer: Scorer = create_scorer(variant.planner, task, path, oracle, warn=False)
        session = ProblemSession.rebuild(self._configs[set_name], seed, spec)
        plain = refinement == "plain"
        budget = planner_budget(PlannerDefaults(), backjump=not plain, prechecks=not plain)
        e = self.experiment
        result = session.plan(
            scorer, budget, e.k, e.timeout, e.rule, share_prefixes=not plain, scene=FreshScene(spec.to_json())
        )
        return result, session


def live_row(
    set_name: str, seed: int, name: str, refinement: str, result: TampResult[BoundPlan], solvable: bool
) -> Row:
    plan = result.plan
    return Row(
        set=set_name,
        seed=seed,
        planner=name,
        refinement=refinement,
        mode="live",
        status=result.status,
        solved=plan is not None,
        seconds=result.total_seconds,
        search_seconds=result.search_seconds,
        scoring_seconds=result.scoring_seconds,
        refine_seconds=result.refine_seconds,
        samples=-1,  # not counted over a live run's attempts
        refined=len(result.attempts),
        false_positives=result.false_positives,
        false_positive_seconds=sum(a.seconds for a in result.attempts if not a.feasible),
        skipped=result.skipped,
        plan_length=len(plan.skeleton) if plan is not None else None,
        solvable=solvable,
    )


def _no_oracle(set_name: str, seed: int, variant: Variant, refinement: str) -> Row:
    """The test set records no feasible skeleton for this problem: the Oracle knows of none to refine."""
    return Row(
        set_name, seed, variant.name, refinement, "live", "no oracle", False, 0.0, 0.0, 0.0, 0.0, -1, 0, 0, 0.0, 0,
        None, False,
    )  # fmt: skip
