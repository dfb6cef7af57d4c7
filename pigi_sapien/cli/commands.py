"""The subcommands' bodies. Each checks its input and opens its output before the work starts; the
heavy modules (SAPIEN, the planner) are imported only then, so bad input fails in a fraction of a second."""

import argparse
from pathlib import Path

from pigi_sapien.errors import PigiError
from pigi_sapien.paths import PARTNET_ASSETS_DIR, REPO_DIR, TASKS_DIR
from pigi_sapien.planning.registry import PlannerDefaults
from pigi_sapien.storage import OutputFolder, check_target

DEMO_TASK = TASKS_DIR / "two_fridge_in.yaml"
DEMO_SEED = 0


def cmd_render(args: argparse.Namespace) -> int:
    from pigi_sapien.config.task import load_task

    config = load_task(Path(args.task))
    with OutputFolder.open(args.out, "render") as folder:
        from pigi_sapien.cli.render import render_scene

        summary = render_scene(config, args.seed, folder.staging)
        folder.commit()
    print(
        f"wrote {folder.path}: scene.png, segmentation.png, {summary['crops']} crops "
        f"({summary['visible']} visible), spec.json; goal {summary['goal']}; resampled {summary['resampled']}x"
    )
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """Render the default two_fridge_in scene, then plan it (PIGI with the shipped model by default):
    OUT/scene, OUT/plan."""
    from pigi_sapien.cli.plan import PlanOptions, make_scorer
    from pigi_sapien.config.task import load_task

    config = load_task(DEMO_TASK)
    out = args.out if args.out is not None else REPO_DIR / "outputs" / "demo"
    check_target(out)
    planner = args.planner
    if planner is None:  # PIGI with the shipped model, or Baseline (saying so) where none is shipped yet
        from pigi_sapien.learning.scorer import has_shipped_checkpoint

        planner = "pigi" if has_shipped_checkpoint(config.task) else "baseline"
        if planner == "baseline":
            print(f"no shipped PIGINet model for {config.task} yet (checkpoints/): planning with baseline")
    options = PlanOptions(planner=planner, timeout=args.timeout)
    scorer = make_scorer(options, config.task)  # a missing checkpoint fails here, before the output is made
    with OutputFolder.open(out, "demo") as folder:
        from pigi_sapien.cli.plan import plan_problem, report
        from pigi_sapien.cli.render import render_scene

        (folder.staging / "scene").mkdir()
        summary = render_scene(config, args.seed, folder.staging / "scene")
        print(f"rendered {summary['crops']} crops of {DEMO_TASK.name} seed {args.seed}; goal {summary['goal']}")
        (folder.staging / "plan").mkdir()
        result = plan_problem(config, args.seed, options, folder.staging / "plan", scorer)
        folder.commit()
    report(result, folder.path)
    return 0 if result.plan is not None else 1


def cmd_skeletons(args: argparse.Namespace) -> int:
    from pigi_sapien.config.task import load_task
    from pigi_sapien.domain.extract import problem_from_spec
    from pigi_sapien.domain.pddl import to_pddl_domain, to_pddl_problem
    from pigi_sapien.planning.forbid_search import ForbidSearch
    from pigi_sapien.world.realise import realise

    config = load_task(Path(args.task))
    if args.pddl is not None:
        check_target(args.pddl, "--pddl")  # before the scene is sampled
    problem = problem_from_spec(realise(config, args.seed).spec)  # the same scene `pigi plan` plans
    if args.pddl is not None:
        with OutputFolder.open(args.pddl, "skeletons --pddl", "--pddl") as folder:
            (folder.staging / "domain.pddl").write_text(to_pddl_domain())
            (folder.staging / "problem.pddl").write_text(to_pddl_problem(problem))
            folder.commit()
    search = ForbidSearch(problem, max_length=args.max_length)
    skeletons = search.next_batch(args.k)
    print(f"problem {problem.name}: goal {' & '.join(str(g) for g in problem.goal)}")
    for i, skeleton in enumerate(skeletons, 1):
        text = skeleton.compact if args.compact else str(skeleton)
        print(f"{i:4d}  [{len(skeleton):2d}]  {text}")
    if len(skeletons) < args.k:
        print(f"no more skeletons up to length {search.exhausted_up_to} (max length {args.max_length})")
    return 0


def cmd_plan(args: argparse.Namespace) -> int:
    from pigi_sapien.cli.plan import PlanOptions, make_scorer
    from pigi_sapien.config.task import load_task

    defaults = PlannerDefaults()
    options = PlanOptions(
        args.planner,
        args.k,
        args.timeout,
        args.threshold,
        args.skeleton_seconds,
        defaults.skeleton_samples,
        oracle=Path(args.oracle) if args.oracle else None,
        checkpoint=Path(args.checkpoint) if args.checkpoint else None,
        gif=not args.no_gif,
    )
    config = load_task(Path(args.task))
    check_target(args.out)
    scorer = make_scorer(options, config.task)  # a bad --oracle or checkpoint fails here, before the scene
    with OutputFolder.open(args.out, "plan") as folder:
        from pigi_sapien.cli.plan import plan_problem, report

        result = plan_problem(config, args.seed, options, folder.staging, scorer)
        report(result, folder.path)
        executed = True
        if args.execute and result.plan is not None:
            from pigi_sapien.cli.execute import execute_into
            from pigi_sapien.execution.plan_folder import PlanFolder

            (folder.staging / "execution").mkdir()
            executed = execute_into(PlanFolder.read(folder.staging), folder.staging / "execution", gif=options.gif)
        folder.commit()
    return 0 if result.plan is not None and executed else 1


def cmd_prepare(args: argparse.Namespace) -> int:
    from pigi_sapien.robot.fetch import fetch_files

    files = fetch_files()
    print(f"Fetch planning files ready: {files.planning_urdf.parent}")
    return 0


def cmd_assets(args: argparse.Namespace) -> int:
    from pigi_sapien.assets.catalog import load_catalog

    if args.action == "generate":
        root = Path(args.root) if args.root is not None else PARTNET_ASSETS_DIR
        with OutputFolder.open(root, "assets generate", "--root") as folder:
            from pigi_sapien.assets.generate import generate_all

            catalog = generate_all(folder.staging)
            folder.commit()
        print(f"generated {len(catalog['models'])} models into {folder.path}")  # type: ignore[arg-type]
        return 0
    if args.action == "check":
        return _check_assets(args)
    if args.root is not None and not args.root.strip():
        raise PigiError("--root is empty")
    root = Path(args.root).expanduser().absolute() if args.root is not None else PARTNET_ASSETS_DIR
    for entry in load_catalog(root):
        print(f"{entry.key:40s} {entry.kind:8s} {entry.name:10s} {entry.split}")
    return 0


def _check_assets(args: argparse.Namespace) -> int:
    """`pigi assets check ROOT [MODEL...]`: every model named (or all) is checked; exit 1 if one cannot be
    planned with."""
    import dataclasses
    import json

    from pigi_sapien.assets.catalog import find_entry, load_catalog
    from pigi_sapien.motion.model_check import check_model, format_report

    if not args.root.strip():
        raise PigiError("ROOT is empty")
    root = Path(args.root).expanduser().absolute()
    entries = [find_entry(root, key) for key in args.models] if args.models else list(load_catalog(root))
    if not entries:
        raise PigiError(f"{root}: no models of the kinds pigi uses")
    reports = []
    for entry in entries:
        report = check_model(entry)
        reports.append(report)
        if not args.json:
            print(format_report(report), flush=True)
    if args.json:
        print(json.dumps([dataclasses.asdict(r) for r in reports], indent=1))
    else:
        fine = sum(r.plannable for r in reports)
        print(f"{fine} of {len(reports)} models can be planned with")
    return 0 if all(r.plannable for r in reports) else 1
