"""How PIGINet's sequences fill `max_tokens` on a dataset: initial tokens per problem, plan lengths, and
how many initial tokens the cut loses, with the settings of old and new defaults side by side.

    .venv/bin/python scripts/token_counts.py datasets/two_fridge_in/train [--max-tokens 32]
"""

import argparse
import statistics

from pigi_sapien.data.training_set import load_training_problems
from pigi_sapien.learning.settings import PARENT_PREDICATES, ModelSettings
from pigi_sapien.learning.tokens import context_tokens, init_room


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("datasets", nargs="+")
    parser.add_argument("--max-tokens", type=int, default=ModelSettings().max_tokens)
    args = parser.parse_args()
    kept = ModelSettings(max_tokens=args.max_tokens)
    without = tuple(p for p in kept.dropped_predicates if p not in PARENT_PREDICATES)
    variants = {"parent predicates kept": ModelSettings(max_tokens=args.max_tokens, dropped_predicates=without)}
    variants["parent predicates left out (default)"] = kept
    for path in args.datasets:
        problems, _ = load_training_problems([path], 1, images=False, progress=False)
        lengths = [len(s) for p in problems for s in p.skeletons]
        print(f"{path}: {len(problems)} problems, plan length median {statistics.median(lengths)}, max {max(lengths)}")
        for name, settings in variants.items():
            lost, total, cut = 0, 0, 0
            counts = []
            for p in problems:
                goal, init = context_tokens(p.inputs.problem, settings)
                counts.append(len(init))
                for s in p.skeletons:
                    dropped = max(len(init) - init_room(len(s), len(goal), settings), 0)
                    lost, total, cut = lost + dropped, total + len(init), cut + (dropped > 0)
            print(
                f"  {name}: initial tokens median {statistics.median(counts)}, max {max(counts)}; "
                f"{cut / len(lengths):.0%} of sequences cut, {lost / total:.1%} of initial tokens lost"
            )


if __name__ == "__main__":
    main()
