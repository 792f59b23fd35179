"""The dataset spec (TOML; docs/dataset.md#the-spec-toml): read, check every key, fill in the
defaults. load_spec(path) -> Spec; Spec.data is the spec as parsed (JSON-able, paths as written),
Spec.sha256 its hash, Spec.dir the folder relative paths start from."""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass, fields
from pathlib import Path

from ._capi import GraspdError
from .dataset_rule import Rule

#: evaluation metric -> the names it gives the rule and the table, with their kind
METRIC_FIELDS = {
    "ca": {"ca_cm2": "number"},
    "iv": {"iv_cm3": "number"},
    "iv_exact": {"iv_exact_cm3": "number"},
    "epsilon": {"epsilon": "number", "volume": "number", "num_contacts": "number"},
    "self_penetration": {"self_penetration_mm": "number"},
    "sd": {"sd_cm": "number", "sd_max_cm": "number"},
    "hold": {"hold": "bool", "hold_passed": "number"},
    "mj_hold": {"mj_hold": "bool", "mj_hold_passed": "number", "mj_contacts": "number",
                "mj_hold_moved_cm": "number", "mj_hold_turned_deg": "number"},
}
#: integer-valued metric names (int64 columns)
INT_FIELDS = ("num_contacts", "hold_passed", "mj_hold_passed", "mj_contacts")
#: the synthesis keys graspd.synthesize takes by name (SynthOptions fields come on top)
_SYNTH_KEYS = ("steps", "relaxed", "coarse_to_fine", "leaky", "disturbances", "mass", "history_every", "threads",
               "approach")
_TOP_KEYS = ("seed", "grasps", "hand", "objects", "prepare", "synthesis", "evaluation")
_HAND_KEYS = ("urdf", "base_link", "hand_spec", "geometry", "n_points", "package_dirs")
_OBJECT_SOURCES = ("folder", "glob", "list", "paths")


def metric_names(metrics) -> dict:
    """{name: "bool" | "number"} of the values the rule and the table get from `metrics`."""
    from .synth import TERMS

    out = {}
    for m in metrics:
        out.update(METRIC_FIELDS[m])
    if "ca" in metrics and "iv" in metrics:
        out["ca_over_iv"] = "number"
    out.update(task_met="bool", limit_met="bool")
    out.update({f"loss_{t}": "number" for t in TERMS})
    return out


@dataclass
class Spec:
    data: dict  # the spec with defaults filled in (JSON-able; paths as written)
    path: str  # the spec file, absolute
    dir: str  # the folder relative paths start from
    rule: Rule

    @property
    def sha256(self) -> str:
        return hashlib.sha256(canonical_json(self.data)).hexdigest()


def canonical_json(d) -> bytes:
    return json.dumps(d, sort_keys=True, separators=(",", ":"), allow_nan=False).encode()


def _toml():
    try:
        import tomllib  # Python >= 3.11
    except ModuleNotFoundError:  # pragma: no cover - older Pythons
        try:
            import tomli as tomllib
        except ModuleNotFoundError:
            raise GraspdError("reading a dataset spec on Python < 3.11 needs tomli: pip install 'graspd[dataset]'") \
                from None
    return tomllib


def load_spec(path) -> Spec:
    """Read and check a dataset spec; GraspdError naming the file and the key on any problem."""
    path = Path(path)
    tomllib = _toml()
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise GraspdError(f"cannot read dataset spec '{path}': {e.strerror}", "IO") from None
    try:
        d = tomllib.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise GraspdError(f"{path}: not a valid TOML file: {e}", "PARSE") from None
    return spec_from_dict(d, str(path.resolve()), str(path.resolve().parent))


def spec_from_dict(d: dict, path: str, base_dir: str) -> Spec:
    where = os.path.basename(path)
    try:
        data = _check(d)
        rule = Rule(data["evaluation"]["accept"], metric_names(data["evaluation"]["metrics"]))
    except GraspdError as e:
        raise GraspdError(f"{where}: {e}", e.status) from None
    return Spec(data, path, base_dir, rule)


# ---- checking ----------------------------------------------------------------------------
def _table(d, key, allowed):
    if not isinstance(d, dict):
        raise GraspdError(f"{key or 'the spec'} must be a table, got {type(d).__name__}")
    bad = sorted(set(d) - set(allowed))
    if bad:
        name = f"{key}.{bad[0]}" if key else bad[0]
        raise GraspdError(f"unknown key '{name}'; {key or 'the top level'} takes: {', '.join(allowed)}")
    return d


def _int(v, key, lo=None):
    if isinstance(v, bool) or not isinstance(v, int):
        raise GraspdError(f"{key} must be an integer, got {v!r}")
    if lo is not None and v < lo:
        raise GraspdError(f"{key} must be >= {lo}, got {v}")
    return v


def _num(v, key, positive=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise GraspdError(f"{key} must be a finite number, got {v!r}")
    if positive and v <= 0:
        raise GraspdError(f"{key} must be > 0, got {v}")
    return float(v)


def _str(v, key):
    if not isinstance(v, str) or not v:
        raise GraspdError(f"{key} must be a non-empty string, got {v!r}")
    return v


def _bool(v, key):
    if not isinstance(v, bool):
        raise GraspdError(f"{key} must be true or false, got {v!r}")
    return v


def _check(d) -> dict:
    _table(d, "", _TOP_KEYS)
    for k in ("hand", "objects"):
        if k not in d:
            raise GraspdError(f"missing table [{k}]")
    out = dict(seed=_int(d.get("seed", 0), "seed", 0), grasps=_int(d.get("grasps", 8), "grasps", 1))
    out["hand"] = _check_hand(d["hand"])
    out["objects"] = _check_objects(d["objects"])
    p = _table(d.get("prepare", {}), "prepare", ("resolution", "padding"))
    out["prepare"] = dict(resolution=_int(p.get("resolution", 64), "prepare.resolution", 8),
                          padding=_num(p.get("padding", 0.01), "prepare.padding"))
    out["synthesis"] = _check_synthesis(d.get("synthesis", {}))
    out["evaluation"] = _check_evaluation(d.get("evaluation", {}))
    return out


def _check_hand(h):
    _table(h, "hand", _HAND_KEYS)
    if "urdf" not in h:
        raise GraspdError("missing key 'hand.urdf'")
    out = dict(urdf=_str(h["urdf"], "hand.urdf"))
    out["base_link"] = _str(h["base_link"], "hand.base_link") if "base_link" in h else None
    out["hand_spec"] = _str(h["hand_spec"], "hand.hand_spec") if "hand_spec" in h else None
    out["geometry"] = h.get("geometry", "collision")
    if out["geometry"] not in ("collision", "visual"):
        raise GraspdError(f"hand.geometry must be 'collision' or 'visual', got {out['geometry']!r}")
    out["n_points"] = _int(h.get("n_points", 3000), "hand.n_points", 1)
    pd = h.get("package_dirs", [])
    if not isinstance(pd, list):
        raise GraspdError("hand.package_dirs must be a list of folders")
    out["package_dirs"] = [_str(p, f"hand.package_dirs[{i}]") for i, p in enumerate(pd)]
    return out


def _check_objects(o):
    _table(o, "objects", _OBJECT_SOURCES + ("scales",))
    given = [k for k in _OBJECT_SOURCES if k in o]
    if len(given) != 1:
        raise GraspdError(f"objects needs exactly one of {', '.join(_OBJECT_SOURCES)}"
                          + (f" (got {', '.join(given)})" if given else ""))
    src = given[0]
    if src == "paths":
        if not isinstance(o["paths"], list) or not o["paths"]:
            raise GraspdError("objects.paths must be a non-empty list of files")
        val = [_str(p, f"objects.paths[{i}]") for i, p in enumerate(o["paths"])]
    else:
        val = _str(o[src], f"objects.{src}")
    return {src: val, "scales": _check_scales(o.get("scales", [1.0]))}


def _check_scales(s):
    if isinstance(s, dict):
        _table(s, "objects.scales", ("min", "max", "num"))
        for k in ("min", "max", "num"):
            if k not in s:
                raise GraspdError(f"missing key 'objects.scales.{k}' (a range is {{min, max, num}})")
        lo, hi = _num(s["min"], "objects.scales.min", True), _num(s["max"], "objects.scales.max", True)
        n = _int(s["num"], "objects.scales.num", 1)
        if hi < lo:
            raise GraspdError(f"objects.scales.max ({hi}) is below objects.scales.min ({lo})")
        vals = [lo] if n == 1 else [lo + (hi - lo) * i / (n - 1) for i in range(n)]
    elif isinstance(s, list) and s:
        vals = [_num(v, f"objects.scales[{i}]", True) for i, v in enumerate(s)]
    else:
        raise GraspdError(f"objects.scales must be a non-empty list of numbers or {{min, max, num}}, got {s!r}")
    if len(set(vals)) != len(vals):
        raise GraspdError(f"objects.scales has a value twice: {vals}")
    return vals


def _check_synthesis(s):
    from .approach import ApproachOptions
    from .synth import SynthOptions

    opt = [f.name for f in fields(SynthOptions)]
    allowed = list(_SYNTH_KEYS) + [k for k in opt if k not in _SYNTH_KEYS]
    _table(s, "synthesis", allowed)
    out = {}
    for k, v in s.items():
        key = f"synthesis.{k}"
        if k == "approach":
            names = [f.name for f in fields(ApproachOptions)]
            _table(v, key, names)
            out[k] = {a: _num(b, f"{key}.{a}") for a, b in v.items()}
        elif k == "disturbances":
            if not isinstance(v, str):
                raise GraspdError(f"{key} must be the name of a set (docs/method.md#disturbances), got {v!r}")
            from .synth import DISTURBANCES

            if v not in DISTURBANCES:
                raise GraspdError(f"{key}: unknown set {v!r}; known: {', '.join(DISTURBANCES)}")
            out[k] = v
        elif k in ("relaxed", "leaky", "coarse_to_fine", "project_limits"):
            out[k] = _bool(v, key)
        elif k in ("steps", "candidates"):
            out[k] = _int(v, key, 1)
        elif k in ("history_every", "threads"):
            out[k] = _int(v, key, 0)
        else:
            out[k] = _num(v, key)
    out.setdefault("threads", 1)
    return out


def _check_evaluation(e):
    from .metrics import DEFAULTS, METRICS, OPTIONAL_METRICS

    _table(e, "evaluation", ("metrics", "accept", "params"))
    m = e.get("metrics", ["ca", "iv", "epsilon"])
    if not isinstance(m, list) or not m:
        raise GraspdError("evaluation.metrics must be a non-empty list of metric names")
    for i, x in enumerate(m):
        if x not in METRICS + OPTIONAL_METRICS:
            raise GraspdError(f"evaluation.metrics[{i}]: unknown metric {x!r}; choose from "
                              f"{', '.join(METRICS + OPTIONAL_METRICS)}")
    if len(set(m)) != len(m):
        raise GraspdError(f"evaluation.metrics names a metric twice: {m}")
    params = e.get("params", {})
    _table(params, "evaluation.params", sorted(DEFAULTS))
    for k, v in params.items():
        want = type(DEFAULTS[k])
        if want is str:
            _str(v, f"evaluation.params.{k}")
        elif want is int:
            _int(v, f"evaluation.params.{k}")
        else:
            _num(v, f"evaluation.params.{k}")
    accept = e.get("accept", "true")
    _str(accept, "evaluation.accept")
    return dict(metrics=list(m), accept=accept, params=dict(params))
