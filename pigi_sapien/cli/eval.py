"""`pigi eval EXPERIMENT.yaml [--problems N] [--timeout S] [--workers W] [--backend local|ray] [--out DIR]`:
the planners side by side on the committed test sets (`pigi_sapien.eval`); `pigi eval report DIR`
rebuilds results, figures and the report of an evaluation folder."""

import argparse
import shlex
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from pigi_sapien.errors import PigiError
from pigi_sapien.paths import REPO_DIR

if TYPE_CHECKING:
    from pigi_sapien.eval.spec import Experiment


def cmd_eval(args: argparse.Namespace) -> int:
    if args.experiment == "report":
        return _report(args)
    if args.dir is not None:
        raise PigiError(f"unexpected argument {args.dir!r} (an output folder is given with --out)")
    from pigi_sapien.eval.folder import check_eval_target, create_or_resume
    from pigi_sapien.eval.report import markdown_table, ordered_problems, write_report
    from pigi_sapien.eval.run import identity, run_experiment
    from pigi_sapien.eval.spec import load_experiment
    from pigi_sapien.eval.summary import cells
    from pigi_sapien.jobs import connect_ray

    if args.address and args.backend != "ray":
        raise PigiError("--address is for --backend ray")
    experiment = load_experiment(Path(args.experiment)).with_overrides(args.problems, args.timeout)
    _check_inputs(experiment)
    out = args.out if args.out is not None else REPO_DIR / "outputs" / "eval" / experiment.name
    want = identity(experiment)
    check_eval_target(out, want)  # before any worker starts
    if args.backend == "ray":
        connect_ray(args.address, args.workers)
    command = " ".join(shlex.quote(a) for a in ["pigi", "eval", *sys.argv[2:]]) if sys.argv[1:2] == ["eval"] else ""
    with create_or_resume(out, want) as folder:
        result = run_experiment(experiment, folder, args.workers, args.backend, args.address, command=command)
        paths = write_report(folder)
    print(markdown_table(cells([r for _, rows in ordered_problems(folder) for r in rows])))
    print(
        f"{folder.root}: {result.total} problems ({result.evaluated} evaluated now, {result.seconds / 60:.1f} min); "
        f"report {paths['html']}"
    )
    return 0


def _check_inputs(experiment: "Experiment") -> None:
    """Every test set and checkpoint the experiment needs exists: one line before any work."""
    from pigi_sapien.config.registry import TASK_SETS
    from pigi_sapien.data.store import open_dataset
    from pigi_sapien.eval.spec import checkpoint_path

    for name in experiment.sets:
        entry = TASK_SETS[name]
        if not (entry.test_set / "manifest.json").is_file():
            raise PigiError(f"test set {name}: {entry.test_set} has no dataset (make it with training/datasets.sh)")
        open_dataset(entry.test_set)
        for variant in experiment.planners:
            path = checkpoint_path(variant, entry.task)
            if path is not None and not path.is_file():
                raise PigiError(f"planner {variant.name}: no checkpoint {path}")


def _report(args: argparse.Namespace) -> int:
    from pigi_sapien.eval.folder import open_results
    from pigi_sapien.eval.report import markdown_table, ordered_problems, write_report
    from pigi_sapien.eval.summary import cells

    if args.dir is None:
        raise PigiError("pigi eval report DIR: give the evaluation folder")
    folder = open_results(args.dir)
    paths = write_report(folder)
    print(markdown_table(cells([r for _, rows in ordered_problems(folder) for r in rows])))
    print(f"wrote {paths['csv']}, {paths['json']}, {paths['html']}")
    return 0
