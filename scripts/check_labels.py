"""Whether the code here labels a committed dataset's problems as they were recorded: relabel some of its seeds
into a temporary dataset with the dataset's own task and settings (`dataset.json`), and compare each problem's
label files (`spec`, `problem`, `skeletons`, `plan`) with the committed ones, byte for byte (`run.json`, times
and code version, is left out). A change meant to make labelling faster without changing a label passes this.

    .venv/bin/python scripts/check_labels.py datasets/one_fridge_table_in/test --seeds 100000 100001 [--workers 2]

The scene of a problem is sampled again from its seed, so run it on a machine of the generating kind: settling
steps PhysX, whose last bits differ between CPUs (`scripts/check_scenes.py` says whether a machine re-samples
a dataset's scenes as recorded). `--recorded` labels the committed scenes themselves instead (on any machine;
the only mode for a dataset that `pigi generate --scenes` labelled),
which is how a change meant to alter labels is measured: it prints how many skeletons' labels changed, and
which. Exit 1 when any file differs.

    .venv/bin/python scripts/check_labels.py datasets/two_fridge_in/test_real --seeds 100000 100001 --recorded
"""

import argparse
import sys
from pathlib import Path

from pigi_sapien.data.compare import label_diff, relabelled
from pigi_sapien.data.record import LABEL_FILES
from pigi_sapien.data.store import DatasetFolder, open_dataset, problem_name, read_text, stored_name


def _label_texts(folder: DatasetFolder, seed: int) -> dict[str, str]:
    """A stored problem's label files as written (gunzipped), by name."""
    where = folder.problems / problem_name(seed)
    return {name: read_text(where / stored_name(name)) for name in LABEL_FILES if (where / stored_name(name)).exists()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--seeds", type=int, nargs="+", required=True, help="committed problems to relabel")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--recorded", action="store_true", help="label the committed scenes, not re-sampled ones")
    args = parser.parse_args()
    committed = open_dataset(args.dataset)
    recorded = committed.identity
    if "scenes" in recorded and not args.recorded:
        # Its scenes were another dataset's: sampling its seeds again says nothing about it.
        parser.exit(2, f"{args.dataset} was labelled in recorded scenes (`pigi generate --scenes`): use --recorded\n")
    missing = sorted(set(args.seeds) - set(committed.seeds()))
    if missing:
        parser.exit(2, f"{args.dataset} has no problems {missing}\n")
    scenes = {seed: committed.read(seed).spec_json for seed in args.seeds} if args.recorded else None
    differ = 0
    with relabelled(recorded, args.seeds, args.workers, scenes) as folder:
        for seed in sorted(args.seeds):
            mine, theirs = _label_texts(folder, seed), _label_texts(committed, seed)
            changed = [name for name in LABEL_FILES if mine.get(name) != theirs.get(name)]
            differ += bool(changed)
            print(f"{args.dataset} {seed}: " + (f"DIFFERENT ({', '.join(changed)})" if changed else "identical"))
        diff = label_diff([committed.read(s) for s in sorted(args.seeds)], [folder.read(s) for s in sorted(args.seeds)])
    for change in diff.changes:
        print(f"    {change.line()}")
    print(f"{len(args.seeds) - differ} of {len(args.seeds)} problems labelled as recorded")
    print(diff.summary())
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
