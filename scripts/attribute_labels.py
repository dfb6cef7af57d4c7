"""Which of a relabelling's changes the robot's own body caused (issue 32): label the problems whose labels
changed once more, with the code here but the robot SRDF (the self-collision pairs switched off) of an older
commit, and sort each change. Where the older SRDF gives the old label back, the self-collision check decided
it; where it keeps the new label, something else did (another draw, a door seam, a grasp rule).

    .venv/bin/python scripts/attribute_labels.py datasets/two_fridge_pick/train \
        datasets/two_fridge_pick/train_relabel --srdf-from 5c8428f6^ [--workers 2] [--list]

`5c8428f6^` is the commit before issue 32's SRDF (mani-skill's pairs, which switch off the upper arm against
the head). The older SRDF is made by that commit's own code (`git archive` into a temporary folder), into a
temporary cache beside the real one, so nothing of the user's cache changes. NEW must be labelled in OLD's
scenes (`training/datasets.sh --relabel`). Switching pairs on or off also changes which random draws a
refinement makes, so the older SRDF changes some labels the relabelling kept too: they are counted apart.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

from pigi_sapien.data.compare import LabelChange, label_diff, open_pair, relabelled
from pigi_sapien.errors import PigiError
from pigi_sapien.paths import REPO_DIR, cache_dir
from pigi_sapien.robot import fetch


def _older_srdf(commit: str, tmp: Path) -> Path:
    """The SRDF that `commit`'s code prepares, made by that code in `tmp` (its own cache folder)."""
    source = tmp / "source"
    source.mkdir()
    archive = subprocess.run(
        ["git", "-C", str(REPO_DIR), "archive", "--format=tar", commit, "pigi_sapien"], capture_output=True
    )
    if archive.returncode:
        raise PigiError(f"--srdf-from {commit}: {archive.stderr.decode().strip() or 'not a commit here'}")
    subprocess.run(["tar", "-x", "-C", str(source)], input=archive.stdout, check=True)
    code = "from pigi_sapien.robot.fetch import fetch_files; print(fetch_files().srdf)"
    env = {**os.environ, "PYTHONPATH": str(source), "PIGI_CACHE_DIR": str(tmp / "older_cache")}
    made = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=source)
    if made.returncode:
        raise PigiError(f"--srdf-from {commit}: its code made no SRDF ({made.stderr.strip().splitlines()[-1:]})")
    return Path(made.stdout.strip().splitlines()[-1])


def _cache_with(srdf: Path, tmp: Path) -> Path:
    """A cache folder that is the real one (linked) except for the robot's SRDF."""
    real, mine = cache_dir(), tmp / "cache"
    mine.mkdir()
    robot = fetch.planning_dir().name
    fetch.fetch_files()  # the real cache's robot files exist before they are copied
    for entry in real.iterdir():
        if entry.name != robot:
            (mine / entry.name).symlink_to(entry)
    shutil.copytree(real / robot, mine / robot)
    shutil.copyfile(srdf, mine / robot / "fetch_planning.srdf")
    return mine


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old", type=Path, help="the committed dataset")
    parser.add_argument("new", type=Path, help="its relabelling in the same scenes")
    parser.add_argument("--srdf-from", required=True, help="the commit whose robot SRDF to label with")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--list", action="store_true", help="print every change with its cause")
    args = parser.parse_args()
    if args.workers < 1:
        parser.exit(2, "--workers must be at least 1\n")
    try:
        old, new = open_pair(args.old, args.new)
        before = {r.seed: r for r in old.records()}  # read once: the comparisons below all use them
        after = {r.seed: r for r in new.records()}
        diff = label_diff(before.values(), after.values())
        seeds = sorted({c.seed for c in diff.changes})
        print(diff.summary())
        if not seeds:
            return
        with tempfile.TemporaryDirectory() as raw:
            tmp = Path(raw)
            srdf = _older_srdf(args.srdf_from, tmp)
            os.environ["PIGI_CACHE_DIR"] = str(_cache_with(srdf, tmp))  # the workers read it
            scenes = {seed: after[seed].spec_json for seed in seeds}
            with relabelled(new.identity, seeds, args.workers, scenes, progress=True) as folder:
                older = {seed: folder.read(seed) for seed in seeds}
    except PigiError as exc:
        parser.exit(2, f"{exc}\n")
    body: list[LabelChange] = []
    other: list[LabelChange] = []
    for change in diff.changes:
        with_older = older[change.seed].labels[change.index - 1].label
        (body if with_older == change.old else other).append(change)
    # The 0 of each change: a sample budget that ran out ('budget') or a failure no draw avoids ('refuted').
    zeros = Counter((before if c.old == 0 else after)[c.seed].labels[c.index - 1].certainty for c in diff.changes)
    also = label_diff((after[s] for s in seeds), older.values())
    changed = {(c.seed, c.index) for c in diff.changes}
    noise = [c for c in also.changes if (c.seed, c.index) not in changed]
    if args.list:
        for name, group in (("robot's body", body), ("other", other)):
            for change in group:
                print(f"  [{name}] {change.line()}")
    print(
        f"{len(body)} of {len(diff.changes)} changes go back with the SRDF of {args.srdf_from} (the robot's own "
        f"body), {len(other)} stay (other causes); in the {len(seeds)} problems relabelled, that SRDF also "
        f"changes {len(noise)} of the {also.skeletons - len(changed)} labels the relabelling kept"
    )
    print("the 0 of each change: " + ", ".join(f"{n} {certainty}" for certainty, n in zeros.most_common()))


if __name__ == "__main__":
    main()
