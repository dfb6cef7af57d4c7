"""Continuous values as vectors, as the paper builds them: the one-hot of the value's type concatenated
with its numbers, zero-padded so that each type has slots of its own.

    pose  (x, y, z, qw, qx, qy, qz)        -> [1 0 0 | x y z qw qx qy qz | 0 0 0 0 | 0 0 0 0]
    angle (angle, lower, upper, closed)     -> [0 1 0 | 0 ... 0 | angle lower upper closed | 0 0 0 0]
    conf  (x, y, yaw, torso)                -> [0 0 1 | 0 ... 0 | 0 0 0 0 | x y yaw torso]

Free `?` parameters have no numbers: the model gives each kind (q, g, t, a, p) a learned embedding.
"""

import numpy as np

from pigi_sapien.learning.tokens import KNOWN_KINDS, VALUE_KINDS

WIDTHS = {"p": 7, "a": 4, "q": 4}
_OFFSETS = {"p": 0, "a": 7, "q": 11}
TYPES = tuple(KNOWN_KINDS)  # p, a, q
VECTOR_SIZE = len(TYPES) + sum(WIDTHS.values())


def value_vector(kind: str, numbers: tuple[float, ...]) -> np.ndarray:
    if kind not in WIDTHS:
        raise ValueError(f"no numbers for a value of kind {kind!r}")
    if len(numbers) != WIDTHS[kind]:
        raise ValueError(f"a {KNOWN_KINDS[kind]} has {WIDTHS[kind]} numbers, got {len(numbers)}")
    out = np.zeros(VECTOR_SIZE, np.float32)
    out[TYPES.index(kind)] = 1.0
    start = len(TYPES) + _OFFSETS[kind]
    out[start : start + len(numbers)] = numbers
    return out


def free_index(kind: str) -> int:
    return VALUE_KINDS.index(kind)
