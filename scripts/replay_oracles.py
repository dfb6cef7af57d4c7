"""Replay Baseline and the two oracles on every committed test set (`pigi_sapien/eval/replay.py`): mean
seconds to the first feasible skeleton over the problems that have one, per test set and over all.

    .venv/bin/python scripts/replay_oracles.py [DATASETS_ROOT]

A first piece of `pigi eval`'s replay mode (issue 30); the learned orderings need the models' scores.
"""

import statistics
import sys
from pathlib import Path

from pigi_sapien.data.store import open_dataset
from pigi_sapien.eval.replay import (
    ProblemEffort,
    baseline_scores,
    cheapest_feasible_scores,
    first_feasible_scores,
    replay_scores,
)
from pigi_sapien.paths import REPO_DIR

ORDERINGS = {"baseline": baseline_scores, "first feasible": first_feasible_scores, "cheapest": cheapest_feasible_scores}


def main() -> None:
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else REPO_DIR / "datasets"
    every: dict[str, list[float]] = {name: [] for name in ORDERINGS}
    print(f"{'test set':40s} {'problems':>8s} " + " ".join(f"{n:>15s}" for n in ORDERINGS))
    for manifest in sorted(root.glob("*/test*/manifest.json")):
        folder = open_dataset(manifest.parent)
        efforts = [e for e in (ProblemEffort.of(folder.read(s)) for s in folder.seeds()) if e.solvable]
        means = []
        for name, scores in ORDERINGS.items():
            seconds = [replay_scores(e, scores(e), "paper").seconds for e in efforts]
            every[name] += seconds
            means.append(statistics.mean(seconds))
        rel = manifest.parent.relative_to(root)
        print(f"{rel!s:40s} {len(efforts):8d} " + " ".join(f"{m:15.2f}" for m in means))
    count = len(every["baseline"])
    print(f"{'all':40s} {count:8d} " + " ".join(f"{statistics.mean(v):15.2f}" for v in every.values()))


if __name__ == "__main__":
    main()
