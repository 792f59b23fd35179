"""`graspd.dataset.run`: a dataset run from its spec to DIR (docs/dataset.md). One process, the
coordinator, owns DIR: it plans the units, hands them to an executor, and writes each finished
unit's shard (atomic, durable) before recording it in the manifest, so a run killed at any
moment and started again loses nothing completed and redoes only the units in flight."""

from __future__ import annotations

import platform
import time
import warnings
from pathlib import Path

from ._capi import GraspdError, GraspdWarning
from .dataset_exec import make_executor
from .dataset_io import FORMAT, VERSION, Lock, read_manifest, remove_temporaries, shard_ok, sha256_bytes, \
    write_atomic, write_manifest
from .dataset_progress import Progress
from .dataset_spec import Spec, load_spec, metric_names
from .dataset_table import _pyarrow, write_table
from .dataset_unit import job_of
from .dataset_units import plan_units, resolve_hand


def _now():
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def _versions():
    import numpy

    from . import __version__

    return dict(graspd=__version__, python=platform.python_version(), numpy=numpy.__version__)


def new_manifest(spec: Spec, hand: dict, units: list) -> dict:
    from .hand import Hand

    h = Hand.from_urdf(hand["urdf"], base_link=hand["base_link"], geometry=hand["geometry"], n_points=0,
                       **({"package_dirs": hand["package_dirs"]} if hand["package_dirs"] else {}))
    kinds = metric_names(spec.data["evaluation"]["metrics"])
    return dict(format=FORMAT, version=VERSION, spec=spec.data, spec_path=spec.path, spec_sha256=spec.sha256,
                versions=_versions(), created=_now(), hand=dict(hand, joint_names=list(h.joint_names)),
                metric_names=list(kinds), metric_kinds=kinds, units=units, completed={}, failed={}, table=None)


def _check_same(m, spec, hand, units, out_dir):
    """Refuse to resume a DIR made by another spec, hand or object set."""
    if m["spec_sha256"] != spec.sha256:
        raise GraspdError(f"{out_dir} holds a dataset of another spec ({m.get('spec_path')}, sha256 "
                          f"{m['spec_sha256'][:12]}; this spec: {spec.sha256[:12]}); use another -o DIR", "BUSY")
    if m["hand"]["urdf_sha256"] != hand["urdf_sha256"]:
        raise GraspdError(f"{out_dir}: the hand URDF {hand['urdf']} changed since the dataset started; use another "
                          f"-o DIR", "BUSY")
    old = [(u["key"], u["mesh_sha256"], u["seeds"]) for u in m["units"]]
    new = [(u["key"], u["mesh_sha256"], u["seeds"]) for u in units]
    if old != new:
        o, n = {k: (h, s) for k, h, s in old}, {k: (h, s) for k, h, s in new}
        changed = sorted(k for k in set(o) | set(n) if o.get(k) != n.get(k))
        raise GraspdError(f"{out_dir}: the spec's objects changed since the dataset started ({len(changed)} units "
                          f"differ, e.g. {changed[:3]}); use another -o DIR", "BUSY")
    if m["versions"].get("graspd") != _versions()["graspd"]:
        warnings.warn(f"dataset: {out_dir} was started with graspd {m['versions'].get('graspd')}, this is "
                      f"{_versions()['graspd']}: units run now may differ from the earlier ones", GraspdWarning,
                      stacklevel=3)


def run(spec, out_dir, workers=None, retry_failed=False, quiet=False, scheduler=None, cluster=None,
        executor=None, stream=None, bar=None) -> dict:
    """Run (or resume) the dataset of `spec` (a path or a Spec) into `out_dir`.

    workers: processes of the local pool (default: the CPU count); scheduler ("tcp://HOST:8786")
    or cluster ("local:N") run the units on Dask instead; executor: any object with run(job,
    units) and close() (graspd.dataset_exec). retry_failed: run the units that failed before.
    Returns {"units", "completed", "failed", "ran", "accepted", "grasps", "table", "seconds"}."""
    spec = spec if isinstance(spec, Spec) else load_spec(spec)
    _pyarrow()  # the table is written at the end: refuse before any work when pyarrow is missing
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "shards").mkdir(exist_ok=True)
    t0 = time.monotonic()
    with Lock(out):
        remove_temporaries(out)
        hand = resolve_hand(spec)
        units = plan_units(spec)
        m = read_manifest(out)
        if m is None:
            m = new_manifest(spec, hand, units)
            write_manifest(out, m)
        else:
            _check_same(m, spec, hand, units, out)
        by_key = {u["key"]: u for u in m["units"]}
        bad = [k for k, d in m["completed"].items() if k not in by_key or shard_ok(out, by_key[k], d) is None]
        for k in bad:
            del m["completed"][k]
        if bad:
            write_manifest(out, m)
        todo = [u for u in m["units"] if u["key"] not in m["completed"] and (retry_failed or u["key"] not in m["failed"])]
        accepted0 = sum(d["accepted"] for d in m["completed"].values())
        failed_before = len(m["failed"]) - sum(1 for u in todo if u["key"] in m["failed"])
        ex = executor or make_executor(workers, scheduler, cluster)
        prog = Progress(len(m["units"]), done=len(m["completed"]), failed=failed_before, accepted=accepted0,
                        quiet=quiet, stream=stream, bar=bar)
        if not quiet:
            prog.log(f"dataset {spec.path} -> {out}: {len(m['units'])} units, {len(m['completed'])} done before, "
                     f"{len(todo)} to run on {ex.describe() if hasattr(ex, 'describe') else ex}")
        ran = 0
        try:
            job = job_of(spec, m["hand"])
            for u, res in ex.run(job, todo):
                ran += 1
                _record(out, m, u, res)
                prog.update(u, res)
                if not quiet:
                    for w in res.get("warnings", []):
                        prog.log(f"  {u['key']}: warning: {w}")
        except BaseException:
            prog.stop()
            raise
        finally:
            if executor is None:
                ex.close()
        m["table"] = write_table(out, m) if m["completed"] else None
        write_manifest(out, m)
        summary = dict(units=len(m["units"]), completed=len(m["completed"]), failed=len(m["failed"]), ran=ran,
                       accepted=sum(d["accepted"] for d in m["completed"].values()),
                       grasps=sum(d["grasps"] for d in m["completed"].values()), table=m["table"],
                       seconds=time.monotonic() - t0)
        prog.close(f"dataset {out}: {summary['completed']}/{summary['units']} units done, {summary['failed']} failed, "
                   f"{summary['accepted']}/{summary['grasps']} grasps accepted ({summary['seconds']:.1f} s, "
                   f"{prog.rate_per_min():.1f} accepted/min)"
                   + (f"; see: graspd_cli dataset status {out}" if summary["failed"] else ""))
    return summary


def _record(out, m, u, res):
    """A finished unit into DIR: the shard (durable) first, then the manifest entry."""
    key = u["key"]
    if res["ok"]:
        data = res["shard"]
        write_atomic(out / u["shard"], data)
        m["completed"][key] = dict(shard_sha256=sha256_bytes(data), bytes=len(data), grasps=res["grasps"],
                                   accepted=res["accepted"], timings_s=res["timings_s"], cpu_s=res.get("cpu_s"),
                                   finished=_now(), attempts=res.get("attempts", 1), warnings=res.get("warnings", []))
        m["failed"].pop(key, None)
    else:
        prev = m["failed"].get(key, {}).get("attempts", 0)
        m["failed"][key] = dict(error=res["error"], traceback=res.get("traceback", ""),
                                attempts=prev + res.get("attempts", 1), finished=_now(), warnings=res.get("warnings", []))
    write_manifest(out, m)
