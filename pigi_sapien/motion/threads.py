"""Refinement's linear algebra runs single-threaded.

Refinement inverts and multiplies 4 x 4 transforms, where OpenBLAS's worker threads only cost: with two
labelling workers on two cores, each with OpenBLAS's default of one thread per core, numpy's 4 x 4 inverse
took 4 ms instead of 9 µs (its threads wait for a core the other worker holds). One thread computes the same
numbers (checked bitwise on 3000 inverses and SVDs); PyTorch's threads are set apart (`learning/train.py`).
"""

from functools import lru_cache

from threadpoolctl import threadpool_limits


@lru_cache(maxsize=1)
def single_threaded_blas() -> threadpool_limits:
    """Limit the BLAS libraries loaded in this process to one thread, once (the limit lasts while the
    returned object lives: the cache keeps it)."""
    return threadpool_limits(limits=1, user_api="blas")
