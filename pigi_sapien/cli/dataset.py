"""`pigi generate` and `pigi dataset verify|stats|diff|show|render`: labelled datasets on disk."""

import argparse
import json
import logging
from pathlib import Path
from typing import TYPE_CHECKING

from pigi_sapien.errors import PigiError

if TYPE_CHECKING:
    from pigi_sapien.config.task import TaskConfig

log = logging.getLogger(__name__)


def cmd_generate(args: argparse.Namespace) -> int:
    from pigi_sapien.cli.arguments import MAX_SEED
    from pigi_sapien.config.task import load_task
    from pigi_sapien.data.generate import connect_ray, generate, identity
    from pigi_sapien.data.integrity import resume_state
    from pigi_sapien.data.settings import LabelSettings
    from pigi_sapien.data.store import check_dataset_target, create_or_resume
    from pigi_sapien.world.sampler import layout_spec

    config = load_task(Path(args.task))
    settings = LabelSettings(
        skeletons=args.skeletons,
        samples=args.samples,
        labels=args.labels,
        share_prefixes=not args.no_share,
        seconds=args.cap,
    )
    if args.address and args.backend != "ray":
        raise PigiError("--address is for --backend ray")
    if args.seed + args.n - 1 > MAX_SEED:
        raise PigiError(f"--seed {args.seed} -n {args.n}: the last seed would pass {MAX_SEED} (seeds are 32-bit)")
    layout_spec(config, args.seed)  # a task whose models are missing fails here, before the output is made
    workers = args.workers
    seeds = list(range(args.seed, args.seed + args.n))
    scenes = _recorded_scenes(args.scenes, config, seeds) if args.scenes else None
    want = identity(config, args.seed, settings, scenes)
    existing = check_dataset_target(args.out, want)
    # what a resumed run keeps is checked against the manifest before anything is written
    state = resume_state(existing) if existing is not None else None
    if args.backend == "ray":
        connect_ray(args.address, workers)  # a wrong address fails here, before the output is made
    with create_or_resume(args.out, want) as folder:
        report = generate(
            folder, config, seeds, settings, workers, args.backend, args.address, scenes=scenes, resume=state
        )
    counts = report.counts
    rate = report.labelled / report.seconds * 3600 if report.seconds > 0 else 0.0
    print(
        f"{folder.root}: {report.total} problems ({report.labelled} labelled now, {rate:.0f} problems/h); "
        f"{counts['skeletons']} skeletons, {counts['positives']} feasible ({100 * counts['positive_share']:.1f}%); "
        f"{counts['problems_without_feasible']} problems without a feasible skeleton"
        + (f"; {len(report.skipped)} seeds without a valid scene" if report.skipped else "")
    )
    return 0


def _recorded_scenes(path: str, config: "TaskConfig", seeds: list[int]) -> dict[int, str]:
    """Each seed's `spec.json` from the dataset at `path`, which must be of the same task config and hold
    every seed: a scene settles differently on another machine, so two datasets of one machine or many
    describe the same problems only if one takes its scenes from the other."""
    from pigi_sapien.data.store import open_dataset

    source = open_dataset(path)
    if source.identity.get("task") != config.model_dump(mode="json"):
        raise PigiError(f"--scenes {path}: its task config is not this task's ({source.identity['task']['task']})")
    have = set(source.seeds())
    missing = [s for s in seeds if s not in have]
    if missing:
        raise PigiError(f"--scenes {path}: has no problem {missing[0]} ({len(missing)} of the seeds missing)")
    return {seed: source.read(seed).spec_json for seed in seeds}


def cmd_dataset(args: argparse.Namespace) -> int:
    return {"verify": _verify, "stats": _stats, "diff": _diff, "show": _show, "render": _render}[args.action](args)


def _verify(args: argparse.Namespace) -> int:
    from pigi_sapien.data.integrity import verify
    from pigi_sapien.data.store import open_dataset

    folder = open_dataset(args.dir)
    manifest = verify(folder)
    print(f"{folder.root}: {len(manifest.seeds)} problems, {len(manifest.files)} files verified")
    return 0


def _stats(args: argparse.Namespace) -> int:
    from pigi_sapien.data.stats import ProblemSummary, label_counts, label_noise, markdown_rows, table, timing
    from pigi_sapien.data.store import open_dataset

    if args.more:
        if args.against or args.json:
            raise PigiError("--against and --json take one dataset")
        folders = [open_dataset(d) for d in [args.dir, *args.more]]  # all checked before any is read
        print("\n".join(markdown_rows([(str(f.root), [ProblemSummary.of(r) for r in f.records()]) for f in folders])))
        return 0
    folder = open_dataset(args.dir)
    records = list(folder.records())
    summaries = [ProblemSummary.of(r) for r in records]
    out: dict[str, object] = {
        "dataset": str(folder.root),
        "task": folder.identity["task"]["task"],
        "labels": folder.identity["settings"]["labels"],
        "counts": label_counts(summaries),
        "timing": timing(summaries),
    }
    if args.against:
        other = open_dataset(args.against)
        out["label_noise"] = label_noise(records, {r.seed: r for r in other.records()})
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"{folder.root} ({out['task']}, labels: {out['labels']})")
    print(table(out["counts"], out["timing"]))  # type: ignore[arg-type]
    if "label_noise" in out:
        noise: dict[str, float] = out["label_noise"]  # type: ignore[assignment]
        print(
            f"label noise against {args.against}: {noise['zero_labels_refinement_binds']} of {noise['zero_labels']} "
            f"0 labels ({100 * noise['noise_share_of_zeros']:.1f}%) are skeletons refinement binds, on "
            f"{noise['problems']} problems; {100 * noise['feasible_labelled_zero_share']:.1f}% of the feasible "
            "skeletons are labelled 0"
            + (
                f"; {noise['problems_in_another_scene']} problems left out: their scenes differ"
                if noise["problems_in_another_scene"]
                else ""
            )
        )
    return 0


def _diff(args: argparse.Namespace) -> int:
    from pigi_sapien.data.compare import label_diff, open_pair

    old, new = open_pair(args.dir, args.new)
    diff = label_diff(old.records(), new.records())
    if args.json:
        print(json.dumps(diff.to_json(), indent=1))
        return 0
    if args.list:
        for change in diff.changes:
            print(change.line())
    print(f"{args.dir} -> {args.new}: {diff.summary()}")
    for reason, n in diff.reasons()[:10]:
        print(f"  {n:4d}  {reason or 'bound'}")
    return 0


def _show(args: argparse.Namespace) -> int:
    from pigi_sapien.data.store import open_dataset

    folder = open_dataset(args.dir)
    record = folder.read(args.problem)
    print(f"{record.task} problem {record.seed}: {record.feasible} of {len(record.labels)} skeletons feasible")
    for i, s in enumerate(record.labels, 1):
        mark = "1" if s.label else "0"
        why = f"  [{s.certainty}] {s.reason}" if s.reason or not s.label else ""
        print(f"{i:3d} {mark} [{len(s.skeleton):2d}] {s.skeleton.compact}{why}")
    if record.plan is not None:
        print("bound plan (shortest feasible):")
        for action in record.plan["actions"]:
            print(f"  {action['name']}({', '.join(action['objects'] + action['values'])})")
    from pigi_sapien.data.images import problem_images

    images = problem_images(record.spec_json)
    print(f"scene picture: {images.scene}")
    return 0


def _render(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from pigi_sapien.data.images import problem_images
    from pigi_sapien.data.store import open_dataset

    folder = open_dataset(args.dir)
    seeds = folder.seeds()
    specs = [folder.read(seed).spec_json for seed in seeds]  # an unreadable problem fails before the bar starts
    last = None
    for spec in tqdm(specs, unit="problem", disable=len(specs) < 2):
        last = problem_images(spec)
    where = last.folder.parent if last is not None else "-"
    print(f"{folder.root}: scene pictures and crops of {len(seeds)} problems in {where}")
    return 0
