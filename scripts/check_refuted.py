"""Whether a dataset's `refuted` labels hold: re-refine a seeded sample of them in their recorded scenes with
conflict-directed backjumping off (chronological backtracking, every earlier action rebound, the same sample
budget). A refutation says no robot configuration avoids the failure, so a sound one never binds; any that does
is printed.

    .venv/bin/python scripts/check_refuted.py datasets/two_fridge_in/train --count 40 [--seed 0] [--no-doors]

`--no-doors` leaves out refutations whose reason is a door (a shut compartment, decided without sampling), so
that the sample holds the kind a sampled hand check decides.
"""

import argparse
import dataclasses
import random
from collections import defaultdict
from pathlib import Path

from pigi_sapien.config.task import TaskConfig
from pigi_sapien.data.label import first_skeletons
from pigi_sapien.data.session import ProblemSession
from pigi_sapien.data.settings import LabelSettings
from pigi_sapien.data.store import open_dataset
from pigi_sapien.errors import PigiError
from pigi_sapien.motion.refine import BoundPlan, sample_plan
from pigi_sapien.world.spec import SceneSpec


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--count", type=int, default=40, help="refuted labels to re-refine")
    parser.add_argument("--seed", type=int, default=0, help="which sample")
    parser.add_argument("--no-doors", action="store_true", help="leave out refutations by a door")
    args = parser.parse_args()
    if args.count < 1:
        parser.exit(2, "--count must be at least 1\n")
    try:
        folder = open_dataset(args.dataset)
    except PigiError as exc:
        parser.exit(2, f"{exc}\n")
    config = TaskConfig.model_validate(folder.identity["task"])
    settings = LabelSettings(**folder.identity["settings"])
    records = {record.seed: record for record in folder.records()}  # read once: sampled and re-refined below
    pool = [
        (seed, i)
        for seed, record in records.items()
        for i, label in enumerate(record.labels)
        if label.certainty == "refuted" and not (args.no_doors and "door" in label.reason.split(":")[-1])
    ]
    random.Random(args.seed).shuffle(pool)
    chosen: dict[int, list[int]] = defaultdict(list)
    for seed, i in pool[: args.count]:
        chosen[seed].append(i)
    budget = dataclasses.replace(settings.budget, backjump=False)
    bound = 0
    for seed in sorted(chosen):
        record = records[seed]
        session = ProblemSession.rebuild(config, seed, SceneSpec.from_json(record.spec_json))
        skeletons = first_skeletons(session.problem, settings)
        initial = session.ctx.snapshot()
        for i in chosen[seed]:
            outcome = sample_plan(session.ctx, session.problem, skeletons[i], budget)
            session.ctx.restore(initial)
            if isinstance(outcome, BoundPlan):
                bound += 1
                print(f"{seed} #{i + 1} binds: {skeletons[i].compact} (refuted by: {record.labels[i].reason})")
    print(f"{bound} of {min(args.count, len(pool))} sampled refuted labels (of {len(pool)}) bind with backjumping off")


if __name__ == "__main__":
    main()
