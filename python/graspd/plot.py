"""Plots of synthesis and evaluation (matplotlib, the `plot` extra; docs/plots.md): a grasp's loss
terms and constraints against the optimisation steps (its `history`), histograms of an
evaluation's metrics, and an animation of one grasp's optimisation (graspd.render's pictures).

Figures are matplotlib.figure.Figure objects drawn on the Agg canvas: no pyplot, so the
caller's backend and global state are left alone."""

from __future__ import annotations

import os

import numpy as np

from ._capi import GraspdError

#: Axis labels of the evaluation records' metrics (graspd.evaluate; docs/evaluation.md).
METRIC_LABELS = {
    "ca_cm2": "CA [cm^2]", "iv_cm3": "IV [cm^3]", "iv_exact_cm3": "IV exact [cm^3]", "ca_over_iv": "CA/IV [cm^-1]",
    "epsilon": "epsilon", "volume": "Vol", "num_contacts": "contacts", "sd_cm": "SD [cm]", "sd_max_cm": "SD max [cm]",
    "hold_passed": "hold-test directions passed", "hold": "hold (all six)", "seconds": "seconds per grasp",
    "task_met": "task constraint met", "limit_met": "limit constraint met",
    "mj_hold_passed": "MuJoCo directions passed", "mj_hold": "MuJoCo hold", "self_penetration_cm": "self-penetration [cm]",
}


def _figure(nplots, ncols=3, panel=(3.6, 2.6)):
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise GraspdError("graspd's plots need matplotlib: pip install 'graspd[plot]'") from None
    ncols = max(1, min(ncols, nplots))
    nrows = -(-nplots // ncols)
    fig = Figure(figsize=(panel[0] * ncols, panel[1] * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(nrows, ncols, k + 1) for k in range(nplots)]
    return fig, axes


def _save(fig, path):
    if path is not None:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        fig.savefig(path, dpi=110)


def _grasp_list(grasps):
    if hasattr(grasps, "grasps"):  # a GraspFile
        grasps = grasps.grasps
    if not isinstance(grasps, (list, tuple)):
        grasps = [grasps]
    return list(grasps)


def history_of(grasp):
    """A grasp's synthesis history as arrays: {"step" (H,), "terms" {name: (H,)}, "base_pose"
    (H, 7), "joint_positions" (H, num_dofs)} (docs/grasp_format.md "history"); GraspdError when
    it has none or the record is malformed."""
    h = (grasp.extra or {}).get("history")
    where = f"grasp {grasp.id!r}" if grasp.id is not None else "the grasp"
    if not h:
        raise GraspdError(f"{where} has no history: synthesize with history_every=K (graspd_cli synth "
                          f"--history-every K)")
    try:
        names = list(h["terms"])
        vals = np.asarray(h["values"], dtype=np.float64).reshape(-1, len(names))
        base = np.asarray(h["base_pose"], dtype=np.float64).reshape(-1, 7)
        joints = np.asarray(h["joint_positions"], dtype=np.float64)
        joints = joints.reshape(len(base), -1)
    except (KeyError, TypeError, ValueError) as e:
        raise GraspdError(f"{where}: malformed history ({e}); expected every, terms, values, base_pose, "
                          f"joint_positions") from None
    if names[0] != "step" or len(vals) != len(base):
        raise GraspdError(f"{where}: malformed history: terms must start with 'step' and values, base_pose and "
                          f"joint_positions have one row per record ({len(vals)}, {len(base)})")
    return {"step": vals[:, 0], "terms": {n: vals[:, i] for i, n in enumerate(names) if i}, "base_pose": base,
            "joint_positions": joints}


def _radius_schedule(grasp, steps):
    """The level-set offset r [m] at each step (graspd.view_data.coarse_radius), where the grasp
    ran the coarse-to-fine schedule (else None)."""
    from .view_data import coarse_radius

    s = (grasp.extra or {}).get("synthesis") or {}
    if not s.get("coarse_to_fine") or not s.get("r0"):
        return None
    return coarse_radius(dict(s, steps=s.get("steps", steps[-1])), steps)


def plot_history(grasps, path=None, *, terms=None, log=True, max_grasps=20):
    """Loss terms and constraints against the optimisation steps of one grasp or several (a
    Grasp, a list, or a GraspFile; those without a history are skipped, up to max_grasps drawn).

    One panel per loss term (terms: a subset of graspd.TERMS; default those not zero throughout),
    one per MDMM constraint (the term against its bound, docs/method.md#optimisation) and, for
    grasps synthesised coarse-to-fine, the radius r [m]. log: logarithmic y axes. path: also
    save (the format from its extension). Returns the matplotlib Figure."""
    gs = [g for g in _grasp_list(grasps) if (g.extra or {}).get("history")]
    if not gs:
        raise GraspdError("no grasp has a history: synthesize with history_every=K (graspd_cli synth "
                          "--history-every K)")
    gs = gs[:max_grasps]
    hist = [history_of(g) for g in gs]
    names = list(terms) if terms is not None else [n for n in hist[0]["terms"]
                                                    if any(np.any(h["terms"].get(n, 0) != 0) for h in hist)]
    unknown = [n for n in names if n not in hist[0]["terms"]]
    if unknown:
        raise GraspdError(f"unknown loss term(s) {unknown}; the history has {list(hist[0]['terms'])}")
    cons = [c for c in ("task", "limit") if any(c in (g.extra or {}).get("constraints", {}) for g in gs)]
    radii = [_radius_schedule(g, h["step"]) for g, h in zip(gs, hist)]
    panels = names + [f"constraint:{c}" for c in cons] + (["r"] if any(r is not None for r in radii) else [])
    fig, axes = _figure(len(panels))
    single = len(gs) == 1
    for ax, p in zip(axes, panels):
        for k, (g, h) in enumerate(zip(gs, hist)):
            label = g.id if not single else None
            kw = dict(lw=1.4 if single else 0.9, alpha=1.0 if single else 0.7, color=f"C{k % 10}", label=label)
            if p == "r":
                if radii[k] is not None:
                    ax.plot(h["step"], radii[k] * 100, **kw)
            elif p.startswith("constraint:"):
                c = (g.extra or {}).get("constraints", {}).get(p.split(":")[1])
                if c and c["term"] in h["terms"]:
                    ax.plot(h["step"], h["terms"][c["term"]], **kw)
                    ax.axhline(c["bound"], color="k", ls="--", lw=0.8)
            else:
                y = h["terms"][p]
                ax.plot(h["step"], y, **kw)
        if p == "r":
            ax.set_title("coarse-to-fine radius r [cm]", fontsize=9)
        elif p.startswith("constraint:"):
            c = next(g.extra["constraints"][p.split(":")[1]] for g in gs if p.split(":")[1] in g.extra.get(
                "constraints", {}))
            ax.set_title(f"{p.split(':')[1]} constraint: {c['term']} (dashed: bound)", fontsize=9)
        else:
            ax.set_title(f"loss term: {p}", fontsize=9)
        if log and p != "r" and ax.lines and all(np.all(np.asarray(ln.get_ydata(), dtype=float) > 0) for ln in ax.lines):
            ax.set_yscale("log")
        ax.set_xlabel("step", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    if not single and len(gs) <= 10:
        axes[0].legend(fontsize=6, ncol=2)
    title = f"grasp {gs[0].id}" if single and gs[0].id is not None else f"{len(gs)} grasps"
    fig.suptitle(f"synthesis history, {title}", fontsize=10)
    _save(fig, path)
    return fig


def load_records(path):
    """Evaluation records from what `graspd_cli eval` writes: its output folder, records.json, or
    grasps.csv (docs/evaluation.md). Returns a list of dicts."""
    import csv
    import json

    p = os.fspath(path)
    if os.path.isdir(p):
        p = os.path.join(p, "records.json")
    if not os.path.exists(p):
        raise GraspdError(f"{p}: no such file (an evaluation folder holds records.json)")
    if p.endswith(".csv"):
        with open(p, newline="") as f:
            rows = list(csv.DictReader(f))
        return [{k: _csv_value(v) for k, v in r.items()} for r in rows]
    try:
        with open(p) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise GraspdError(f"{p}: not readable as JSON ({e})") from None
    if not isinstance(data, list) or not all(isinstance(r, dict) for r in data):
        raise GraspdError(f"{p}: not evaluation records (expected a list of objects, as records.json)")
    return data


def _csv_value(v):
    if v in ("", None):
        return None
    if v in ("True", "False"):
        return v == "True"
    try:
        return float(v)
    except ValueError:
        return v


def plot_metrics(records, path=None, *, metrics=None, bins=20):
    """Histograms of each metric of evaluation records (graspd.evaluate's, or load_records'), one
    panel per metric (metrics: record keys; default every numeric or yes/no key but seconds);
    yes/no metrics as two bars. Returns the matplotlib Figure."""
    if isinstance(records, (str, os.PathLike)):
        records = load_records(records)
    records = [r for r in records if isinstance(r, dict)]
    if not records:
        raise GraspdError("no evaluation records to plot")
    skip = {"object", "id", "seconds"}
    keys = list(metrics) if metrics is not None else [
        k for k in dict.fromkeys(k for r in records for k in r) if k not in skip and any(
            isinstance(r.get(k), (int, float, bool, np.number)) for r in records)]
    if not keys:
        raise GraspdError("the records carry no numeric metric")
    fig, axes = _figure(len(keys))
    objects = sorted({str(r.get("object")) for r in records})
    for ax, k in zip(axes, keys):
        vals = [r.get(k) for r in records if r.get(k) is not None]
        if vals and all(isinstance(v, (bool, np.bool_)) for v in vals):
            yes = sum(bool(v) for v in vals)
            ax.bar(["no", "yes"], [len(vals) - yes, yes], color=["C3", "C2"])
        else:
            x = np.asarray([float(v) for v in vals if isinstance(v, (int, float, np.number))], dtype=np.float64)
            x = x[np.isfinite(x)]
            if len(x):
                ax.hist(x, bins=bins, color="C0", alpha=0.85)
                ax.axvline(float(np.mean(x)), color="k", ls="--", lw=0.8)
        ax.set_title(f"{METRIC_LABELS.get(k, k)} (n = {len(vals)})", fontsize=9)
        ax.set_ylabel("grasps", fontsize=8)
        ax.tick_params(labelsize=7)
    names = ", ".join(objects[:4]) + (f" and {len(objects) - 4} more" if len(objects) > 4 else "")
    fig.suptitle(f"evaluation of {len(records)} grasps ({names}); dashed: mean", fontsize=10)
    _save(fig, path)
    return fig
