"""The dataset folder: one writer at a time, whole problems only, nothing left by a run that labelled none."""

from pathlib import Path

import pytest

from pigi_sapien.data.record import ProblemRecord, SkeletonLabel
from pigi_sapien.data.store import create_or_resume, open_dataset, read_text
from pigi_sapien.domain.terms import Action, Skeleton
from pigi_sapien.storage import OutputError

IDENTITY = {"format": 1, "task": {"task": "t"}, "first_seed": 0, "settings": {"skeletons": 2}}


def _record(seed: int) -> ProblemRecord:
    skeleton = Skeleton((Action("move", (), ("q0", "?q1")), Action("pick", ("tomato1", "table1"), ("p1", "?q1"))))
    label = SkeletonLabel(skeleton, 1, "bound", "", "", 3, 1)
    plan = {"skeleton": skeleton.to_json(), "actions": [], "values": {}}
    return ProblemRecord("t", seed, '{"spec": 1}', '{"problem": 1}', [label], plan, {"seconds": {"scene": 1.0}})


def test_a_problem_round_trips_through_its_folder(tmp_path: Path) -> None:
    with create_or_resume(str(tmp_path / "ds"), IDENTITY) as folder:
        sums = folder.write(_record(3))
    assert sorted(sums) == [
        f"problems/000003/{n}"
        for n in sorted(["plan.json.gz", "problem.json.gz", "run.json", "skeletons.json.gz", "spec.json.gz"])
    ]
    again = open_dataset(tmp_path / "ds").read(3)
    assert again.files() == _record(3).files()
    assert read_text(tmp_path / "ds" / "problems" / "000003" / "spec.json.gz") == '{"spec": 1}\n'


def test_one_writer_at_a_time(tmp_path: Path) -> None:
    with create_or_resume(str(tmp_path / "ds"), IDENTITY) as folder:
        folder.write(_record(0))
        with (
            pytest.raises(OutputError, match="another pigi generate is writing"),
            create_or_resume(str(tmp_path / "ds"), IDENTITY),
        ):
            pass


def test_a_resumed_run_removes_a_killed_runs_half_written_problem(tmp_path: Path) -> None:
    with create_or_resume(str(tmp_path / "ds"), IDENTITY) as folder:
        folder.write(_record(0))
    half = tmp_path / "ds" / "problems" / ".000001.tmp-4242"
    half.mkdir()
    (half / "spec.json.gz").write_bytes(b"\x1f\x8b")
    with create_or_resume(str(tmp_path / "ds"), IDENTITY) as folder:
        assert folder.seeds() == [0] and not half.exists()


def test_other_settings_are_refused_naming_the_field(tmp_path: Path) -> None:
    with create_or_resume(str(tmp_path / "ds"), IDENTITY) as folder:
        folder.write(_record(0))
    other = {**IDENTITY, "settings": {"skeletons": 3}}
    with (
        pytest.raises(OutputError, match=r"'settings\.skeletons' differs"),
        create_or_resume(str(tmp_path / "ds"), other),
    ):
        pass


def test_a_new_dataset_that_got_no_problem_leaves_nothing(tmp_path: Path) -> None:
    (tmp_path / "mine").mkdir()  # an empty folder of the user's: kept, emptied of what pigi put there
    for out in (tmp_path / "a" / "b" / "ds", tmp_path / "mine"):
        with pytest.raises(KeyboardInterrupt), create_or_resume(str(out), IDENTITY):
            raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]
    assert list((tmp_path / "mine").iterdir()) == []
