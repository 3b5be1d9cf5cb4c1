"""Run an experiment's jobs, one job per run, with a progress bar: in this process, in a pool of
local processes or on a Dask cluster (``--executor``).

A job is a picklable top-level function and its argument (a dataclass or tuple); each job
carries its own seed, so results do not depend on where the jobs run. Results come back in the
order of the jobs. What the jobs share (``payload.Payload``) reaches each worker once and is the
function's second argument.

Where the runs go, a :class:`Pool` (``open_pool``):

- ``local``: this process, one run after the other;
- ``processes`` (the default): ``workers`` processes started with the "spawn" method (OpenCV's
  thread pool does not survive a fork), the payload their initializer's argument; with one
  worker (or one job) everything runs in this process;
- ``dask://HOST:PORT``: the workers of a Dask scheduler (``dask_cluster``, the ``dask`` extra).

Each gives :func:`run_jobs` a ``concurrent.futures`` executor: it submits the jobs, counts the
finished ones on the progress bar and, at the first failure or Ctrl-C, cancels the rest. A
worker keeps OpenCV to one thread (the workers already fill the cores) and runs one job at a
time: py_trees' blackboard is global to a process, so a Dask worker with several threads runs
its jobs one after the other.
"""

from __future__ import annotations

import argparse
import os
import threading
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from contextlib import AbstractContextManager, contextmanager
from multiprocessing import get_context
from typing import Any, TypeVar

import cv2

from vtm_bt.errors import VtmError
from vtm_bt.progress import Progress

Job = TypeVar("Job")
DASK = "dask://"
EXECUTORS = ("local", "processes", f"{DASK}HOST:PORT")


class ExecutorError(VtmError):
    """The runs cannot go where ``--executor`` says: Dask is not installed, no scheduler
    answers, it has no workers, or its workers lack vtm-bt."""


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


def scheduler_address(executor: str) -> str | None:
    """The Dask scheduler ("tcp://HOST:PORT") of a "dask://HOST:PORT" executor, else None."""
    host, _, port = executor.removeprefix(DASK).rpartition(":")
    return f"tcp://{host}:{port}" if executor.startswith(DASK) and host and port.isdigit() \
        else None


def parse_executor(text: str) -> str:
    """A command-line ``--executor``: "local", "processes" or "dask://HOST:PORT"."""
    if text in EXECUTORS[:2] or scheduler_address(text):
        return text
    raise argparse.ArgumentTypeError(f"{', '.join(EXECUTORS[:2])} or {EXECUTORS[2]}, "
                                     f"not {text!r}")


class Pool(ABC):
    """Where an experiment's runs go, open from its first batch of jobs to its last."""

    @abstractmethod
    def executor(self, shared: Any, jobs: int) -> AbstractContextManager[tuple[Executor, Any]]:
        """A ``concurrent.futures`` executor for a batch of ``jobs`` jobs, and what stands for
        ``shared`` in their arguments (``_run`` turns it back into the value on the worker)."""

    def close(self) -> None:  # noqa: B027 - only the Dask pool holds something
        """Let go of the workers."""


class _InProcess(Executor):
    """Runs every call as it is submitted, in this process (Ctrl-C interrupts it at once)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:
            future.set_exception(exc)
        return future


class LocalPool(Pool):
    """``local``: this process."""

    @contextmanager
    def executor(self, shared: Any, jobs: int) -> Iterator[tuple[Executor, Any]]:
        yield _InProcess(), shared


class _FromInitializer:
    """Stands, in a job's arguments, for the value the pool worker got from its initializer."""


_worker_shared: Any = None
_ONE_JOB_AT_A_TIME = threading.RLock()


def _init_worker(shared: Any) -> None:
    global _worker_shared
    _worker_shared = shared
    cv2.setNumThreads(1)


class ProcessPool(Pool):
    """``processes``: a pool of ``workers`` local processes (None: one per core), one per job
    at most, started anew for every batch; one worker is this process."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = default_workers() if workers is None else max(workers, 1)

    @contextmanager
    def executor(self, shared: Any, jobs: int) -> Iterator[tuple[Executor, Any]]:
        workers = min(self.workers, max(jobs, 1))
        if workers <= 1:
            yield _InProcess(), shared
            return
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn"),
                                 initializer=_init_worker, initargs=(shared,)) as pool:
            yield pool, _FromInitializer()


@contextmanager
def open_pool(executor: str | Pool = "processes", workers: int | None = None) -> Iterator[Pool]:
    """The pool an ``--executor`` names, closed on leaving (a Pool given is passed through).

    Args:
        executor: "local", "processes", "dask://HOST:PORT" or an open Pool.
        workers: processes of "processes" (None: one per core).

    Raises:
        ValueError: an unknown executor.
        ExecutorError: no Dask scheduler answers, its workers lack vtm-bt, or Dask is not
            installed here.
    """
    if isinstance(executor, Pool):
        yield executor
        return
    if executor == "local":
        pool: Pool = LocalPool()
    elif executor == "processes":
        pool = ProcessPool(workers)
    elif (address := scheduler_address(executor)) is not None:
        try:
            from vtm_bt.experiments.dask_cluster import DaskPool
        except ImportError:
            raise ExecutorError(f"--executor {executor} needs Dask: pip install "
                                "'vtm-bt[dask]'") from None
        pool = DaskPool(address)
    else:
        raise ValueError(f"executor must be {', '.join(EXECUTORS)}, not {executor!r}")
    try:
        yield pool
    finally:
        pool.close()


def _run(fn: Callable[..., Any], job: Any, shared: Any) -> Any:
    """``fn(job)``, or ``fn(job, shared)`` when something is shared, one job at a time."""
    if isinstance(shared, _FromInitializer):
        shared = _worker_shared
    with _ONE_JOB_AT_A_TIME:
        return fn(job) if shared is None else fn(job, shared)


def run_jobs(fn: Callable[..., Any], jobs: Sequence[Job], workers: int | None = None,
             label: str = "runs", quiet: bool = False, *, executor: str | Pool = "processes",
             shared: Any = None) -> list[Any]:
    """``[fn(job) for job in jobs]`` (``fn(job, shared)`` with ``shared``), spread over a pool.

    Args:
        fn: a top-level (picklable) function of one job (and of the shared value).
        jobs: the jobs, each picklable.
        workers: processes of the "processes" executor; None uses every core.
        label: the progress bar's label.
        quiet: no progress bar even on a terminal (by default it is drawn on a terminal only).
        executor: where the jobs run (``open_pool``).
        shared: what every job needs (a ``payload.Payload``), sent to each worker once.

    Returns:
        The results, in the order of ``jobs``.

    Raises:
        Whatever a job raised, or KeyboardInterrupt (the jobs not yet done are cancelled).
    """
    progress = Progress(len(jobs), label, enabled=False if quiet else None)
    try:
        with open_pool(executor, workers) as pool, \
                pool.executor(shared, len(jobs)) as (runner, handle):
            futures: list[Future] = []
            pending: set[Future] = set()
            try:
                for job in jobs:
                    futures.append(runner.submit(_run, fn, job, handle))
                    pending.add(futures[-1])
                    if futures[-1].done():  # in this process, each job runs as it is submitted
                        pending = _count_done(pending, progress, timeout=0)
                while pending:
                    pending = _count_done(pending, progress)
            except BaseException:
                for future in futures:
                    future.cancel()
                raise
            return [future.result() for future in futures]
    finally:
        progress.close()


def _count_done(pending: set[Future], progress: Progress,
                timeout: float | None = None) -> set[Future]:
    """Advance the bar by the finished futures (waiting up to ``timeout`` seconds for one);
    the unfinished ones. Raises the exception of a failed one."""
    done, pending = wait(pending, timeout, FIRST_COMPLETED)
    for future in done:
        if future.exception() is not None:
            raise future.exception()  # type: ignore[misc]
        progress.advance()
    return pending
