"""What the viewer shows, gathered without the viewer (graspd.viewer imports viser; this module
does not): the grasps of grasp files with their evaluation records, a grasp's optimisation
history with the coarse-to-fine radius of each recorded step, and the contact forces of a hand
pose. See docs/viewer.md."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._capi import GraspdError
from .grasps import FORMAT, Grasp, load_grasps

#: The grasp list's orders: label -> (record key, larger is better); None keeps file order.
SORTS = {"file order": None, "SD": ("sd_cm", False), "hold": ("hold_passed", True), "IV": ("iv_cm3", False),
         "epsilon": ("epsilon", True)}

#: Record keys shown for a grasp, in this order, with their labels (docs/evaluation.md).
METRIC_LABELS = [("sd_cm", "SD [cm]"), ("hold_passed", "hold [of 6]"), ("mj_hold_passed", "MuJoCo hold [of 6]"),
                 ("iv_cm3", "IV [cm^3]"), ("iv_exact_cm3", "IV exact [cm^3]"), ("ca_cm2", "CA [cm^2]"),
                 ("epsilon", "epsilon"), ("volume", "Vol"), ("self_penetration_mm", "self-penetration [mm]")]


@dataclass(eq=False)  # items are compared by identity (two files may hold equal grasps)
class Item:
    """One grasp to show. hand: a grasp file's hand spec {urdf, base_link, geometry,
    package_dirs} or a graspd.Hand; obj: an object spec {mesh, scale, name} or what
    graspd.view was given (graspd.Object, trimesh.Trimesh, mesh path); record: its evaluation
    record (graspd.evaluate, or the metrics a dataset shard carries) or None; source: the file it
    came from (None: given in Python)."""

    grasp: Grasp
    hand: object
    obj: object
    record: dict | None = None
    source: str | None = None
    unit: str | None = None  # the dataset unit (OBJECT_ID@SCALE) it belongs to

    @property
    def object_name(self):
        if isinstance(self.obj, dict):
            return self.obj.get("name") or Path(self.obj["mesh"]).stem
        src = getattr(self.obj, "source", None)
        return Path(src).stem if isinstance(src, (str, os.PathLike)) else "object"

    def label(self):
        """One line: object, id and the metrics that decide the order (SD, hold, IV, epsilon)."""
        parts = [f"{self.object_name} / {self.grasp.id}"]
        r = self.record or {}
        for key, fmt in (("sd_cm", "SD {:.3g}"), ("hold_passed", "hold {}/6"), ("iv_cm3", "IV {:.3g}"),
                         ("epsilon", "eps {:.3g}")):
            if r.get(key) is not None:
                parts.append(fmt.format(r[key]))
        return "  ".join(parts)


def sort_items(items, order):
    """The items in the order `order` (a key of SORTS); grasps without that metric go last, in
    file order."""
    if order not in SORTS:
        raise GraspdError(f"unknown order {order!r}; choose from {list(SORTS)}")
    if SORTS[order] is None:
        return list(items)
    key, larger_better = SORTS[order]
    have = [it for it in items if (it.record or {}).get(key) is not None]
    rest = [it for it in items if (it.record or {}).get(key) is None]
    return sorted(have, key=lambda it: float(it.record[key]), reverse=larger_better) + rest


def _read_json(path):
    try:
        return json.loads(Path(path).read_text())
    except OSError as e:
        raise GraspdError(f"cannot read '{path}': {e.strerror}", "IO") from None
    except json.JSONDecodeError as e:
        raise GraspdError(f"{path}:{e.lineno}: not valid JSON: {e.msg}", "PARSE") from None


def load_records(path):
    """Evaluation records (graspd_cli eval's records.json: a list of dicts with object and id)
    keyed by (object, id)."""
    recs = _read_json(path)
    if not isinstance(recs, list) or not all(isinstance(r, dict) and "id" in r and "object" in r for r in recs):
        raise GraspdError(f"{path}: not an evaluation's records.json (a list of records with 'object' and 'id')",
                          "PARSE")
    return {(str(r["object"]), str(r["id"])): r for r in recs}


def _records_beside(grasp_file):
    """records.json next to a grasp file, or in <stem>_eval/ (graspd_cli eval's default -o)."""
    p = Path(grasp_file)
    for cand in (p.with_name("records.json"), p.with_name(p.stem + "_eval") / "records.json"):
        if cand.is_file():
            return cand
    return None


def _kind(path):
    """'grasps', 'records' or 'dataset' for a path the viewer was given."""
    p = Path(path)
    if p.is_dir():
        if (p / "records.json").is_file():
            return "records"
        if is_dataset(p):
            return "dataset"
        raise GraspdError(f"'{path}': a folder the viewer can open holds records.json (an evaluation) or is a "
                          f"dataset (docs/dataset.md)", "IO")
    if not p.is_file():
        raise GraspdError(f"cannot read '{path}': no such file", "IO")
    d = _read_json(p)
    if isinstance(d, list):
        return "records"
    if isinstance(d, dict) and (d.get("format") == FORMAT or "grasps" in d):
        return "grasps"
    raise GraspdError(f"'{path}' is neither a grasp file (docs/grasp_format.md) nor an evaluation's records.json",
                      "PARSE")


def collect(sources, hand=None, obj=None):
    """The items of what graspd.view / graspd_cli view were given: a grasp file, an evaluation's
    records.json (or the folder holding it), a dataset folder, a list of those paths; or Grasps
    (a Grasp, a list of them, dicts in the grasp-file form) with `hand` (graspd.Hand, URDF path
    or spec dict) and `obj` (graspd.Object, trimesh.Trimesh or mesh path) in their frame.

    A grasp file's records are those of the records.json files given, else of records.json next
    to it or in <stem>_eval/; a record belongs to a grasp of the same object name and id."""
    if isinstance(sources, (Grasp, dict)) or (isinstance(sources, (list, tuple)) and sources
                                             and all(isinstance(s, (Grasp, dict)) for s in sources)):
        if hand is None or obj is None:
            raise GraspdError("graspd.view of Grasps needs hand= (a graspd.Hand or URDF) and obj= (a graspd.Object "
                              "or mesh)")
        gs = [sources] if isinstance(sources, (Grasp, dict)) else list(sources)
        out = []
        for i, g in enumerate(gs):
            g = g if isinstance(g, Grasp) else Grasp.from_dict(g, f"grasps[{i}]")
            if g.id is None:
                g = Grasp(g.base_position, g.base_quaternion_xyzw, g.joint_positions, str(i), g.object, g.extra,
                          g.pregrasp_joint_positions, g.squeeze_joint_positions)
            out.append(Item(g, hand, obj))
        return out
    paths = [sources] if isinstance(sources, (str, os.PathLike)) else list(sources)
    if not paths:
        raise GraspdError("nothing to view: give a grasp file, an evaluation's records.json or a dataset folder")
    kinds = [(os.fspath(p), _kind(p)) for p in paths]
    given = {}
    for p, k in kinds:
        if k == "records":
            given.update(load_records(Path(p) / "records.json" if Path(p).is_dir() else p))
    items = []
    for p, k in kinds:
        if k == "grasps":
            recs = given
            if not recs:
                beside = _records_beside(p)
                recs = load_records(beside) if beside else {}
            items += _file_items(p, recs)
        elif k == "dataset":
            items += dataset_items(p, given)
    if not items:
        if all(k == "records" for _, k in kinds):
            raise GraspdError("no grasps to view: records.json holds metrics, not grasps; give the grasp file too")
        raise GraspdError("no grasps to view: the grasp files hold none and the dataset folders have no completed "
                          "unit (graspd_cli dataset status DIR)")
    return items


def _file_items(path, recs, unit=None):
    gf = load_grasps(path)
    out = []
    for g in gf.grasps:
        it = Item(g, gf.hand, g.object or gf.object, source=os.fspath(path), unit=unit)
        it.record = recs.get((it.object_name, str(g.id))) or _carried_record(g)
        out.append(it)
    return out


def _carried_record(g):
    """The metrics a grasp carries itself (a dataset shard's grasps[].metrics and accepted)."""
    m = g.extra.get("metrics")
    if not isinstance(m, dict):
        return None
    rec = dict(m)
    if "accepted" in g.extra:
        rec["accepted"] = bool(g.extra["accepted"])
    return rec


# ---- datasets (docs/dataset.md) -------------------------------------------------------------

DATASET_FORMAT = "graspd-dataset"


def is_dataset(path):
    """True for a folder written by graspd_cli dataset run (manifest.json of format graspd-dataset)."""
    m = Path(path) / "manifest.json"
    if not m.is_file():
        return False
    try:
        d = json.loads(m.read_text())
    except (OSError, json.JSONDecodeError):
        return False
    return isinstance(d, dict) and d.get("format") == DATASET_FORMAT


def dataset_units(path):
    """The units of a dataset folder in plan order: [{key, object, scale, shard (absolute path
    or None), status: "completed", "failed" or "pending", grasps, accepted}]."""
    d = _read_json(Path(path) / "manifest.json")
    if not isinstance(d.get("units"), list):
        raise GraspdError(f"{path}/manifest.json: no 'units' list (docs/dataset.md)", "PARSE")
    done, failed = d.get("completed") or {}, d.get("failed") or {}
    out = []
    for u in d["units"]:
        key = u.get("key")
        status = "completed" if key in done else "failed" if key in failed else "pending"
        shard = Path(path) / u["shard"] if status == "completed" and u.get("shard") else None
        c = done.get(key) or {}
        out.append(dict(key=key, object=u.get("object"), scale=u.get("scale"),
                        shard=os.fspath(shard) if shard is not None and shard.is_file() else None, status=status,
                        grasps=c.get("grasps"), accepted=c.get("accepted"), error=(failed.get(key) or {}).get("error")))
    return out


def dataset_items(path, recs=None):
    """The grasps of every completed unit of a dataset folder, units in plan order, each with
    its unit key (Item.unit) and the metrics its shard carries."""
    items = []
    for u in dataset_units(path):
        if u["shard"] is not None:
            items += _file_items(u["shard"], recs or {}, unit=u["key"])
    return items


# ---- optimisation history -----------------------------------------------------------------

@dataclass
class History:
    """A grasp's history (docs/grasp_format.md, grasps[].history) as arrays, H recorded steps.

    step (H,): the step after which the hand was recorded (1-based); names: the loss terms;
    terms (H, len(names)): the terms the optimiser computed at that step, at radius r (before
    the step's update); r (H,) [m]: the coarse-to-fine radius of that step, or None when the
    file does not say (no synthesis record); base (H, 7), q (H, num_dofs): the hand after
    the step; computed: the terms the synthesis computes (the relaxed synthesis does not compute
    grasp, the unrelaxed one neither task nor phys: their columns are 0); bounds: {term:
    bound} of the MDMM constraints (grasps[].constraints)."""

    step: np.ndarray
    names: list
    terms: np.ndarray
    r: np.ndarray | None
    base: np.ndarray
    q: np.ndarray
    computed: list
    bounds: dict


def coarse_radius(synthesis, step):
    """The level-set offset [m] synthesis used at the recorded `step` (1-based, as in history
    values; array or int): contact_r + r0 max(0, 1 - (step - 1) / c) with c = round(c2f_fraction
    steps) (cpp/src/synth/synthesize.cpp, run_steps), the schedule's part 0 without
    coarse-to-fine. synthesis: the grasp's synthesis record (r0, steps, coarse_to_fine,
    c2f_fraction, contact_r; files written before c2f_fraction was recorded get the library
    default, the only value graspd_cli synth uses; before contact_r, 0). None when the record
    lacks r0 or steps."""
    from .synth import SynthOptions

    if not isinstance(synthesis, dict) or "r0" not in synthesis or "steps" not in synthesis:
        return None
    s = np.asarray(step, dtype=np.float64)
    r0 = float(synthesis["r0"])
    frac = float(synthesis.get("c2f_fraction", SynthOptions.c2f_fraction))
    c = math.floor(frac * float(synthesis["steps"]) + 0.5)  # llround of a non-negative value
    base = float(synthesis.get("contact_r", 0.0))
    if not synthesis.get("coarse_to_fine", True) or r0 == 0 or c <= 0:
        return np.full_like(s, base)
    return base + r0 * np.maximum(0.0, 1.0 - (s - 1.0) / c)


def history(grasp, num_dofs):
    """The History of a grasp, or None when it has none."""
    h = grasp.extra.get("history")
    if not h:
        return None
    where = f"grasp {grasp.id}: history"
    try:
        names = list(h["terms"])
        vals = np.asarray(h["values"], dtype=np.float64).reshape(-1, len(names))
        base = np.asarray(h["base_pose"], dtype=np.float64).reshape(-1, 7)
        q = np.asarray(h["joint_positions"], dtype=np.float64).reshape(-1, num_dofs)
    except (KeyError, TypeError, ValueError) as e:
        raise GraspdError(f"{where} is malformed ({e}); docs/grasp_format.md gives its fields", "PARSE") from None
    if not (len(vals) == len(base) == len(q)) or not names or names[0] != "step":
        raise GraspdError(f"{where}: values, base_pose and joint_positions must have one row per recorded step, "
                          f"terms must start with 'step'", "PARSE")
    syn = grasp.extra.get("synthesis") or {}
    step = vals[:, 0]
    relaxed = syn.get("relaxed", True)
    terms = names[1:]
    computed = [t for t in terms if (t != "grasp" if relaxed else t not in ("task", "phys"))]
    bounds = {c["term"]: float(c["bound"]) for c in (grasp.extra.get("constraints") or {}).values()
              if isinstance(c, dict) and "term" in c and "bound" in c}
    return History(step.astype(np.int64), terms, vals[:, 1:], coarse_radius(syn, step), base, q, computed, bounds)


# ---- contact forces ------------------------------------------------------------------------

def contact_view(hand, obj, base, q, r=0.0):
    """The contact forces of a hand pose as the synthesis sees them: the penalty forces of
    hand.contact (paper eqs. 3-6, graspd.ContactParams' defaults at radius r [m], the hand and
    object at rest) on the hand's contact points that touch. Returns points (k, 3) [m], forces
    (k, 3) [N] on the object, normal (k,) [N]: the force's component against the surface
    normal (along -grad phi, into the object), all in the object frame."""
    from .contact import ContactParams

    res = hand.contact(obj, base, q, params=ContactParams(r=float(r)))
    f = res["forces"]
    on = np.flatnonzero(np.linalg.norm(f, axis=1) > 0)
    pts = hand.points_world(base, q)[on]
    _, grad = obj.sdf(pts)
    n = grad / np.maximum(np.linalg.norm(grad, axis=1, keepdims=True), 1e-12)
    return pts, f[on], -np.einsum("ij,ij->i", f[on], n)
