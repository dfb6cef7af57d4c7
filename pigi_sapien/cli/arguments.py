"""Argument types that refuse bad values at parse time, and a parser whose errors are one line."""

import argparse
import math
import sys
from collections.abc import Callable
from typing import NoReturn


class OneLineParser(argparse.ArgumentParser):
    """argparse prints the usage block and the error on separate lines; pigi prints one line, exit 2."""

    def error(self, message: str) -> NoReturn:
        text = " ".join(message.split())
        sys.stderr.write(f"{self.prog}: error: {text} (usage: {self.prog} --help)\n")
        sys.exit(2)


# What the tool supports, in one place: a seed is 32-bit (one problem folder name per seed, and the same
# seed gives the same scene on every machine); a count beyond these is a typo, not a plan (a million seeds
# would be 2,000 core-days of labelling), and would otherwise end in a MemoryError or OverflowError.
MAX_SEED = 2**32 - 1
MAX_COUNT = 1_000_000  # problems, skeletons, samples
MAX_WORKERS = 1024
MAX_PLAN_LENGTH = 100
MAX_SECONDS = 10**7  # about 4 months


def bounded_int(minimum: int, maximum: int, low: str, why: str = "") -> Callable[[str], int]:
    """An integer from `minimum` to `maximum`; `low` says what a smaller one must be."""

    def parse(text: str) -> int:
        value = _int(text)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be {low}, got {text}")
        if value > maximum:
            raise argparse.ArgumentTypeError(f"must be at most {maximum}{why}, got {_short(text)}")
        return value

    return parse


# A sampler seed: numpy's generators take no negative seeds.
seed = bounded_int(0, MAX_SEED, "a non-negative integer", " (seeds are 32-bit)")
positive_int = bounded_int(1, MAX_COUNT, "at least 1")
worker_count = bounded_int(1, MAX_WORKERS, "at least 1")
plan_length = bounded_int(1, MAX_PLAN_LENGTH, "at least 1")


def positive_seconds(text: str) -> float:
    """A finite duration above zero (nan and inf are refused: they would silently mean 'never')."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds above 0, got {text}")
    if value > MAX_SECONDS:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_SECONDS} seconds, got {_short(text)}")
    return value


def _int(text: str) -> int:
    if len(text.strip()) > 40:  # int() of a 10**6-digit string takes seconds (and Python refuses > 4300 digits)
        raise argparse.ArgumentTypeError(f"must be an integer of at most 40 digits, got {_short(text)}")
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {_short(text)!r}") from None


def _short(text: str) -> str:
    return text if len(text) <= 24 else f"{text[:20]}... ({len(text)} characters)"
