"""Comparing two labellings: every changed label counted once, each way, and only where scenes and skeletons
are the same; `pigi dataset diff` on folders written as a relabelling writes them."""

import json
from pathlib import Path

import pytest

from pigi_sapien.cli.main import main
from pigi_sapien.data.compare import label_diff, open_pair, relabelled
from pigi_sapien.data.record import ProblemRecord, SkeletonLabel
from pigi_sapien.data.store import create_or_resume, open_dataset
from pigi_sapien.domain.terms import Action, Skeleton
from pigi_sapien.errors import PigiError
from pigi_sapien.paths import REPO_DIR

IDENTITY = {"format": 1, "task": {"task": "t"}, "first_seed": 0, "settings": {"skeletons": 3}}


def _skeleton(food: str) -> Skeleton:
    return Skeleton((Action("move", (), ("q0", "?q1")), Action("pick", (food, "table1"), ("p1", "?q1"))))


def _record(seed: int, labels: list[int], spec: str = '{"spec": 1}', foods: str = "") -> ProblemRecord:
    foods = foods or "abc"[: len(labels)]
    rows = [
        SkeletonLabel(_skeleton(f), label, "bound" if label else "refuted", "" if label else "blockers",
                      "" if label else f"pick({f}, table1): collision with fridge1", 3, 1)
        for f, label in zip(foods, labels, strict=True)
    ]  # fmt: skip
    return ProblemRecord("t", seed, spec, '{"problem": 1}', rows, None, {})


def test_changes_are_counted_each_way_where_the_scene_and_skeletons_are_the_same() -> None:
    old = [_record(0, [1, 0, 0]), _record(1, [0, 1, 1]), _record(2, [1, 1, 1]), _record(3, [0, 0, 0]), _record(4, [1])]
    new = [
        _record(0, [0, 1, 0]),  # the first feasible moves from a to b
        _record(1, [0, 1, 0]),  # c lost; the first feasible stays b
        _record(2, [1, 1, 1], spec='{"spec": 2}'),  # another scene: not compared
        _record(3, [0, 0, 0], foods="abd"),  # other skeletons: not compared skeleton by skeleton
        _record(5, [1]),
    ]
    diff = label_diff(old, new)
    assert (diff.problems, diff.other_scene, diff.other_skeletons, diff.only_old, diff.only_new) == (3, 1, 1, 1, 1)
    assert diff.skeletons == 6 and (diff.gained, diff.lost) == (1, 2)
    assert [(c.seed, c.index, c.old, c.new) for c in diff.changes] == [(0, 1, 1, 0), (0, 2, 0, 1), (1, 3, 1, 0)]
    assert diff.first_feasible_changed == (0,)
    # A lost label is explained by its new failure, a gained one by its old failure.
    assert sorted(r for r, _ in diff.reasons()) == [f"pick({f}, table1): collision with fridge1" for f in "abc"]
    assert "3 of 6 skeleton labels changed (50.00%): 1 from 0 to 1, 2 from 1 to 0" in diff.summary()
    assert "1 in another scene" in diff.summary() and "1 with other skeletons" in diff.summary()


def test_identical_labellings_differ_nowhere() -> None:
    records = [_record(0, [1, 0, 1]), _record(1, [0, 0, 0])]
    diff = label_diff(records, list(records))
    assert diff.changes == () and diff.first_feasible_changed == () and diff.skeletons == 6


def _folder(root: Path, records: list[ProblemRecord], task: str = "t") -> Path:
    with create_or_resume(str(root), IDENTITY | {"task": {"task": task}}) as folder:
        for record in records:
            folder.write(record)
    return root


def test_dataset_diff_prints_the_changes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    old = _folder(tmp_path / "old", [_record(0, [1, 0, 0]), _record(1, [0, 1, 1])])
    new = _folder(tmp_path / "new", [_record(0, [1, 1, 0]), _record(1, [0, 1, 1])])
    assert main(["dataset", "diff", str(old), str(new), "--list"]) == 0
    out = capsys.readouterr().out
    assert "0 #2 0 -> 1: " in out and "1 of 6 skeleton labels changed" in out
    assert main(["dataset", "diff", str(old), str(new), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["zero_to_one"] == 1


def test_dataset_diff_refuses_two_tasks(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    old = _folder(tmp_path / "old", [_record(0, [1])])
    other = _folder(tmp_path / "other", [_record(0, [1])], task="u")
    assert main(["dataset", "diff", str(old), str(other)]) == 2
    assert "label different tasks" in capsys.readouterr().err


def test_open_pair_refuses_two_tasks_and_opens_one_task(tmp_path: Path) -> None:
    old = _folder(tmp_path / "old", [_record(0, [1])])
    other = _folder(tmp_path / "other", [_record(0, [1])], task="u")
    with pytest.raises(PigiError, match="label different tasks"):
        open_pair(old, other)
    assert [f.root for f in open_pair(old, old)] == [old, old]


def test_a_committed_problem_relabelled_in_its_scene_keeps_its_labels() -> None:
    committed = open_dataset(REPO_DIR / "datasets" / "two_fridge_pick" / "train")
    record = committed.read(0)
    with relabelled(committed.identity, [0], scenes={0: record.spec_json}) as folder:
        again, where = folder.read(0), folder.root
        assert label_diff([record], [again]).changes == ()
        assert again.spec_json == record.spec_json
    assert not where.exists()  # the temporary dataset goes with the block
