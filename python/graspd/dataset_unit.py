"""One work unit of a dataset (one object at one scale), as a worker runs it: prepare the
object's grid, synthesise the unit's grasps from their seeds, evaluate them, accept or reject
each by the rule, and return the shard's bytes (docs/dataset.md#shards). The result depends on
the job and the unit only: no timing, path of the output or worker goes into the shard."""

from __future__ import annotations

import json
import math
import os
import time
import traceback
import warnings

#: a per-process cache of the hand, keyed by its spec (a worker loads it once)
_HANDS = {}


def prepare_object(mesh_path, scale, resolution, padding, cache_dir=None):
    """The unit's graspd.Object: the SDF grid of the mesh at `scale` (the one place a dataset
    turns a mesh into a grid), from graspd.grid_cache: built once per mesh content and settings
    and shared by every run and worker that sees the cache folder (default $GRASPD_CACHE/grids
    or ~/.cache/graspd/grids); a damaged cache entry is rebuilt with a warning. The object is
    the same, bit for bit, as a fresh Object.from_mesh."""
    from .grid_cache import cached_object

    return cached_object(mesh_path, scale=scale, resolution=resolution, padding=padding, cache_dir=cache_dir)


def _hand(h: dict):
    from .hand import Hand

    key = json.dumps(h, sort_keys=True)
    if key not in _HANDS:
        kw = dict(base_link=h["base_link"], geometry=h["geometry"], n_points=h["n_points"])
        if h.get("package_dirs"):
            kw["package_dirs"] = h["package_dirs"]
        _HANDS.clear()
        _HANDS[key] = Hand.from_urdf(h["urdf"], **kw)
    return _HANDS[key]


def job_of(spec, hand: dict) -> dict:
    """What a worker needs of the spec (plain data: it travels to worker processes)."""
    d = spec.data
    from .dataset_spec import metric_names

    return dict(hand=hand, prepare=d["prepare"], synthesis=d["synthesis"], evaluation=d["evaluation"],
                metric_names=metric_names(d["evaluation"]["metrics"]), spec_sha256=spec.sha256)


def _finite_or_none(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _finite_or_none(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite_or_none(x) for x in v]
    return v


def rule_values(grasp_extra: dict, record: dict, names: dict) -> dict:
    """{metric name: value} of one grasp for the rule and the table (None where missing)."""
    out = {}
    losses = grasp_extra.get("losses", {})
    for n in names:
        v = losses.get(n[5:]) if n.startswith("loss_") else record.get(n)
        out[n] = _finite_or_none(v)
    return out


def run_unit(job: dict, unit: dict) -> dict:
    """Run one unit. Returns {"ok": True, "shard": bytes, "grasps", "accepted", "timings_s"} or
    {"ok": False, "error", "traceback"}, both with "cpu_s" (CPU seconds of this process) and
    "warnings" (the unit's warnings, as text): an error of the unit is data, never raised (a
    worker that dies is the executor's business)."""
    c0 = time.process_time()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            res = _run(job, unit)
        except Exception as e:  # noqa: BLE001 - recorded as the unit's failure, the run goes on
            res = dict(ok=False, error=f"{type(e).__name__}: {e}", traceback=traceback.format_exc())
    res["cpu_s"] = time.process_time() - c0
    res["warnings"] = list(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
    return res


def _run(job, unit):
    from .dataset_rule import Rule
    from .evaluate import evaluate
    from .grasps import VERSION, FORMAT, non_finite_field
    from .synth import synthesize
    from .approach import ApproachOptions

    from . import set_num_threads

    if unit.get("error"):
        raise ValueError(unit["error"])
    set_num_threads(job["synthesis"].get("threads", 1))  # per calling thread: the same in every executor
    t = {}
    t0 = time.perf_counter()
    hand = _hand(job["hand"])
    obj = prepare_object(unit["mesh"], unit["mesh_scale"], job["prepare"]["resolution"], job["prepare"]["padding"])
    t["prepare"] = time.perf_counter() - t0
    s = dict(job["synthesis"])
    approach = ApproachOptions(**s.pop("approach")) if "approach" in s else None
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the constraint warning: each grasp's status is in the shard
        grasps = synthesize(hand, obj, seeds=unit["seeds"], hand_spec=job["hand"]["hand_spec"], progress=False,
                            approach=approach, **s)
    t["synthesize"] = time.perf_counter() - t0
    ev = job["evaluation"]
    t0 = time.perf_counter()
    records = evaluate(grasps, hand, unit["mesh"], scale=unit["mesh_scale"], metrics=tuple(ev["metrics"]),
                       workers=1, object_name=unit["object"], **ev["params"])
    t["evaluate"] = time.perf_counter() - t0
    rule = Rule(ev["accept"], job["metric_names"])
    out_grasps, accepted = [], 0
    for g, rec in zip(grasps, records):
        d = g.to_dict()
        d.pop("object", None)  # the shard's top-level object is the unit's
        d.get("synthesis", {}).pop("wall_s_batch", None)
        metrics = {k: _finite_or_none(v) for k, v in rec.items()
                   if k not in ("id", "object", "params", "seconds", "mj_seconds")}
        ok = rule(rule_values(g.extra, rec, job["metric_names"]))
        accepted += ok
        d["metrics"] = metrics
        d["accepted"] = bool(ok)
        out_grasps.append(d)
    params = _finite_or_none(records[0]["params"]) if records else None
    h = job["hand"]
    hand_d = dict(urdf=h["urdf"], base_link=h["base_link"], geometry=h["geometry"])
    if h.get("package_dirs"):
        hand_d["package_dirs"] = h["package_dirs"]
    shard = dict(format=FORMAT, version=VERSION, hand=hand_d,
                 object=dict(mesh=unit["mesh"], scale=unit["mesh_scale"], name=unit["object"]),
                 grasps=out_grasps,
                 dataset=dict(unit=unit["key"], object=unit["object"], source=unit["source"],
                              mesh_sha256=unit["mesh_sha256"], scale=unit["scale"], spec_sha256=job["spec_sha256"],
                              accept=ev["accept"], metrics=ev["metrics"], evaluation_params=params))
    bad = non_finite_field(shard)
    if bad:
        raise ValueError(f"shard of {unit['key']}: {bad}")
    data = (json.dumps(shard, indent=1, allow_nan=False) + "\n").encode()
    return dict(ok=True, shard=data, grasps=len(out_grasps), accepted=int(accepted), timings_s=t, pid=os.getpid())
