"""What ranking rules could gain, replayed on the committed test sets with a model's recorded scores: the
rules `planning.scorers.select` offers, and bounds that use what no planner knows (each skeleton's true
refinement cost, its true label), so that a ranking idea can be judged against its ceiling before a model
is trained for it (issue 31).

    .venv/bin/python scripts/ranking_bounds.py eval/results/replay [--model checkpoints/all/piginet.pt] \
        [--costs outputs/cost2/two_fridge_in/piginet.pt]

The folder is a `pigi eval` replay run; its per-problem files keep every model's probabilities and a cost
head's expected costs. `--model` picks the probabilities (default: each set's task model); `--costs` adds the
rule "p / predicted cost" with that model's costs (`--costs task`: those of the model giving the
probabilities; a problem whose record lacks them is left out of every column, so that the columns compare
the same problems), and the same with the probability corrected for the training's class weight
("corrected p": trained with pos_weight w, the model's estimate of the unweighted probability is
p / (p + w (1 - p)), which is what the p / c rule assumes p to be). Seconds are the recorded refinement seconds, as in
replay mode (`pigi_sapien/eval/replay.py`, with its bias); means over the problems with a feasible skeleton.
"""

import argparse
import json
import statistics
from collections import defaultdict
from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path

from pigi_sapien.config.registry import TASK_SETS, base_task
from pigi_sapien.data.store import open_dataset
from pigi_sapien.eval.replay import ProblemEffort, ReplayOutcome, replay_order
from pigi_sapien.learning.checkpoint import load_checkpoint
from pigi_sapien.planning.scorers import select

Rule = Callable[[ProblemEffort, list[float], list[int], list[float]], list[int]]  # effort, p, samples, costs -> order


def _lengths(e: ProblemEffort) -> list[float]:
    return [float(s.length) for s in e.skeletons]


RULES: dict[str, Rule] = {
    "baseline": lambda e, p, n, c: list(range(len(e.skeletons))),
    "p (paper)": lambda e, p, n, c: select(p, "paper"),
    "p / length": lambda e, p, n, c: select(p, "cost", _lengths(e)),
    # Bounds: a perfect cost model (the recorded samples, or seconds) with the model's p; a perfect
    # classifier with length as cost (the first-feasible oracle, as Baseline's order).
    "p / true samples": lambda e, p, n, c: select(p, "cost", [x + 1.0 for x in n]),
    "p / true seconds": lambda e, p, n, c: select(p, "cost", [s.seconds + 0.01 for s in e.skeletons]),
    "true p / length": lambda e, p, n, c: select([float(s.feasible) for s in e.skeletons], "cost", _lengths(e)),
}
PREDICTED = "p / predicted cost"
CORRECTED = "corrected p / predicted cost"


def corrected(p: Sequence[float], pos_weight: float) -> list[float]:
    """The unweighted probability a model trained with BCE's pos_weight w estimates from its score p."""
    return [x / (x + pos_weight * (1.0 - x)) for x in p]


@cache
def _pos_weight(model: str) -> float:
    return float(load_checkpoint(Path(model)).info.get("pos_weight", 1.0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path, help="a pigi eval replay folder")
    parser.add_argument("--model", default=None, help="the model whose probabilities to use (default: the task's)")
    parser.add_argument(
        "--costs", default=None, help="a cost-head model whose recorded costs to rank by too ('task': the --model one)"
    )
    args = parser.parse_args()
    if args.costs:
        RULES[PREDICTED] = lambda e, p, n, c: select(p, "cost", c)
    per_set: dict[str, dict[str, list[ReplayOutcome]]] = defaultdict(lambda: defaultdict(list))
    for set_dir in sorted((args.folder / "problems").iterdir()):
        name = set_dir.name
        folder = open_dataset(TASK_SETS[name].test_set)
        model = args.model or f"checkpoints/{base_task(TASK_SETS[name].task)}/piginet.pt"
        for path in sorted(set_dir.glob("*.json")):
            record = folder.read(int(path.stem))
            effort = ProblemEffort.of(record)
            if not effort.solvable:
                continue
            data = json.loads(path.read_text())
            p = data["probabilities"][model]
            cost_model = model if args.costs == "task" else args.costs
            costs = data.get("costs", {}).get(cost_model, []) if args.costs else _lengths(effort)
            if not costs:
                continue
            samples = [label.samples for label in record.labels]
            for rule, order in RULES.items():
                per_set[name][rule].append(replay_order(effort, order(effort, p, samples, costs)))
            if args.costs:
                q = corrected(p, _pos_weight(model))
                per_set[name][CORRECTED].append(replay_order(effort, select(q, "cost", costs)))
    _table(per_set)


def _table(per_set: dict[str, dict[str, list[ReplayOutcome]]]) -> None:
    names = list(next(iter(per_set.values())))
    print(f"{'test set':30s}" + "".join(f"{n:>18s}" for n in names))
    pooled: dict[str, list[ReplayOutcome]] = defaultdict(list)
    for name, rules in per_set.items():
        base = _mean([o.seconds for o in rules["baseline"]])
        print(f"{name:30s}" + "".join(f"{_mean([o.seconds for o in rules[n]]) / base:17.2f}x" for n in names))
        for n in names:
            pooled[n] += rules[n]
    base = _mean([o.seconds for o in pooled["baseline"]])
    first = _mean([o.seconds for o in pooled["true p / length"]])
    means = {n: _mean([o.seconds for o in pooled[n]]) for n in names}
    print(f"{'all: mean s':30s}" + "".join(f"{means[n]:18.2f}" for n in names))
    print(f"{'all: / Baseline':30s}" + "".join(f"{means[n] / base:17.2f}x" for n in names))
    print(f"{'all: / first-feasible oracle':30s}" + "".join(f"{means[n] / first:17.2f}x" for n in names))
    lengths = {n: _mean([o.plan_length or 0 for o in pooled[n]]) for n in names}
    print(f"{'all: plan length':30s}" + "".join(f"{lengths[n]:18.2f}" for n in names))


def _mean(values: Sequence[float]) -> float:
    return statistics.mean(values) if values else float("nan")


if __name__ == "__main__":
    main()
