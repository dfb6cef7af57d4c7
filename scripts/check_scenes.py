"""Whether this machine samples a dataset's scenes again as they were recorded: for every `--every`-th problem,
sample and settle its seed here and compare with its `spec.json`.

    .venv/bin/python scripts/check_scenes.py datasets/two_fridge_pick/train --every 5

"identical": the same spec, byte for byte; "poses differ": the same models and places, food settled into other
poses; "another scene": the attempt the dataset kept was rejected here (or the other way round), so another
layout was sampled. Settling steps PhysX, whose results differ in their last bits between CPUs, so only a
machine of the generating kind is expected to give "identical" throughout; the labels belong to the recorded
scene (`ProblemSession.rebuild`, `tests/data/test_label.py`).
"""

import argparse
import json
import math
import statistics
from collections import Counter
from typing import Any

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.data.store import open_dataset
from pigi_sapien.world.realise import realise


def _models(spec: dict[str, Any]) -> list[Any]:
    return [obj.get("model") for obj in spec["objects"]]


def compare(recorded: dict[str, Any], sampled: dict[str, Any]) -> tuple[str, float]:
    """The verdict, and for "poses differ" the largest distance between an object's two positions (m)."""
    if recorded == sampled:
        return "identical", 0.0
    if _models(recorded) != _models(sampled):
        return "another scene", 0.0
    moved = [
        math.dist(a["pose"]["p"], b["pose"]["p"]) for a, b in zip(recorded["objects"], sampled["objects"], strict=True)
    ]
    return "poses differ", max(moved)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset")
    parser.add_argument("--every", type=int, default=5, help="check every n-th problem")
    args = parser.parse_args()
    if args.every < 1:
        parser.error("--every must be at least 1")
    folder = open_dataset(args.dataset)
    config = TaskConfig.model_validate(folder.identity["task"])
    counts: Counter[tuple[str, str]] = Counter()
    distances: list[float] = []
    for seed in folder.seeds()[:: args.every]:
        record = folder.read(seed)
        code = str(record.run.get("code", "?"))
        verdict, moved = compare(json.loads(record.spec_json), json.loads(realise(config, seed).spec.to_json()))
        counts[(verdict, code)] += 1
        if verdict == "poses differ":
            distances.append(moved)
        print(
            f"  seed {seed}: {verdict}{f' by {moved * 1000:.1f} mm' if moved else ''} (labelled by {code})", flush=True
        )
    total = sum(counts.values())
    for verdict in ("identical", "poses differ", "another scene"):
        by_code = ", ".join(f"{code} {n}" for (v, code), n in sorted(counts.items()) if v == verdict)
        print(f"{verdict}: {sum(n for (v, _), n in counts.items() if v == verdict)} of {total} ({by_code or '-'})")
    if distances:
        median, most = statistics.median(distances) * 1000, max(distances) * 1000
        print(f"poses differ: the object that moved most, median {median:.1f} mm, max {most:.1f} mm")


if __name__ == "__main__":
    main()
