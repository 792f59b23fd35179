"""The Dask executor (graspd.dataset_exec.DaskExecutor) on a real distributed.LocalCluster of
worker processes on loopback: the same bytes as the local pool, and a worker process killed
while it runs a unit costs nothing: the unit is run again elsewhere, nothing lost or duplicated."""

import os
import signal
import threading
import time

import pytest

import graspd
import graspd.dataset as ds
from graspd.dataset_io import read_manifest

from dataset_helpers import files_of, reference

distributed = pytest.importorskip("distributed")


def _kill_a_busy_worker(client, done, killed):
    """Wait until a worker runs a unit, give it a moment inside the unit, kill -9 its process."""
    pids = client.run(os.getpid)  # {worker address: pid}
    t_end = time.monotonic() + 120
    while not done.is_set() and time.monotonic() < t_end:
        busy = [w for w, keys in client.processing().items() if any("graspd-unit" in str(k) for k in keys)]
        if busy:
            time.sleep(0.3)
            if client.processing().get(busy[0]):
                os.kill(pids[busy[0]], signal.SIGKILL)
                killed.append(busy[0])
                return
        time.sleep(0.05)


def test_dask_local_cluster_matches_and_survives_a_killed_worker(tmp_path_factory, tmp_path):
    from distributed import Client, LocalCluster

    spec, ref = reference(tmp_path_factory)
    out = tmp_path / "out"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        done, killed = threading.Event(), []
        killer = threading.Thread(target=_kill_a_busy_worker, args=(client, done, killed))
        killer.start()
        ex = ds.DaskExecutor(scheduler=cluster.scheduler_address)
        try:
            assert "Dask cluster tcp://127.0.0.1" in ex.describe()
            s = ds.run(spec, out, executor=ex, quiet=True)
        finally:
            done.set()
            killer.join()
            ex.close()
    assert killed, "no worker was killed while running a unit"
    assert s["completed"] == 6 and s["failed"] == 0 and s["ran"] == 6  # each unit recorded once
    assert files_of(out) == files_of(ref)
    m = read_manifest(out)
    assert sorted(m["completed"]) == sorted(u["key"] for u in m["units"]) and not m["failed"]


def test_executor_options():
    assert isinstance(ds.make_executor(workers=3), ds.LocalPool) and ds.make_executor(workers=3).workers == 3
    with pytest.raises(graspd.GraspdError, match="--cluster must be local:N"):
        ds.make_executor(cluster="slurm:4")
    with pytest.raises(graspd.GraspdError, match="not both"):
        ds.make_executor(scheduler="tcp://127.0.0.1:1", cluster="local:1")
    with pytest.raises(graspd.GraspdError, match="cannot reach the Dask scheduler tcp://127.0.0.1:9"):
        ds.DaskExecutor(scheduler="tcp://127.0.0.1:9", timeout=1)
