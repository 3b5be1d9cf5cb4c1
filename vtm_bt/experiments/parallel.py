"""Run an experiment's jobs in parallel processes, one job per run, with a progress bar.

A job is a picklable top-level function and its argument (a dataclass or tuple); each job
carries its own seed, so results do not depend on how jobs are spread over the workers. Results
come back in the order of the jobs. The workers are started with the "spawn" method (OpenCV's
thread pool does not survive a fork) and each keeps OpenCV to one thread, since the processes
already fill the cores. With one worker (or one job) everything runs in this process.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context
from typing import Any, TypeVar

import cv2

from vtm_bt.progress import Progress

Job = TypeVar("Job")


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


def _init_worker() -> None:
    cv2.setNumThreads(1)


def run_jobs(fn: Callable[[Job], Any], jobs: Sequence[Job], workers: int | None = None,
             label: str = "runs", quiet: bool = False) -> list[Any]:
    """``[fn(job) for job in jobs]``, spread over ``workers`` processes.

    Args:
        fn: a top-level (picklable) function of one job.
        jobs: the jobs, each picklable.
        workers: processes to use; None uses every core; at most one per job.
        label: the progress bar's label.
        quiet: no progress bar even on a terminal (by default it is drawn on a terminal only).

    Returns:
        The results, in the order of ``jobs``.

    Raises:
        Whatever a job raised (the jobs not yet started are cancelled).
    """
    workers = min(default_workers() if workers is None else max(workers, 1), max(len(jobs), 1))
    progress = Progress(len(jobs), label, enabled=False if quiet else None)
    try:
        if workers <= 1:
            results = []
            for job in jobs:
                results.append(fn(job))
                progress.advance()
            return results
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn"),
                                 initializer=_init_worker) as pool:
            futures = [pool.submit(fn, job) for job in jobs]
            pending = set(futures)
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    if future.exception() is not None:
                        for other in pending:
                            other.cancel()
                        raise future.exception()
                    progress.advance()
            return [f.result() for f in futures]
    finally:
        progress.close()
