"""`pigi`: one command, with subcommands. User errors print one line and exit 2."""

import argparse
import logging
import sys
from pathlib import Path

from pigi_sapien.errors import PigiError
from pigi_sapien.paths import PARTNET_ASSETS_DIR, REPO_DIR, TASKS_DIR

DEMO_TASK = TASKS_DIR / "two_fridge_in.yaml"
DEMO_SEED = 0


def _cmd_render(args: argparse.Namespace) -> int:
    from pigi_sapien.cli.render import render_scene
    from pigi_sapien.config.task import load_task

    summary = render_scene(load_task(Path(args.task)), args.seed, Path(args.out))
    print(
        f"wrote {summary['out']}: scene.png, segmentation.png, {summary['crops']} crops "
        f"({summary['visible']} visible), spec.json; goal {summary['goal']}; resampled {summary['resampled']}x"
    )
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    """Render the default two_fridge_in scene, then plan it with the Baseline planner."""
    out = Path(args.out or REPO_DIR / "outputs" / "demo")
    render = argparse.Namespace(task=str(DEMO_TASK), seed=args.seed, out=str(out / "scene"))
    _cmd_render(render)
    plan = argparse.Namespace(
        task=str(DEMO_TASK),
        seed=args.seed,
        planner="baseline",
        oracle=None,
        k=100,
        timeout=args.timeout,
        threshold="paper",
        skeleton_seconds=40.0,
        no_gif=False,
        out=str(out / "plan"),
    )
    return _cmd_plan(plan)


def _cmd_skeletons(args: argparse.Namespace) -> int:
    from pigi_sapien.config.task import load_task
    from pigi_sapien.domain.extract import problem_from_spec
    from pigi_sapien.domain.pddl import to_pddl_domain, to_pddl_problem
    from pigi_sapien.planning.forbid_search import ForbidSearch
    from pigi_sapien.world.sampler import sample_spec

    if args.k < 1:
        raise PigiError("-k must be at least 1")
    problem = problem_from_spec(sample_spec(load_task(Path(args.task)), args.seed))
    if args.pddl:
        out = Path(args.pddl)
        out.mkdir(parents=True, exist_ok=True)
        (out / "domain.pddl").write_text(to_pddl_domain())
        (out / "problem.pddl").write_text(to_pddl_problem(problem))
    search = ForbidSearch(problem, max_length=args.max_length)
    skeletons = search.next_batch(args.k)
    print(f"problem {problem.name}: goal {' & '.join(str(g) for g in problem.goal)}")
    for i, skeleton in enumerate(skeletons, 1):
        text = skeleton.compact if args.compact else str(skeleton)
        print(f"{i:4d}  [{len(skeleton):2d}]  {text}")
    if len(skeletons) < args.k:
        print(f"no more skeletons up to length {search.exhausted_up_to} (max length {args.max_length})")
    return 0


def _cmd_plan(args: argparse.Namespace) -> int:
    from pigi_sapien.cli.plan import PLANNERS, PlanOptions, plan_problem
    from pigi_sapien.config.task import load_task

    if args.planner not in PLANNERS:
        raise PigiError(f"unknown planner {args.planner!r}; choose from {', '.join(PLANNERS)}")
    if args.k < 1 or args.timeout <= 0:
        raise PigiError("-k must be at least 1 and --timeout positive")
    options = PlanOptions(
        args.planner,
        args.k,
        args.timeout,
        args.threshold,
        args.skeleton_seconds,
        oracle=Path(args.oracle) if args.oracle else None,
        gif=not args.no_gif,
    )
    out = Path(args.out)
    result = plan_problem(load_task(Path(args.task)), args.seed, options, out)
    print(
        f"{result.status} in {result.total_seconds:.1f} s (search {result.search_seconds:.2f} s, "
        f"scoring {result.scoring_seconds:.2f} s, refinement {result.refine_seconds:.1f} s); "
        f"skeletons found {result.skeletons_found}, refined {len(result.attempts)}, "
        f"false positives {result.false_positives}"
    )
    for attempt in result.attempts:
        mark = "ok " if attempt.feasible else "-- "
        print(
            f"  {mark}[{len(attempt.skeleton):2d}] {attempt.seconds:5.1f} s  {attempt.skeleton.compact}"
            + (f"\n        {attempt.reason}" if attempt.reason else "")
        )
    if result.plan is not None:
        print("plan:")
        for action in result.plan.actions:
            print(f"  {action}")
    print(f"wrote {out}")
    return 0 if result.plan is not None else 1


def _cmd_prepare(args: argparse.Namespace) -> int:
    from pigi_sapien.robot.fetch import fetch_files

    files = fetch_files()
    print(f"Fetch planning files ready: {files.planning_urdf.parent}")
    return 0


def _cmd_assets(args: argparse.Namespace) -> int:
    from pigi_sapien.assets.catalog import load_catalog, resolve_root

    if args.action == "generate":
        from pigi_sapien.assets.generate import generate_all

        catalog = generate_all(Path(args.root) if args.root else PARTNET_ASSETS_DIR)
        print(f"generated {len(catalog['models'])} models")  # type: ignore[arg-type]
        return 0
    root = resolve_root(args.root or PARTNET_ASSETS_DIR)
    for entry in load_catalog(root):
        print(f"{entry.key:40s} {entry.kind:8s} {entry.name:10s} {entry.split}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pigi", description="PIGINet task and motion planning in SAPIEN kitchens")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more logging (-v info, -vv debug)")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("render", help="sample a scene and write its picture, segmentation and crops")
    p.add_argument("task", help="task YAML, e.g. tasks/two_fridge_in.yaml")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="output folder (replaced atomically)")
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser("demo", help="render and plan the default two_fridge_in scene into outputs/demo")
    p.add_argument("--seed", type=int, default=DEMO_SEED)
    p.add_argument("--timeout", type=float, default=300.0)
    p.add_argument("--out", default=None)
    p.set_defaults(func=_cmd_demo)

    p = sub.add_parser("skeletons", help="print distinct plan skeletons (FORBID-SEARCH) for a sampled problem")
    p.add_argument("task", help="task YAML")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("-k", type=int, default=20, help="how many skeletons")
    p.add_argument("--max-length", type=int, default=30, help="longest plan, in actions (moves included)")
    p.add_argument("--compact", action="store_true", help="drop continuous parameters")
    p.add_argument("--pddl", default=None, help="also write domain.pddl and problem.pddl into this folder")
    p.set_defaults(func=_cmd_skeletons)

    p = sub.add_parser("plan", help="plan a sampled problem with BATCH-SORTED-TAMP and write the solution")
    p.add_argument("task", help="task YAML")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--planner", default="baseline", help="baseline or oracle")
    p.add_argument("--oracle", default=None, help="for --planner oracle: a plan.json of this problem's solution")
    p.add_argument("-k", type=int, default=100, help="skeletons per batch")
    p.add_argument("--timeout", type=float, default=300.0, help="seconds (the last refinement may run over)")
    p.add_argument("--threshold", choices=["paper", "cascade", "none"], default="paper")
    p.add_argument("--skeleton-seconds", type=float, default=40.0, help="refinement budget per skeleton")
    p.add_argument("--no-gif", action="store_true", help="skip rendering solution.gif")
    p.add_argument("--out", required=True, help="output folder (replaced atomically)")
    p.set_defaults(func=_cmd_plan)

    p = sub.add_parser("prepare", help="build Fetch's derived planning files (cached)")
    p.set_defaults(func=_cmd_prepare)

    p = sub.add_parser("assets", help="list or regenerate the project's models")
    p.add_argument("action", choices=["list", "generate"])
    p.add_argument("--root", default=None, help="asset root (default: partnet_assets)")
    p.set_defaults(func=_cmd_assets)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = [logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)]
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        return int(args.func(args))
    except PigiError as exc:
        print(f"pigi: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("pigi: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
