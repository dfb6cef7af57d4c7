"""One job runner for `pigi generate`, `pigi eval` and the benchmark scripts: items handed to long-lived
workers, on local processes or on a Ray cluster, results yielded as they arrive.

A worker is an object made once per process (or Ray actor) from picklable arguments, so what is slow to
load (SAPIEN, the renderer, torch, a checkpoint) loads once per worker, not once per item; `run(item)`
does one item. Only the caller writes results, so the order in which workers finish never reaches a file.

    for result in run_jobs(Labeller, (config_data, settings), seeds, workers=2):
        store(result)

The local pool uses spawn (SAPIEN and torch are not fork-safe), ignores Ctrl-C in the workers (the parent
handles it) and ties each worker's life to the parent's; on any exit the pool is stopped and freed.
"""

import ctypes
import gc
import logging
import os
import signal
import socket
from collections.abc import Iterator, Sequence
from typing import Any, Literal, Protocol, TypeVar

from pigi_sapien.errors import PigiError
from pigi_sapien.signals import signals_deferred

log = logging.getLogger(__name__)
Backend = Literal["local", "ray"]
BACKENDS: tuple[Backend, ...] = ("local", "ray")
Item = TypeVar("Item")
Result = TypeVar("Result")


class Worker(Protocol):
    def run(self, item: Any) -> Any: ...


_worker: Worker | None = None


def _init_local(factory: type[Worker], args: tuple[Any, ...]) -> None:
    global _worker
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    _worker = factory(*args)


def _run_local(item: Any) -> Any:
    assert _worker is not None
    return _worker.run(item)


def _die_with_parent() -> None:
    """Linux: the kernel kills this worker when the parent dies (kill -9 included), so none keeps running."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def run_jobs(
    factory: type[Worker],
    args: tuple[Any, ...],
    items: Sequence[Any],
    workers: int | None = None,
    backend: Backend = "local",
    address: str | None = None,
    ordered: bool = False,
) -> Iterator[Any]:
    """`factory(*args).run(item)` for every item, on `workers` processes (default one per core) or Ray
    actors (default one per CPU of the cluster). Results come as they finish (`ordered`: in item order).
    Nothing starts for no items. Close the iterator (or let it finish) to stop the workers."""
    if not items:
        return iter(())
    if backend == "local":
        return _local(factory, args, items, workers or cpu_count(), ordered)
    return _ray(factory, args, items, workers, address, ordered)


def _local(
    factory: type[Worker], args: tuple[Any, ...], items: Sequence[Any], workers: int, ordered: bool
) -> Iterator[Any]:
    import multiprocessing

    context = multiprocessing.get_context("spawn")
    pool = context.Pool(min(workers, len(items)), _init_local, (factory, args), maxtasksperchild=None)
    results = (pool.imap if ordered else pool.imap_unordered)(_run_local, items)
    try:
        while True:  # not `yield from` / `for`: their iterator would stay referenced until after `finally`
            try:
                outcome = next(results)
            except StopIteration:
                return
            yield outcome
    except BaseException as exc:
        # A Ctrl-C raised inside the pool's iterator holds its frame (in the traceback, and in the IndexError
        # it interrupted, as __context__), and so the pool: drop both, so that the pool is freed below.
        exc.__traceback__ = None
        exc.__context__ = None
        raise
    finally:
        # Stop the workers and free the pool's queues now, so that their semaphores are released before
        # pigi exits (pigi leaves by os._exit on Ctrl-C; otherwise multiprocessing's resource tracker
        # warns about leaked semaphores after pigi's last line).
        with signals_deferred():  # a second Ctrl-C does not cut the pool's shutdown short
            pool.terminate()
            pool.join()
            del results, pool
            gc.collect()


def _ray(
    factory: type[Worker],
    args: tuple[Any, ...],
    items: Sequence[Any],
    workers: int | None,
    address: str | None,
    ordered: bool,
) -> Iterator[Any]:
    """One actor per worker, each with one CPU and warm caches."""
    import ray
    from ray.util import ActorPool

    if not ray.is_initialized():
        connect_ray(address, workers)
    try:
        available = int(ray.cluster_resources().get("CPU", 1))
        count = min(workers or available, available, len(items))
        actor = ray.remote(num_cpus=1)(factory)
        pool = ActorPool([actor.remote(*args) for _ in range(max(1, count))])
        mapped = pool.map if ordered else pool.map_unordered
        yield from mapped(lambda a, item: a.run.remote(item), list(items))
    finally:
        ray.shutdown()


def connect_ray(address: str | None, workers: int | None) -> None:
    """Start a local Ray (`workers` CPUs) or join the cluster at `address`; one line if that fails. The CLI
    calls it before the output folder is made, so a wrong address leaves nothing behind."""
    try:
        import ray
    except ImportError:
        raise PigiError("--backend ray needs the ray package (pip install 'ray==2.60.1')") from None
    if address and address != "auto":
        _reachable(address)  # ray.init retries an unreachable address for minutes
    try:
        if address:
            ray.init(address=address, logging_level=logging.WARNING)
        else:
            ray.init(num_cpus=workers or cpu_count(), include_dashboard=False, logging_level=logging.WARNING)
    except (ConnectionError, RuntimeError, ValueError, OSError) as exc:
        where = f"the Ray cluster at {address}" if address else "a local Ray"
        raise PigiError(f"--backend ray: cannot start or reach {where}: {' '.join(str(exc).split())}") from None


def _reachable(address: str) -> None:
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise PigiError(f"--address {address}: expected HOST:PORT of a Ray head node (or 'auto')")
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except OSError as exc:
        raise PigiError(f"--address {address}: no Ray head node answers there ({exc.strerror or exc})") from None


def cpu_count() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
