"""Labels come from real refinement and are a function of (task, seed, skeleton, settings)."""

import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path

import pytest

from pigi_sapien.config.task import TaskConfig, load_task
from pigi_sapien.data.images import problem_images
from pigi_sapien.data.label import first_skeletons, label_problem
from pigi_sapien.data.record import LABEL_FILES, ProblemRecord, SkeletonLabel
from pigi_sapien.data.settings import CERTAINTY, LabelSettings
from pigi_sapien.data.stats import label_noise
from pigi_sapien.data.store import open_dataset
from pigi_sapien.domain.extract import problem_from_spec
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.refine import ENDINGS, BoundPlan, sample_plan
from pigi_sapien.paths import REPO_DIR, TASKS_DIR
from pigi_sapien.world.realise import realise
from pigi_sapien.world.spec import SceneSpec

SMALL = LabelSettings(skeletons=6)


@pytest.fixture(scope="module")
def pick_task() -> TaskConfig:
    return load_task(TASKS_DIR / "two_fridge_pick.yaml")


@pytest.fixture(scope="module")
def record(pick_task: TaskConfig) -> ProblemRecord:
    return label_problem(pick_task, 0, SMALL)


def _label_files(record: ProblemRecord) -> dict[str, str]:
    return {k: v for k, v in record.files().items() if k in LABEL_FILES}


def test_every_way_refinement_ends_has_a_certainty() -> None:
    assert set(CERTAINTY) == {"", "not refined", *ENDINGS}


def test_a_problem_is_labelled_by_refinement_with_its_shortest_bound_plan(record: ProblemRecord) -> None:
    assert len(record.labels) == SMALL.skeletons
    assert 0 < record.feasible < len(record.labels)  # this problem has both kinds
    for s in record.labels:
        assert (s.label == 1) == (s.certainty == "bound") and s.samples <= SMALL.samples + 20
        assert s.label == 1 or (s.reason and s.ended in ENDINGS)
    assert record.plan is not None
    shortest = min(len(s.skeleton) for s in record.labels if s.label)
    assert record.plan["skeleton"]["length"] == shortest
    assert all(not name.startswith("?") for a in record.plan["actions"] for name in a["values"])


def test_the_same_seed_gives_the_same_labels_byte_for_byte(pick_task: TaskConfig, record: ProblemRecord) -> None:
    again = label_problem(pick_task, 0, SMALL)
    assert _label_files(again) == _label_files(record)
    assert again.run["seconds"] != {}  # the run part holds the machine's times, kept out of the label files


def test_shared_prefixes_change_no_byte_of_the_labels(pick_task: TaskConfig, record: ProblemRecord) -> None:
    alone = label_problem(pick_task, 0, LabelSettings(skeletons=6, share_prefixes=False))
    assert _label_files(alone) == _label_files(record)
    assert record.run["remembered_attempts"] > 0 and alone.run["remembered_attempts"] == 0


def test_a_label_the_wall_clock_cap_stops_is_marked_uncertain(pick_task: TaskConfig) -> None:
    # A cap no refinement can meet: every skeleton stops on the clock, none on its budget of samples.
    capped = label_problem(pick_task, 0, LabelSettings(skeletons=2, seconds=1e-6))
    assert [(s.label, s.certainty, s.ended) for s in capped.labels] == [(0, "uncertain", "time cap")] * 2
    assert LabelSettings(seconds=1e-6).identity() == LabelSettings().identity()  # resume accepts any cap


def _outcomes(labels: Sequence[SkeletonLabel]) -> list[tuple[object, ...]]:
    return [(s.skeleton, s.label, s.ended, s.reason, s.samples, s.bindings) for s in labels]


def test_a_recorded_scene_rebuilt_gives_the_same_labels(pick_task: TaskConfig, record: ProblemRecord) -> None:
    rebuilt = label_problem(pick_task, 0, SMALL, SceneSpec.from_json(record.spec_json))
    assert rebuilt.spec_json == record.spec_json and _outcomes(rebuilt.labels) == _outcomes(record.labels)
    # The one difference: settling lets Fetch's head sag on its drives (1e-4 and 9e-4 rad), which the spec
    # does not record, so a bound plan's head angles start from 0 in the rebuilt scene.
    assert record.plan is not None and rebuilt.plan is not None
    assert record.plan["skeleton"] == rebuilt.plan["skeleton"]


def test_committed_labels_are_those_of_their_recorded_scene_here() -> None:
    """A committed problem labelled on another machine: settling its seed again here gives other poses (PhysX's
    last bits differ between CPUs), but refining its recorded scene gives its committed labels."""
    folder = open_dataset(REPO_DIR / "datasets" / "two_fridge_pick" / "train")
    config = TaskConfig.model_validate(folder.identity["task"])
    committed = folder.read(0)
    again = label_problem(config, 0, SMALL, SceneSpec.from_json(committed.spec_json))
    assert _outcomes(again.labels) == _outcomes(committed.labels[: SMALL.skeletons])


def test_a_skeleton_refines_the_same_whatever_was_refined_before(pick_task: TaskConfig) -> None:
    def outcomes(indices: list[int]) -> list[tuple[bool, int, str]]:
        realised = realise(pick_task, 0)
        problem = problem_from_spec(realised.spec)
        ctx = Context.create(realised.built, 0)
        skeletons = first_skeletons(problem, SMALL)
        initial = ctx.snapshot()
        out = []
        for i in indices:
            result = sample_plan(ctx, problem, skeletons[i], SMALL.budget)
            out.append(
                (isinstance(result, BoundPlan), result.samples, "" if isinstance(result, BoundPlan) else str(result))
            )
            ctx.restore(initial)
        return out

    assert outcomes([0, 1, 2, 3])[3] == outcomes([3])[0]


def test_solution_labels_mark_the_first_bound_skeleton_in_baseline_order(
    pick_task: TaskConfig, record: ProblemRecord
) -> None:
    solutions = label_problem(pick_task, 0, LabelSettings(skeletons=6, labels="solutions"))
    assert solutions.feasible == 1
    order = sorted(range(len(record.labels)), key=lambda i: (len(record.labels[i].skeleton), i))
    first = next(i for i in order if record.labels[i].label)
    for i, s in enumerate(solutions.labels):
        assert s.skeleton == record.labels[i].skeleton
        assert s.label == (i == first)
        refined_before = order.index(i) < order.index(first)
        if refined_before:  # refined and failed: the same failure as in refine mode
            assert (s.ended, s.reason) == (record.labels[i].ended, record.labels[i].reason)
        elif i != first:
            assert (s.certainty, s.ended) == ("assumed", "not refined")


def test_label_noise_counts_the_first_solution_zeros_that_refinement_binds(
    pick_task: TaskConfig, record: ProblemRecord
) -> None:
    solutions = label_problem(pick_task, 0, LabelSettings(skeletons=6, labels="solutions"))
    noise = label_noise([solutions], {0: record})
    assert noise["problems"] == 1 and noise["zero_labels"] == len(record.labels) - 1
    assert noise["zero_labels_refinement_binds"] == record.feasible - 1
    assert noise["feasible_skeletons"] == record.feasible
    assert label_noise([solutions], {1: record})["problems"] == 0  # only problems both datasets hold
    elsewhere = dataclasses.replace(record, spec_json=record.spec_json.replace('"attempt": 0', '"attempt": 9'))
    other = label_noise([solutions], {0: elsewhere})  # the same seed settled into another scene: not compared
    assert other["problems"] == 0 and other["problems_in_another_scene"] == 1


def test_staplers_replace_the_food_in_the_unseen_category_split() -> None:
    config = load_task(Path(TASKS_DIR / "two_fridge_pick_stapler.yaml"))
    spec = realise(config, 3).spec
    movable = [o for o in spec.objects if o.kind == "food"]
    assert movable and all(o.model.key.startswith("Stapler/") for o in movable)


def test_a_problems_pictures_are_rendered_from_its_spec_once_and_cached(
    record: ProblemRecord, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PIGI_CACHE_DIR", str(tmp_path))
    images = problem_images(record.spec_json)
    assert images.folder.parent == tmp_path / "scenes" and images.scene.is_file()
    names = {o["name"] for o in json.loads(record.spec_json)["objects"]}
    assert set(images.crops) >= names - {"robot"} and all(p.is_file() for p in images.crops.values())
    stamp = images.scene.stat().st_mtime_ns
    assert problem_images(record.spec_json).scene.stat().st_mtime_ns == stamp  # reused, not rendered again
