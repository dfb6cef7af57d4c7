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

import contextlib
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


def _worker_main(connection: Any, factory: type[Worker], args: tuple[Any, ...]) -> None:
    """A local worker process: make the worker, then do each (index, item) the parent sends until None."""
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    try:
        worker = factory(*args)
        while (job := connection.recv()) is not None:
            index, item = job
            try:
                outcome: tuple[str, int, Any] = ("done", index, worker.run(item))
            except Exception as exc:  # the parent raises it, as the item's result
                outcome = ("failed", index, exc)
            _release_memory()
            connection.send(outcome)
    except (EOFError, OSError, KeyboardInterrupt):  # the parent is gone or stopping us
        pass


def _release_memory() -> None:
    """Hand freed heap back to the kernel after an item: a large transient (a long search) would otherwise
    stay in the worker's resident memory for the rest of the run."""
    gc.collect()
    with contextlib.suppress(OSError, AttributeError):  # not glibc
        ctypes.CDLL(None).malloc_trim(0)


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


# A worker that dies (killed by the kernel for memory, a crash in native code) takes its item with it:
# each worker has its own pipe, so the item it had is known and goes to a new worker, at most this many
# times in a run before the run stops with one line (multiprocessing's pool would wait for it forever,
# and could not be stopped either: a worker killed inside its queue leaves the queue's lock held).
RESTARTS = 2


class WorkerDied(PigiError):
    """A worker process died more often than `RESTARTS` allows."""


def _local(
    factory: type[Worker], args: tuple[Any, ...], items: Sequence[Any], workers: int, ordered: bool
) -> Iterator[Any]:
    import multiprocessing
    from multiprocessing.connection import wait

    context = multiprocessing.get_context("spawn")
    todo = list(enumerate(items))[::-1]  # popped from the end: in item order
    busy: dict[Any, tuple[Any, tuple[int, Any] | None]] = {}  # process sentinel -> (its pipe, its job)
    processes: dict[Any, Any] = {}  # process sentinel -> process
    finished: dict[int, Any] = {}  # ordered: results waiting for an earlier item
    following = 0  # ordered: the next index to yield
    deaths: list[str] = []

    def start() -> None:
        # Not cut by a signal: a child spawned but not yet handed its start-up data, or not yet registered
        # for the shutdown below, would be left to read a closed pipe and print a traceback after pigi's line.
        with signals_deferred():
            mine, theirs = context.Pipe()
            process = context.Process(target=_worker_main, args=(theirs, factory, args), daemon=True)
            process.start()
            theirs.close()
            processes[process.sentinel] = process
            busy[process.sentinel] = (mine, None)

    def hand_out(sentinel: Any) -> None:
        pipe, _ = busy[sentinel]
        job = todo.pop() if todo else None
        busy[sentinel] = (pipe, job)
        if job is not None:
            pipe.send(job)

    try:
        for _ in range(min(workers, len(items))):
            start()
        for sentinel in list(busy):
            hand_out(sentinel)
        while any(job is not None for _, job in busy.values()):
            ready = wait([pipe for pipe, job in busy.values() if job is not None] + list(busy))
            for sentinel, (pipe, job) in list(busy.items()):
                if job is None:
                    continue
                received = None
                if pipe in ready and pipe.poll():
                    with contextlib.suppress(EOFError, OSError):  # none: its end closed, it died
                        received = pipe.recv()
                if received is not None:
                    status, index, outcome = received
                    if status == "failed":
                        raise outcome
                    hand_out(sentinel)
                    if not ordered:
                        yield outcome
                        continue
                    finished[index] = outcome
                    while following in finished:
                        yield finished.pop(following)
                        following += 1
                elif sentinel in ready or pipe in ready:  # it died with its job: the job goes to a new worker
                    processes[sentinel].join()
                    deaths.append(_exit_name(processes[sentinel].exitcode))
                    if len(deaths) > RESTARTS:
                        raise WorkerDied(
                            f"a worker process died {len(deaths)} times ({', '.join(deaths)}; out of memory?); "
                            f"{len(todo) + sum(j is not None for _, j in busy.values())} items were not done: "
                            "what finished is kept, so the same command resumes"
                        )
                    log.warning("a worker process died (%s); a new one takes its item", deaths[-1])
                    pipe.close()
                    del busy[sentinel], processes[sentinel]
                    todo.append(job)
                    start()
                    hand_out(next(reversed(busy)))
    finally:
        # Stop every worker now (each would also die with pigi), closing the pipes: no semaphores or
        # queues are left for multiprocessing's resource tracker to warn about after pigi's last line.
        with signals_deferred():  # a second Ctrl-C does not cut the shutdown short
            for pipe, _ in busy.values():
                with contextlib.suppress(OSError):
                    pipe.send(None)
                pipe.close()
            for process in processes.values():
                process.join(timeout=1.0)
                if process.is_alive():
                    process.kill()
                    process.join()


def _exit_name(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit status {code}"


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
