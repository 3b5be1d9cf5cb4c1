"""``--executor dask://HOST:PORT``: an experiment's runs on the workers of a Dask scheduler.

The runs go through the client's ``concurrent.futures`` executor (``Client.get_executor``), so
``parallel.run_jobs`` runs the same loop as for local processes. Each batch's payload is
scattered to every worker (``Client.scatter(broadcast=True)``) and each job names it, so a worker
receives it once, from the client or from a peer (a restarted worker too). Dask runs the runs of
a worker that died again on another (a run whose workers died more than
``distributed.scheduler.allowed-failures`` times, 3 by default, fails with ``KilledWorker``).
Leaving a batch early (a failed run, Ctrl-C) cancels its outstanding runs on the cluster.

A worker needs vtm-bt (the same version) and ``dask[distributed]`` installed, nothing else;
:class:`OneOpenCVThread` keeps OpenCV to one thread on every worker, joining ones too.
"""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import Executor
from contextlib import contextmanager
from typing import Any

import cv2
from distributed import Client, WorkerPlugin

from vtm_bt import __version__
from vtm_bt.experiments.parallel import ExecutorError, Pool

CONNECT_TIMEOUT = 5.0
"""Seconds to wait for the scheduler to answer."""
WORKERS_TIMEOUT = 60.0
"""Seconds to wait for a first worker when the scheduler has none."""


class OneOpenCVThread(WorkerPlugin):
    """Keeps OpenCV to one thread on a worker: the workers already fill the cores."""

    name = "vtm-bt-one-opencv-thread"
    idempotent = True

    def setup(self, worker: Any) -> None:
        cv2.setNumThreads(1)


def worker_version() -> str:
    """The vtm-bt version a worker has (run there: on a worker without vtm-bt this function
    cannot even be unpickled)."""
    return __version__


class DaskPool(Pool):
    """The workers of the Dask scheduler at ``address`` ("tcp://HOST:PORT").

    Raises:
        ExecutorError: the scheduler does not answer within ``CONNECT_TIMEOUT`` seconds, or a
            worker has no vtm-bt or another version.
    """

    def __init__(self, address: str) -> None:
        self.address = address
        try:
            self.client = Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError):
            raise ExecutorError(f"no Dask scheduler answered at {address} within "
                                f"{CONNECT_TIMEOUT:g} s (start one with `dask scheduler`)"
                                ) from None
        try:
            self._check_workers()
            self.client.register_plugin(OneOpenCVThread())
        except BaseException:
            self.client.close()
            raise

    def _check_workers(self) -> None:
        versions = self.client.run(worker_version, on_error="return")
        wrong = sorted(w for w, v in versions.items() if v != __version__)
        if wrong:
            raise ExecutorError(f"{len(wrong)} of the {len(versions)} Dask workers of "
                                f"{self.address} lack vtm-bt {__version__} ({', '.join(wrong)}): "
                                f"every worker needs the version this client runs")

    @contextmanager
    def executor(self, shared: Any, jobs: int) -> Iterator[tuple[Executor, Any]]:
        handle = None
        if shared is not None:
            try:
                handle = self.client.scatter(shared, broadcast=True, hash=False,
                                             timeout=WORKERS_TIMEOUT)
            except TimeoutError:
                raise ExecutorError(f"the Dask scheduler at {self.address} has no workers "
                                    f"(start them with `dask worker {self.address} "
                                    f"--nthreads 1`)") from None
        runner = self.client.get_executor(pure=False)
        try:
            yield runner, handle
        finally:
            runner.shutdown(wait=False)  # cancels the runs still queued or running
            if handle is not None:
                handle.release()

    def close(self) -> None:
        self.client.close()
