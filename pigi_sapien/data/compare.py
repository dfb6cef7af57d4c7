"""Two labellings of the same problems side by side: which skeleton labels a relabelling changed, and how.

A relabelling in the recorded scenes (`pigi generate --scenes OLD --out NEW`) keeps every scene and every
skeleton, so what differs is the labels the code gives; `pigi dataset diff OLD NEW` prints it.
`scripts/check_labels.py` and `scripts/attribute_labels.py` label some problems once more (`relabelled`) and use
the same comparison.
"""

import tempfile
from collections import Counter
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.data.generate import generate, identity
from pigi_sapien.data.record import ProblemRecord
from pigi_sapien.data.settings import LabelSettings
from pigi_sapien.data.store import DatasetFolder, create_or_resume, open_dataset
from pigi_sapien.errors import PigiError


@dataclass(frozen=True)
class LabelChange:
    seed: int
    index: int  # the skeleton's place in the problem's list, from 1 (as `pigi dataset show` numbers it)
    compact: str
    old: int
    new: int
    old_reason: str
    new_reason: str

    def line(self) -> str:
        return (
            f"{self.seed} #{self.index} {self.old} -> {self.new}: {self.compact} "
            f"(was: {self.old_reason or 'bound'}; now: {self.new_reason or 'bound'})"
        )


@dataclass(frozen=True)
class LabelDiff:
    problems: int = 0  # compared: in both, in the same scene
    other_scene: int = 0  # in both, in another scene (not compared)
    only_old: int = 0  # problems one of the two lacks
    only_new: int = 0
    skeletons: int = 0  # compared skeleton labels
    other_skeletons: int = 0  # problems compared whose skeleton lists differ (not compared skeleton by skeleton)
    changes: tuple[LabelChange, ...] = field(default_factory=tuple)
    first_feasible_changed: tuple[int, ...] = ()  # seeds whose first feasible skeleton (the Oracle's) differs

    @property
    def gained(self) -> int:
        return sum(c.new > c.old for c in self.changes)

    @property
    def lost(self) -> int:
        return sum(c.new < c.old for c in self.changes)

    def summary(self) -> str:
        share = 100 * len(self.changes) / self.skeletons if self.skeletons else 0.0
        text = (
            f"{len(self.changes)} of {self.skeletons} skeleton labels changed ({share:.2f}%): {self.gained} from 0 "
            f"to 1, {self.lost} from 1 to 0, in {len({c.seed for c in self.changes})} of {self.problems} problems; "
            f"the first feasible skeleton changed in {len(self.first_feasible_changed)}"
        )
        left = [
            f"{n} {what}"
            for n, what in (
                (self.other_scene, "in another scene"),
                (self.only_old, "only in the first"),
                (self.only_new, "only in the second"),
                (self.other_skeletons, "with other skeletons"),
            )
            if n
        ]
        return text + (f"; problems not compared: {', '.join(left)}" if left else "")

    def reasons(self) -> list[tuple[str, int]]:
        """The failures behind the changes (the new one where a 1 became 0, the old where a 0 became 1), by
        count, the action's arguments kept: they say which objects the change concerns."""
        return Counter(c.new_reason if c.new < c.old else c.old_reason for c in self.changes).most_common()

    def to_json(self) -> dict[str, Any]:
        return {
            "problems": self.problems,
            "problems_in_another_scene": self.other_scene,
            "problems_only_in_old": self.only_old,
            "problems_only_in_new": self.only_new,
            "problems_with_other_skeletons": self.other_skeletons,
            "skeletons": self.skeletons,
            "changed": len(self.changes),
            "zero_to_one": self.gained,
            "one_to_zero": self.lost,
            "first_feasible_changed": list(self.first_feasible_changed),
            "changes": [c.__dict__ for c in self.changes],
        }


def _first_feasible(record: ProblemRecord) -> str | None:
    return next((s.skeleton.compact for s in record.labels if s.label), None)


def label_diff(old: Iterable[ProblemRecord], new: Iterable[ProblemRecord]) -> LabelDiff:
    """Compare two labellings problem by problem (by seed) and skeleton by skeleton (by place and form)."""
    mine = {r.seed: r for r in new}
    seen: set[int] = set()
    problems = other_scene = only_old = other_skeletons = skeletons = 0
    changes: list[LabelChange] = []
    first_changed: list[int] = []
    for before in old:
        after = mine.get(before.seed)
        if after is None:
            only_old += 1
            continue
        seen.add(before.seed)
        if after.spec_json != before.spec_json:
            other_scene += 1
            continue
        problems += 1
        if [s.skeleton.compact for s in after.labels] != [s.skeleton.compact for s in before.labels]:
            other_skeletons += 1
            continue
        skeletons += len(before.labels)
        for i, (b, a) in enumerate(zip(before.labels, after.labels, strict=True), 1):
            if a.label != b.label:
                changes.append(LabelChange(before.seed, i, b.skeleton.compact, b.label, a.label, b.reason, a.reason))
        if _first_feasible(before) != _first_feasible(after):
            first_changed.append(before.seed)
    return LabelDiff(
        problems=problems,
        other_scene=other_scene,
        only_old=only_old,
        only_new=len(set(mine) - seen),
        skeletons=skeletons,
        other_skeletons=other_skeletons,
        changes=tuple(changes),
        first_feasible_changed=tuple(first_changed),
    )


def open_pair(old: str | Path, new: str | Path) -> tuple[DatasetFolder, DatasetFolder]:
    """Two labellings to compare, both checked before either is read: they must label the same task."""
    first, second = open_dataset(old), open_dataset(new)
    if first.identity["task"] != second.identity["task"]:
        raise PigiError(f"{old} and {new} label different tasks: nothing to compare")
    return first, second


@contextmanager
def relabelled(
    recorded: dict[str, Any],
    seeds: list[int],
    workers: int = 1,
    scenes: dict[int, str] | None = None,
    progress: bool = False,
) -> Iterator[DatasetFolder]:
    """`seeds` labelled once more with the task and settings of a dataset's identity (`recorded`, its
    `dataset.json`), in `scenes` (seed -> a recorded `spec.json`) or in scenes sampled again from the seeds,
    into a temporary dataset that is removed when the block ends."""
    config = TaskConfig.model_validate(recorded["task"])
    settings = LabelSettings(**recorded["settings"])
    order = sorted(seeds)
    with (
        tempfile.TemporaryDirectory() as tmp,
        create_or_resume(str(Path(tmp) / "relabelled"), identity(config, order[0], settings, scenes)) as folder,
    ):
        generate(folder, config, order, settings, workers, progress=progress, scenes=scenes)
        yield folder
