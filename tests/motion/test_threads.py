"""Refinement limits numpy's BLAS to one thread, and one thread computes the same numbers."""

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

from pigi_sapien.motion.threads import single_threaded_blas


def _transforms(n: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    out = np.tile(np.eye(4), (n, 1, 1))
    for m in out:
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        m[:3, :3], m[:3, 3] = q, rng.normal(size=3)
    return out


def test_blas_runs_single_threaded_with_the_same_results() -> None:
    transforms = _transforms(200)
    with threadpool_limits(limits=2, user_api="blas"):
        threaded = [np.linalg.inv(m) for m in transforms]
    single_threaded_blas()
    assert all(pool["num_threads"] == 1 for pool in threadpool_info() if pool["user_api"] == "blas")
    assert all(np.array_equal(np.linalg.inv(m), t) for m, t in zip(transforms, threaded, strict=True))
