"""How a dataset's labels are made: one frozen settings object that `pigi generate`, the benchmarks and
the tests share, and that a dataset records so that a resumed run cannot mix labels of two settings."""

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, Literal

from pigi_sapien.planning.registry import PlannerDefaults

if TYPE_CHECKING:  # the CLI reads these defaults before SAPIEN is imported
    from pigi_sapien.motion.refine import Budget

LabelMode = Literal["refine", "solutions"]
LABEL_MODES: tuple[LabelMode, ...] = ("refine", "solutions")
_PLANNER = PlannerDefaults()

# How certain a label is, from how its refinement ended (`RefineFailure.ended`; a test checks it names
# every one of `refine.ENDINGS`).
CERTAINTY = {
    "": "bound",  # a plan was found: certain
    "blockers": "refuted",  # a failure no robot configuration avoids, and no earlier action changes its cause
    "conflicts": "budget",  # every retry failed and no earlier action could change what they met
    "retries": "budget",  # every retry of the first action failed
    "samples": "budget",  # the sample budget was spent
    "time cap": "uncertain",  # the wall-clock safety net stopped it: it depends on the machine
    "timeout": "uncertain",
    "not refined": "assumed",  # solutions mode: after the first solution nothing is refined
}
CERTAINTIES = ("bound", "refuted", "budget", "uncertain", "assumed")


@dataclass(frozen=True)
class LabelSettings:
    skeletons: int = 50  # K: the first K skeletons of FORBID-SEARCH per problem
    samples: int = _PLANNER.skeleton_samples  # binder samples per skeleton: what decides a label
    retries: int = 2  # alternative bindings of an action before backtracking further
    # Per-skeleton wall-clock cap: a safety net for runaways; a label it stops is "uncertain". Well above the
    # slowest skeleton of the committed datasets (122 s: one_fridge_table_in seed 168 on this idle 2-core
    # machine, which the old 120 s cap would have stopped), so that a slower node still labels by budget alone.
    seconds: float = 300.0
    max_length: int = _PLANNER.max_length
    labels: LabelMode = "refine"  # refine every skeleton, or the authors' first-solution labels
    share_prefixes: bool = True  # skeletons with a common prefix bind it once (same labels, less time)

    @property
    def budget(self) -> "Budget":
        from pigi_sapien.motion.refine import Budget

        return Budget(seconds=self.seconds, samples=self.samples, retries=self.retries)

    def identity(self) -> dict[str, Any]:
        """What the labels depend on (the wall-clock cap and prefix sharing do not change a certain label)."""
        out = asdict(self)
        del out["seconds"], out["share_prefixes"]
        return out
