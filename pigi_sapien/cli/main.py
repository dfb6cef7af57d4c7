"""`pigi`: one command, with subcommands.

Bad input prints one line and exits 2, before any work starts. Every command that writes does so
through `OutputFolder`: it replaces only a folder pigi wrote, whole, and leaves nothing behind when it
fails, is interrupted (Ctrl-C) or is terminated (SIGTERM).
"""

import argparse
import logging
import os
import sys

from pigi_sapien.cli.arguments import (
    OneLineParser,
    plan_length,
    positive_int,
    positive_seconds,
    seed,
    worker_count,
)
from pigi_sapien.cli.commands import (
    DEMO_SEED,
    cmd_assets,
    cmd_demo,
    cmd_plan,
    cmd_prepare,
    cmd_render,
    cmd_skeletons,
)
from pigi_sapien.cli.dataset import cmd_dataset, cmd_generate
from pigi_sapien.cli.eval import cmd_eval
from pigi_sapien.cli.execute import cmd_execute
from pigi_sapien.cli.train import cmd_score, cmd_train
from pigi_sapien.data.settings import LABEL_MODES, LabelSettings
from pigi_sapien.errors import PigiError
from pigi_sapien.jobs import BACKENDS
from pigi_sapien.planning.registry import PLANNERS, THRESHOLD_RULES, PlannerDefaults
from pigi_sapien.signals import signals_as_exceptions

log = logging.getLogger("pigi_sapien")


def build_parser() -> OneLineParser:
    defaults = PlannerDefaults()
    labels = LabelSettings()
    parser = OneLineParser(prog="pigi", description="PIGINet task and motion planning in SAPIEN kitchens")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more logging (-v info, -vv debug)")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("render", help="sample a scene and write its picture, segmentation and crops")
    p.add_argument("task", help="task YAML, e.g. tasks/two_fridge_in.yaml")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--out", required=True, help="a new folder, or one pigi wrote (replaced atomically)")
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("demo", help="render and plan the default two_fridge_in scene into outputs/demo")
    p.add_argument("--seed", type=seed, default=DEMO_SEED)
    p.add_argument(
        "--planner", choices=PLANNERS, default=None, help="default: pigi with the shipped model (baseline if none)"
    )
    p.add_argument("--timeout", type=positive_seconds, default=defaults.timeout)
    p.add_argument("--out", default=None, help="default: outputs/demo in the repository")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("skeletons", help="print distinct plan skeletons (FORBID-SEARCH) for a sampled problem")
    p.add_argument("task", help="task YAML")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("-k", type=positive_int, default=20, help="how many skeletons")
    p.add_argument("--max-length", type=plan_length, default=defaults.max_length, help="longest plan, in actions")
    p.add_argument("--compact", action="store_true", help="drop continuous parameters")
    p.add_argument("--pddl", default=None, help="also write domain.pddl and problem.pddl into this new folder")
    p.set_defaults(func=cmd_skeletons)

    p = sub.add_parser("plan", help="plan a sampled problem with BATCH-SORTED-TAMP and write the solution")
    p.add_argument("task", help="task YAML")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument(
        "--planner",
        choices=PLANNERS,
        default="baseline",
        help="; ".join(f"{p.name}: {p.description}" for p in PLANNERS.values()),
    )
    p.add_argument("--oracle", default=None, help="for --planner oracle: a solved plan.json of this problem")
    p.add_argument(
        "--checkpoint", default=None, help="for pigi, pigi01: a PIGINet checkpoint (default: the shipped one)"
    )
    p.add_argument("-k", type=positive_int, default=defaults.k, help="skeletons per batch")
    p.add_argument("--timeout", type=positive_seconds, default=defaults.timeout, help="planning seconds in all")
    p.add_argument(
        "--threshold",
        choices=THRESHOLD_RULES,
        default=defaults.rule,
        help="refinement order: cost = probability / expected cost (default); paper = by score, below 0.5 "
        "dropped; cascade; none = by score",
    )
    p.add_argument(
        "--skeleton-seconds",
        type=positive_seconds,
        default=defaults.skeleton_seconds,
        help="refinement time cap per skeleton",
    )
    p.add_argument("--no-gif", action="store_true", help="skip rendering solution.gif")
    p.add_argument("--execute", action="store_true", help="then execute the solution under physics (OUT/execution)")
    p.add_argument("--out", required=True, help="a new folder, or one pigi wrote (replaced atomically)")
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("execute", help="execute a solved plan under physics in its ManiSkill3 environment")
    p.add_argument("plan_dir", help="a folder `pigi plan` wrote with a solution")
    p.add_argument("--out", default=None, help="default: PLAN_DIR/execution (a new folder, or one pigi wrote)")
    p.add_argument("--no-gif", action="store_true", help="skip rendering execution.gif")
    p.set_defaults(func=cmd_execute)

    p = sub.add_parser("generate", help="label the skeletons of sampled problems by refinement into a dataset")
    p.add_argument("task", help="task YAML, e.g. tasks/one_fridge_table_in.yaml")
    p.add_argument("-n", type=positive_int, required=True, help="problems: seeds SEED .. SEED+N-1")
    p.add_argument("--out", required=True, help="a new folder, or a dataset to resume or extend")
    p.add_argument("--seed", type=seed, default=0, help="the first problem's seed")
    p.add_argument("--skeletons", type=positive_int, default=labels.skeletons, help="K: skeletons per problem")
    p.add_argument("--samples", type=positive_int, default=labels.samples, help="binder samples per skeleton")
    p.add_argument("--labels", choices=LABEL_MODES, default=labels.labels, help="refine all, or first-solution")
    p.add_argument("--workers", type=worker_count, default=None, help="default: one per core (Ray: per CPU)")
    p.add_argument("--backend", choices=BACKENDS, default="local")
    p.add_argument("--address", default=None, help="for --backend ray: a running cluster (default: a local Ray)")
    p.add_argument("--no-share", action="store_true", help="refine every skeleton from scratch (same labels)")
    p.add_argument(
        "--scenes",
        default=None,
        metavar="DATASET",
        help="label the scenes this dataset of the same task recorded for the seeds, instead of sampling them",
    )
    p.add_argument(
        "--cap",
        type=positive_seconds,
        default=labels.seconds,
        help="wall-clock safety net per skeleton in seconds (labels it stops are marked uncertain)",
    )
    p.set_defaults(func=cmd_generate)

    p = sub.add_parser("dataset", help="verify, summarise, compare, show or render a generated dataset")
    actions = p.add_subparsers(dest="action", required=True)
    a = actions.add_parser("verify", help="check every file against the manifest (exit 1 names the first bad one)")
    a.add_argument("dir")
    a = actions.add_parser("stats", help="label balance, certainty, plan lengths, time per part")
    a.add_argument("dir", help="a dataset folder")
    a.add_argument("more", nargs="*", help="more datasets: one Markdown row each")
    a.add_argument("--json", action="store_true", help="print the statistics as JSON (one dataset)")
    a.add_argument("--against", default=None, help="a refine-mode dataset of the same problems: label noise")
    a = actions.add_parser(
        "diff", help="the skeleton labels a relabelling changed: OLD and NEW hold the same problems' labels"
    )
    a.add_argument("dir", help="the old labelling")
    a.add_argument("new", help="the new one, e.g. from `pigi generate ... --scenes OLD --out NEW`")
    a.add_argument("--list", action="store_true", help="every changed label with both reasons")
    a.add_argument("--json", action="store_true", help="print the counts and every change as JSON")
    a = actions.add_parser("show", help="one problem's skeletons with labels and reasons, and its picture")
    a.add_argument("dir")
    a.add_argument("problem", type=seed, help="the problem's seed")
    a = actions.add_parser("render", help="render every problem's scene picture and crops into the cache")
    a.add_argument("dir")
    p.set_defaults(func=cmd_dataset)

    p = sub.add_parser("train", help="train PIGINet on labelled datasets into a checkpoint with a model card")
    p.add_argument("config", help="training YAML, e.g. training/piginet.yaml")
    p.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a field, e.g. training.epochs=5"
    )
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("score", help="rank a sampled problem's skeletons by a PIGINet checkpoint")
    p.add_argument("checkpoint", help="a checkpoint from pigi train, e.g. checkpoints/two_fridge_in/piginet.pt")
    p.add_argument("task", help="task YAML")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("-k", type=positive_int, default=defaults.k, help="skeletons to score")
    p.set_defaults(func=cmd_score)

    p = sub.add_parser(
        "eval", help="the planners side by side on the committed test sets (replay or live); `eval report DIR`"
    )
    p.add_argument("experiment", help="an experiment YAML, e.g. eval/tasks.yaml; or `report` and a folder")
    p.add_argument("dir", nargs="?", help=argparse.SUPPRESS)
    p.add_argument("--problems", type=positive_int, default=None, help="the first N problems of each test set")
    p.add_argument("--timeout", type=positive_seconds, default=None, help="live: planning seconds per problem")
    p.add_argument("--workers", type=worker_count, default=None, help="default: one per core (Ray: per CPU)")
    p.add_argument("--backend", choices=BACKENDS, default="local")
    p.add_argument("--address", default=None, help="for --backend ray: a running cluster (default: a local Ray)")
    p.add_argument(
        "--out", default=None, help="default: outputs/eval/NAME; an evaluation of the same experiment resumes"
    )
    p.set_defaults(func=cmd_eval)

    p = sub.add_parser("prepare", help="build Fetch's derived planning files (cached)")
    p.set_defaults(func=cmd_prepare)

    p = sub.add_parser("assets", help="list, regenerate or check models")
    actions = p.add_subparsers(dest="action", required=True)
    a = actions.add_parser("list", help="the models of an asset root")
    a.add_argument("--root", default=None, help="asset root (default: partnet_assets)")
    a = actions.add_parser("generate", help="regenerate the project's own models")
    a.add_argument("--root", default=None, help="asset root (default: partnet_assets)")
    a = actions.add_parser(
        "check", help="per model: doors and handles, compartments, free space, scale, and whether it can be planned"
    )
    a.add_argument("root", help="a PartNet-Mobility root (any: the dataset, ../shared/partnet_mobility, ...)")
    a.add_argument("models", nargs="*", help="model keys under the root, e.g. MiniFridge/10797 (default: all)")
    a.add_argument("--json", action="store_true", help="print the reports as JSON")
    p.set_defaults(func=cmd_assets)
    return parser


def _one_line(message: object) -> str:
    return " ".join(str(message).split())


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = [logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)]
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        with signals_as_exceptions():
            return int(args.func(args))
    except PigiError as exc:
        print(f"pigi: error: {_one_line(exc)}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:
        # The reader went away (`pigi assets list | head`): stop quietly, as other command-line tools do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    from pigi_sapien.cli.entry import entry

    entry()
