"""A sampled problem ready to refine: the one scaffold that `pigi generate`, `pigi plan` and the benchmark
scripts share (scene, symbolic problem, refinement context, the planner's budget), instead of copies.

    session = ProblemSession.open(config, seed)
    result = session.plan(BaselineScorer())              # BATCH-SORTED-TAMP with the planner defaults
    outcome = sample_plan(session.ctx, session.problem, skeleton, planner_budget())
"""

from dataclasses import dataclass

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.data.images import SpecScene
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.domain.problem import Problem
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.refine import BoundPlan, Budget, refiner
from pigi_sapien.planning.registry import PlannerDefaults
from pigi_sapien.planning.scorers import SceneScorer, SceneView, Scorer, ThresholdRule
from pigi_sapien.planning.tamp import TampResult, batch_sorted_tamp
from pigi_sapien.world.builder import build_scene
from pigi_sapien.world.realise import Realised, realise
from pigi_sapien.world.spec import SceneSpec

DEFAULTS = PlannerDefaults()


def planner_budget(defaults: PlannerDefaults = DEFAULTS, backjump: bool = True, prechecks: bool = True) -> Budget:
    """The per-skeleton refinement budget of the planner's defaults."""
    return Budget(
        seconds=defaults.skeleton_seconds, samples=defaults.skeleton_samples, backjump=backjump, prechecks=prechecks
    )


@dataclass
class ProblemSession:
    config: TaskConfig
    seed: int
    realised: Realised
    problem: Problem
    ctx: Context

    @staticmethod
    def open(config: TaskConfig, seed: int) -> "ProblemSession":
        """Sample the scene of problem `seed` (resampled until it settles), extract its problem."""
        realised = realise(config, seed)
        problem = problem_from_spec(realised.spec)
        return ProblemSession(config, seed, realised, problem, Context.create(realised.built, seed))

    @staticmethod
    def rebuild(config: TaskConfig, seed: int, spec: SceneSpec) -> "ProblemSession":
        """Problem `seed` in the scene a dataset recorded for it (`spec.json`: poses as physics settled them),
        built as it is instead of sampled and settled again. Settling is PhysX stepping, whose last bits
        differ between CPUs, so another machine can settle the same seed into other poses (or reject an
        attempt this one kept): a recorded problem is revisited through its spec."""
        built = build_scene(spec)
        return ProblemSession(config, seed, Realised(spec, built), problem_from_spec(spec), Context.create(built, seed))

    @property
    def spec(self) -> SceneSpec:
        return self.realised.spec

    @property
    def scene_view(self) -> SpecScene:
        return SpecScene(self.spec.to_json())

    def plan(
        self,
        scorer: Scorer,
        budget: Budget | None = None,
        k: int = DEFAULTS.k,
        timeout: float = DEFAULTS.timeout,
        rule: ThresholdRule = DEFAULTS.rule,
        share_prefixes: bool = True,
        scene: SceneView | None = None,
    ) -> TampResult[BoundPlan]:
        """BATCH-SORTED-TAMP on this problem with SAMPLE-PLAN as its refine step. A scorer that looks at the
        scene (PIGI) is bound to its crops first: `scene`, or this one's as the caches hold them."""
        if isinstance(scorer, SceneScorer):
            scorer = scorer.with_scene(scene if scene is not None else self.scene_view)
        refine = refiner(self.ctx, self.problem, budget or planner_budget(), share_prefixes)
        return batch_sorted_tamp(self.problem, scorer, refine, k=k, timeout=timeout, rule=rule)
