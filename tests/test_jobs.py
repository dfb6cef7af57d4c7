"""The job runner: each worker is made once per process and does many items; results come back whole,
in item order when asked, and nothing starts for no items."""

import os

from pigi_sapien.jobs import cpu_count, run_jobs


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
