"""`pigi execute PLAN_DIR`: a solved plan executed under physics; `pigi plan --execute` runs it after planning."""

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING

from pigi_sapien.storage import OutputFolder, check_target

if TYPE_CHECKING:
    from pigi_sapien.execution.plan_folder import PlanFolder


def cmd_execute(args: argparse.Namespace) -> int:
    from pigi_sapien.execution.plan_folder import PlanFolder

    folder = PlanFolder.read(Path(args.plan_dir))  # a folder that is not a solved plan fails here, in one line
    out = Path(args.out) if args.out is not None else folder.path / "execution"
    check_target(out)
    with OutputFolder.open(out, "execute") as staged:
        success = execute_into(folder, staged.staging, gif=not args.no_gif)
        staged.commit()
    print(f"wrote {staged.path}: execution.json" + ("" if args.no_gif else ", execution.gif"))
    return 0 if success else 1


def execute_into(folder: "PlanFolder", out: Path, gif: bool) -> bool:
    """Execute the plan, write execution.json (and execution.gif) into `out`, print the outcome."""
    from pigi_sapien.execution.execute import execute_plan

    report = execute_plan(folder, gif=out / "execution.gif" if gif else None)
    (out / "execution.json").write_text(json.dumps(report.to_json(), indent=1) + "\n")
    verdict = "succeeded" if report.success else "failed"
    seconds = f"{report.simulated_seconds:.1f} s simulated in {report.wall_seconds:.1f} s"
    print(f"execution {verdict} ({seconds}): {report.goal}")
    failure = report.failure
    if failure is not None:
        where = f"segment {failure['segment']} ({failure['kind']})" if failure["segment"] is not None else "at the end"
        print(f"  first failure {where}: {failure['cause']}")
    tracking = ", ".join(f"{g} {v:.3f}" for g, v in report.tracking.items())
    print(f"  largest tracking error: {tracking}; base sideways up to {report.sideways_speed:.2f} m/s")
    if report.food_offset is not None:
        print(f"  the food ends {report.food_offset * 100:.1f} cm from where the plan put it")
    for contact in report.unexpected_contacts:
        print(
            f"  unexpected contact: {contact['robot_link']} with {contact['obstacle']} in segment "
            f"{contact['segment']} ({contact['kind']}), up to {contact['impulse']:.3f} N s"
        )
    return report.success
