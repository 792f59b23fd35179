"""kill -9 of a dataset run at random moments, then resume (docs/dataset.md#resuming-failures-
locking): nothing completed is lost or redone, nothing is half-written or duplicated, and the
finished dataset is the uninterrupted run's, bit for bit."""

import os
import random
import signal
import subprocess
import time

from graspd.dataset_io import read_manifest, sha256_bytes

from dataset_helpers import cli_env, dataset_cmd, files_of, reference


def _manifest(out):
    try:
        return read_manifest(out)
    except Exception:  # noqa: BLE001 - read while the run renames: never half a file, but be safe
        return None


def _check_state(out, ref, kept):
    """After a kill: every recorded unit has its good shard; units recorded before are untouched."""
    m = _manifest(out)
    if m is None:
        return {}
    ref_m = read_manifest(ref)
    ref_sha = {k: v["shard_sha256"] for k, v in ref_m["completed"].items()}
    shard_of = {u["key"]: u["shard"] for u in m["units"]}
    now = {}
    for k, d in m["completed"].items():
        p = out / shard_of[k]
        b = p.read_bytes()
        assert sha256_bytes(b) == d["shard_sha256"] == ref_sha[k], k
        st = p.stat()
        now[k] = (st.st_ino, st.st_mtime_ns)
    for k, ident in kept.items():
        assert now.get(k) == ident, f"{k} was lost or rewritten after a kill"
    # No half-written shard under a shard's name: a shard not (yet) recorded is complete already.
    for p in (out / "shards").iterdir():
        if ".tmp-" not in p.name:
            assert sha256_bytes(p.read_bytes()) in ref_sha.values(), p.name
    return now


def test_kill_9_at_random_moments_then_resume(tmp_path_factory, tmp_path):
    spec, ref = reference(tmp_path_factory)
    out = tmp_path / "out"
    rng = random.Random(20261216)
    cmd = dataset_cmd("run", spec, "-o", out, "-j", "2", "--quiet")
    kept, kills, finished = {}, 0, False
    for round_ in range(4):  # 4 kills at most, then the run that finishes
        before = len(kept)
        p = subprocess.Popen(cmd, env=cli_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        try:
            if round_ == 0:  # a purely random moment, most likely while it starts
                time.sleep(rng.uniform(0.0, 1.5))
            else:  # a random moment after the next unit is recorded: others are in flight
                t_end = time.monotonic() + 60
                while p.poll() is None and time.monotonic() < t_end:
                    m = _manifest(out)
                    if m is not None and len(m["completed"]) > before:
                        break
                    time.sleep(0.02)
                time.sleep(rng.uniform(0.0, 0.15))
            if p.poll() is None:
                os.kill(p.pid, signal.SIGKILL)
                kills += 1
            rc = p.wait()
            err = p.stderr.read().decode()
        finally:
            if p.poll() is None:
                p.kill()
            p.stderr.close()
        assert rc in (0, -signal.SIGKILL), err
        kept = _check_state(out, ref, kept)
        print(f"round {round_}: rc {rc}, {len(kept)} units recorded")
        if rc == 0:
            finished = True
            break
    assert kills >= 3
    if not finished:
        r = subprocess.run(cmd, env=cli_env(), capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        assert "6/6 units done, 0 failed" in r.stderr
        _check_state(out, ref, kept)
    assert files_of(out) == files_of(ref)
    m = read_manifest(out)
    assert sorted(m["completed"]) == sorted(read_manifest(ref)["completed"]) and not m["failed"]
    assert not (out / "run.lock").exists()
    assert not [p for p in list(out.iterdir()) + list((out / "shards").iterdir()) if ".tmp-" in p.name]


def _pool_workers():
    """pids of this process's spawned pool workers."""
    me, out = os.getpid(), []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{d}/cmdline", "rb") as f:
                cmd = f.read()
        except (OSError, ValueError, IndexError):
            continue
        if ppid == me and b"spawn_main" in cmd:
            out.append(int(d))
    return out


def test_a_killed_pool_worker_costs_nothing(tmp_path_factory, tmp_path):
    """kill -9 of one worker of the local pool while units run: the pool is rebuilt, the units
    in flight run again (an attempt more), the dataset is the reference's, bit for bit."""
    import threading

    import graspd.dataset as ds

    spec, ref = reference(tmp_path_factory)
    out = tmp_path / "out"
    killed = []

    def killer():
        t_end = time.monotonic() + 120
        while time.monotonic() < t_end and not killed:
            m = _manifest(out)
            pids = _pool_workers()
            if m is not None and m["completed"] and pids:  # a unit done: the workers are inside the next ones
                time.sleep(0.05)
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])
            time.sleep(0.02)

    t = threading.Thread(target=killer)
    t.start()
    try:
        s = ds.run(spec, out, workers=2, quiet=True)
    finally:
        t.join()
    assert killed and s["completed"] == 6 and s["failed"] == 0
    assert files_of(out) == files_of(ref)
    m = read_manifest(out)
    assert max(d["attempts"] for d in m["completed"].values()) == 2  # the unit the dead worker ran
