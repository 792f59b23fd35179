"""Executors of dataset units behind one small interface (docs/dataset.md#executors):

    ex.run(job, units) -> iterator of (unit, result)   # results as units finish, any order
    ex.close()

`result` is what graspd.dataset_unit.run_unit returns ({"ok": True, "shard": ...} or {"ok":
False, "error": ...}). A worker process that dies is retried (up to MAX_ATTEMPTS runs of a
unit), then reported as the unit's failure. LocalPool: a process pool on this machine (the
default); Inline: the calling process; DaskExecutor: a Dask distributed cluster (the `dataset` extra)."""

from __future__ import annotations

import multiprocessing
import os
import sys
import uuid
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from ._capi import GraspdError
from .dataset_unit import run_unit

MAX_ATTEMPTS = 3


_STARTED = None  # in a pool worker: the queue that hears which unit it starts


def _worker_init(started):
    global _STARTED
    _STARTED = started
    if sys.platform.startswith("linux"):  # die with the run: no orphan keeps computing after a kill -9
        try:
            import ctypes
            import signal

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass


def _pool_run(job, unit):
    _STARTED.put(unit["key"])  # before any work: a unit that kills its worker is known
    return run_unit(job, unit)


def _died(unit, attempts, why):
    return dict(ok=False, error=f"the worker process died while running the unit ({why}; {attempts} attempts)",
                traceback="", attempts=attempts)


class Inline:
    """Units run one after the other in the calling process (no isolation: a crash ends the
    run; for debugging and tests)."""

    name = "inline"

    def describe(self):
        return "this process"

    def run(self, job, units):
        for u in units:
            yield u, dict(run_unit(job, u), attempts=1)

    def close(self):
        pass


class LocalPool:
    """A pool of `workers` processes (spawned, one OpenMP thread each unless the spec's
    synthesis.threads says otherwise), fed in plan order."""

    name = "local"

    def __init__(self, workers: int):
        if workers < 1:
            raise GraspdError(f"-j must be at least 1, got {workers}")
        self.workers = int(workers)
        self._pool = None

    def _new_pool(self):
        ctx = multiprocessing.get_context("spawn")  # no fork: workers inherit neither the lock nor OpenMP state
        self._started = ctx.SimpleQueue()
        return ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_worker_init,
                                   initargs=(self._started,))

    def _drain_started(self):
        keys = set()
        while not self._started.empty():
            keys.add(self._started.get())
        return keys

    def describe(self):
        return f"local pool of {self.workers} process{'es' if self.workers > 1 else ''}"

    def run(self, job, units):
        pending = list(units)
        attempts = {u["key"]: 0 for u in pending}
        while pending:
            self._pool = self._new_pool()
            futs = {self._pool.submit(_pool_run, job, u): u for u in pending}
            pending = []
            broken = False
            yielded = set()
            not_done = set(futs)
            while not_done:
                done, not_done = wait(not_done, return_when=FIRST_COMPLETED)
                for f in done:
                    u = futs[f]
                    try:
                        res = f.result()
                    except BrokenProcessPool:
                        broken = True
                        continue
                    yielded.add(f)
                    yield u, dict(res, attempts=attempts[u["key"]] + 1)
                if broken:
                    break
            if broken:
                # The pool died (a worker was killed or crashed): every unit not finished runs
                # again in a new pool; those that had started count an attempt.
                started = self._drain_started()
                for f in list(futs):
                    u = futs[f]
                    if f in yielded:
                        continue
                    if f.done() and not f.cancelled() and f.exception() is None:
                        yield u, dict(f.result(), attempts=attempts[u["key"]] + 1)
                        continue
                    if u["key"] in started:
                        attempts[u["key"]] += 1
                    if attempts[u["key"]] >= MAX_ATTEMPTS:
                        yield u, _died(u, attempts[u["key"]], "the local pool broke")
                    else:
                        pending.append(u)
                for f in futs:
                    f.cancel()
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None


class DaskExecutor:
    """Units as tasks of a Dask distributed cluster: scheduler="tcp://HOST:8786" (workers started
    with `dask worker`, dask-jobqueue, ...) or local=N (a LocalCluster of N worker processes on
    loopback, one thread each); timeout [s]: how long to try to reach the scheduler. Dask reschedules the task of a worker that dies on another
    worker (distributed.scheduler.allowed-failures); a unit that keeps killing workers fails."""

    name = "dask"

    def __init__(self, scheduler: str | None = None, local: int | None = None, timeout: float = 30.0):
        try:
            from distributed import Client, LocalCluster
        except ModuleNotFoundError:
            raise GraspdError("the Dask executor needs dask distributed: pip install 'graspd[dataset]'") from None
        self.cluster = None
        if local is not None:
            if local < 1:
                raise GraspdError(f"--cluster local:N needs N >= 1, got {local}")
            import dask

            # Our own cluster: its workers sample no statistical profile (every 10 ms by default,
            # measured 5-10% of the CPU of 2 busy workers on 2 cores; docs/benchmarks.md).
            with dask.config.set({"distributed.worker.profile.enabled": False}):
                self.cluster = LocalCluster(n_workers=int(local), threads_per_worker=1, processes=True,
                                            host="127.0.0.1", dashboard_address="127.0.0.1:0")
            scheduler = self.cluster.scheduler_address
        if not scheduler:
            raise GraspdError("the Dask executor needs a scheduler address or a local cluster")
        try:
            self.client = Client(scheduler, timeout=f"{float(timeout)}s")
        except OSError as e:
            if self.cluster is not None:
                self.cluster.close()
            raise GraspdError(f"cannot reach the Dask scheduler {scheduler}: {e}") from None
        self.scheduler = scheduler

    def describe(self):
        n = len(self.client.scheduler_info().get("workers", {}))
        link = getattr(self.client, "dashboard_link", None)
        return f"Dask cluster {self.scheduler} ({n} workers; dashboard {link})"

    def run(self, job, units):
        from distributed import as_completed

        tag = uuid.uuid4().hex[:8]
        futs = {}
        for i, u in enumerate(units):
            f = self.client.submit(run_unit, job, u, key=f"graspd-unit-{tag}-{i}", pure=False, priority=-i)
            futs[f.key] = (f, u)
        for f in as_completed([f for f, _ in futs.values()]):
            u = futs[f.key][1]
            try:
                res = f.result()
                res = dict(res, attempts=1)
            except Exception as e:  # noqa: BLE001 - KilledWorker (a unit that keeps killing workers), a lost scheduler
                res = dict(ok=False, error=f"{type(e).__name__}: {e}", traceback="", attempts=1)
            f.release()
            yield u, res

    def close(self):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def make_executor(workers=None, scheduler=None, cluster=None):
    """The executor of the run's options: scheduler / cluster ("local:N") pick Dask, else the
    local pool of `workers` processes (default: the CPU count)."""
    if scheduler or cluster:
        if scheduler and cluster:
            raise GraspdError("give --scheduler or --cluster, not both")
        if cluster:
            kind, _, n = str(cluster).partition(":")
            if kind != "local" or not n.isdigit():
                raise GraspdError(f"--cluster must be local:N (N worker processes), got {cluster!r}")
            return DaskExecutor(local=int(n))
        return DaskExecutor(scheduler=scheduler)
    return LocalPool(workers if workers else (os.cpu_count() or 1))
