"""Where ``vtm-bt experiment --executor`` runs the runs: this process, local processes or a Dask
cluster (a LocalCluster of two worker processes here). The cluster runs the same runs as this
process, the JSON and the figure byte for byte but the wall times; a worker killed in the middle
of a run has its runs run again; the progress bar counts the cluster's finished runs; Ctrl-C
cancels the outstanding runs; an unreachable scheduler is one error line."""

from __future__ import annotations

import io
import json
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from vtm_bt.cli import main
from vtm_bt.experiments import parallel
from vtm_bt.experiments.parallel import ExecutorError, open_pool, parse_executor, run_jobs
from vtm_bt.experiments.payload import pack, tree_files, unpack
from vtm_bt.progress import Progress
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import Texture

RUNS = 6
"""Runs of the small navigation experiment (the U maze, 3 steps a run: seconds each)."""


@pytest.fixture(scope="module")
def cluster() -> Iterator[Any]:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=":0") as local_cluster:
        yield local_cluster


def executor_of(cluster: Any) -> str:
    return "dask://" + cluster.scheduler_address.removeprefix("tcp://")


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> str:
    return str(tmp_path_factory.mktemp("maps"))


def navigation(executor: str, cache: str, out: Path) -> tuple[dict[str, Any], bytes]:
    """The quick navigation experiment's JSON and figure, its runs on ``executor``."""
    code = main(["experiment", "navigation", "--quick", "--runs", str(RUNS), "--cache", cache,
                 "--quiet", "--executor", executor, "--json", str(out / "r.json"),
                 "--plot", str(out / "r.png")])
    assert code == 0
    return json.loads((out / "r.json").read_text()), (out / "r.png").read_bytes()


def without_wall_times(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: without_wall_times(v) for k, v in value.items() if "wall" not in k}
    if isinstance(value, list):
        return [without_wall_times(v) for v in value]
    return value


@pytest.fixture(scope="module")
def in_process(cache: str, tmp_path_factory: pytest.TempPathFactory
               ) -> tuple[dict[str, Any], bytes]:
    return navigation("local", cache, tmp_path_factory.mktemp("local"))


def test_executor_option_names_local_processes_or_a_scheduler():
    assert [parse_executor(t) for t in ("local", "processes", "dask://10.0.0.5:8786")] == [
        "local", "processes", "dask://10.0.0.5:8786"]
    assert parallel.scheduler_address("dask://node1:8786") == "tcp://node1:8786"
    for bad in ("dask", "dask://node1", "dask://:8786", "tcp://node1:8786", "threads"):
        with pytest.raises(Exception, match="local, processes or dask://HOST:PORT"):
            parse_executor(bad)


def test_local_runs_here_in_order_and_stops_at_the_first_failure():
    ran: list[int] = []

    def factorial(n: int) -> int:
        ran.append(n)
        return math.factorial(n)

    assert run_jobs(factorial, [5, 3, 0], executor="local", quiet=True) == [120, 6, 1]
    ran.clear()
    with pytest.raises(ValueError):
        run_jobs(factorial, [2, -1, 3], executor="local", quiet=True)
    assert ran == [2, -1]  # nothing is submitted after a failure


def test_the_payload_carries_the_map_the_tree_its_subtrees_and_the_images(cache, tmp_path):
    from vtm_bt import shipped
    from vtm_bt.experiments.common import cached_map

    tree = shipped.path("trees", "navigate_with_retry")
    assert [p.name for p in tree_files(tree)] == ["navigate_with_retry.yaml", "localise.yaml"]
    shipped_world = load_world(shipped.path("worlds", "u_maze"))
    image = tmp_path / "poster.png"
    image.write_bytes(b"not really a PNG")
    wall = replace(shipped_world.walls[0], texture=Texture("image", path=image))
    world = replace(shipped_world, walls=(wall, *shipped_world.walls[1:]))
    map_file = cached_map("u_maze", "u6", "nao", "orb", cache, quiet=True)
    payload = pack(map_file, world, tree)
    assert payload == pack(map_file, world, tree)  # the same files, the same key
    assert payload != pack(map_file, shipped_world, tree)
    unpacked = unpack(payload)
    assert unpacked.tree is not None and unpacked.tree.read_bytes() == tree.read_bytes()
    assert unpacked.local(tree.parent / "localise.yaml").is_file()  # beside it, as on the client
    assert unpacked.index.taught.path == "u6" and unpack(payload) is unpacked  # once per process
    copy = unpacked.world(world).walls[0].texture.path
    assert copy == unpacked.local(image) != image and copy.read_bytes() == image.read_bytes()


def test_a_dask_cluster_runs_the_same_navigation_as_this_process(cluster, cache, in_process,
                                                                 tmp_path):
    result, figure = navigation(executor_of(cluster), cache, tmp_path)
    assert len(result["runs_detail"]) == RUNS
    assert without_wall_times(result) == without_wall_times(in_process[0])
    assert figure == in_process[1]


def test_a_worker_killed_mid_run_has_its_runs_run_again(cluster, cache, in_process, tmp_path):
    from distributed import Client

    with Client(cluster.scheduler_address) as watcher:
        pids = watcher.run(os.getpid)
        killed: dict[str, Any] = {}
        killer = threading.Thread(target=_kill_a_busy_worker, args=(watcher, pids, killed))
        killer.start()
        result, _ = navigation(executor_of(cluster), cache, tmp_path)
        killer.join()
        assert killed, "no worker was running a run long enough to be killed"
        # the scheduler took the run back from the dead worker, sent it again and it finished
        moves = [(start, finish) for _, start, finish, *_ in
                 cluster.scheduler.story(killed["key"])]
        lost = moves.index(("processing", "released"))
        assert ("processing", "memory") in moves[lost:]
        watcher.wait_for_workers(2, timeout=30)  # the nanny started a new worker
        assert killed["pid"] not in watcher.run(os.getpid).values()
    assert len(result["runs_detail"]) == RUNS
    assert without_wall_times(result) == without_wall_times(in_process[0])


def _kill_a_busy_worker(client: Any, pids: dict[str, int], killed: dict[str, Any]) -> None:
    """Kill the first worker seen running the same run for a second (SIGKILL: no goodbye)."""
    seen: dict[str, str] = {}
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        busy = {w: keys[0] for w, keys in client.processing().items() if keys}
        for worker, key in busy.items():
            if seen.get(worker) == key:
                os.kill(pids[worker], signal.SIGKILL)
                killed.update(worker=worker, pid=pids[worker], key=key)
                return
        seen = busy
        time.sleep(1.0)


def test_the_progress_bar_counts_the_runs_the_cluster_finished(cluster, monkeypatch):
    shown = io.StringIO()
    bars: list[Progress] = []

    def progress(total: int, label: str, enabled: bool | None = None) -> Progress:
        bars.append(Progress(total, label, stream=shown, enabled=True))
        return bars[-1]

    monkeypatch.setattr(parallel, "Progress", progress)
    assert run_jobs(math.factorial, [5, 3, 0, 4], label="on dask",
                    executor=executor_of(cluster)) == [120, 6, 1, 24]
    assert bars[0].done == 4 and "on dask" in shown.getvalue() and "4/4" in shown.getvalue()
    with pytest.raises(ValueError):
        run_jobs(math.factorial, [2, -1], executor=executor_of(cluster), quiet=True)


def test_ctrl_c_cancels_the_outstanding_runs(cluster):
    # Python's own Ctrl-C handler: another test of the suite may have left one of its own
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    sent: list[float] = []

    def interrupt_once_running() -> None:
        # Ctrl-C half a second after the scheduler holds the runs: a fixed delay from the
        # start raced the client's connection on a loaded machine
        deadline = time.monotonic() + 30.0
        while not cluster.scheduler.tasks and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(0.5)
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    try:
        threading.Thread(target=interrupt_once_running, daemon=True).start()
        with pytest.raises(KeyboardInterrupt):
            run_jobs(time.sleep, [2.0] * 10, executor=executor_of(cluster), quiet=True)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert sent and time.monotonic() - sent[0] < 5.0  # not the 10 s the runs take
    deadline = time.monotonic() + 10
    while cluster.scheduler.tasks and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not cluster.scheduler.tasks  # the scheduler holds none of them any more


def test_workers_without_this_vtm_bt_are_refused(cluster, monkeypatch):
    from vtm_bt.experiments import dask_cluster

    monkeypatch.setattr(dask_cluster, "__version__", "0.0.0-other")
    with pytest.raises(ExecutorError, match="2 of the 2 Dask workers .* lack vtm-bt 0.0.0"), \
            open_pool(executor_of(cluster)):
        pass


def test_a_scheduler_without_workers_is_an_error(monkeypatch):
    distributed = pytest.importorskip("distributed")
    from vtm_bt.experiments import dask_cluster

    monkeypatch.setattr(dask_cluster, "WORKERS_TIMEOUT", 1.0)
    with distributed.LocalCluster(n_workers=0, dashboard_address=":0") as empty, \
            pytest.raises(ExecutorError, match="has no workers.*dask worker"):
        run_jobs(math.factorial, [1], executor=executor_of(empty), shared=b"payload")


def test_an_unreachable_scheduler_is_one_error_line(cache, capsys):
    pytest.importorskip("distributed")
    started = time.monotonic()
    code = main(["experiment", "navigation", "--quick", "--cache", cache, "--quiet",
                 "--executor", "dask://127.0.0.1:1"])
    err = capsys.readouterr().err
    assert code == 2 and time.monotonic() - started < 15.0
    assert err.startswith("vtm-bt: error: no Dask scheduler answered at tcp://127.0.0.1:1")
    assert err.count("\n") == 1


def test_without_dask_the_option_says_what_to_install(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    monkeypatch.delitem(sys.modules, "vtm_bt.experiments.dask_cluster", raising=False)
    assert main(["experiment", "navigation", "--quick", "--executor", "dask://h:1"]) == 2
    assert "pip install 'vtm-bt[dask]'" in capsys.readouterr().err
