"""The job runner: each worker is made once per process and does many items; results come back whole,
in item order when asked, and nothing starts for no items."""

import os
import signal
from pathlib import Path

import pytest

from pigi_sapien.jobs import WorkerDied, cpu_count, run_jobs


class MadeOnce:
    """Records the process it was made in and how many items it has done."""

    def __init__(self, offset: int) -> None:
        self.offset = offset
        self.pid = os.getpid()
        self.done = 0

    def run(self, item: int) -> tuple[int, int, int]:
        self.done += 1
        return item + self.offset, self.pid, self.done


def test_workers_are_long_lived_and_results_come_back_in_order() -> None:
    results = list(run_jobs(MadeOnce, (100,), list(range(12)), workers=2, ordered=True))
    assert [r[0] for r in results] == [100 + i for i in range(12)]
    pids = {r[1] for r in results}
    assert len(pids) <= 2 and os.getpid() not in pids
    # every item a worker did counted up in the same object: one per process, not one per item
    for pid in pids:
        counts = [r[2] for r in results if r[1] == pid]
        assert sorted(counts) == list(range(1, len(counts) + 1))


def test_unordered_results_are_all_there_and_no_items_start_nothing() -> None:
    assert sorted(r[0] for r in run_jobs(MadeOnce, (0,), [3, 1, 2], workers=2)) == [1, 2, 3]
    assert list(run_jobs(MadeOnce, (0,), [], workers=2)) == []
    assert cpu_count() >= 1


class DiesOnce:
    """Killed by SIGKILL (as the kernel kills for memory) on item 3, the first time only: a marker file
    says it has died before."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def run(self, item: int) -> int:
        if item == 3 and not os.path.exists(self.marker):
            open(self.marker, "w").close()
            os.kill(os.getpid(), signal.SIGKILL)
        return item * 10


class AlwaysDies:
    def __init__(self) -> None:
        pass

    def run(self, item: int) -> int:
        if item == 1:
            os.kill(os.getpid(), signal.SIGKILL)
        return item


def test_a_worker_killed_mid_item_is_replaced_and_its_item_done_again(tmp_path: Path) -> None:
    """multiprocessing's pool would wait forever for the item a dead worker took with it."""
    marker = str(tmp_path / "died")
    results = list(run_jobs(DiesOnce, (marker,), list(range(8)), workers=2, ordered=True))
    assert results == [i * 10 for i in range(8)] and os.path.exists(marker)
    unordered = sorted(run_jobs(DiesOnce, (str(tmp_path / "again"),), list(range(8)), workers=2))
    assert unordered == [i * 10 for i in range(8)]


def test_a_worker_that_keeps_dying_stops_the_run_with_one_line() -> None:
    done = []
    with pytest.raises(WorkerDied, match=r"died 3 times \(killed by SIGKILL.*the same command resumes"):
        for result in run_jobs(AlwaysDies, (), [0, 1, 2], workers=1, ordered=True):
            done.append(result)
    assert done == [0]  # what finished before came back
