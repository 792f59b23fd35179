"""`graspd.dataset.summary`: the Markdown report of a dataset folder (docs/dataset.md#summary):
per-object yield, one PNG histogram per metric (accepted vs rejected), throughput and where the
time went, the failures with their errors, and a gallery of renders of accepted grasps. Read from
the manifest and grasps.parquet only; nothing is re-run."""

from __future__ import annotations

import math
import re
from pathlib import Path

from ._capi import GraspdError
from .dataset_read import by_object, load_dataset

#: the steps of a unit whose wall seconds the manifest records (docs/dataset.md#manifestjson)
STEPS = ("prepare", "synthesize", "evaluate")
REPORT = "report.md"


def summary(out_dir, report_dir=None, gallery=12, render_size=(240, 200), views=3, plots=True) -> dict:
    """Write REPORT_DIR/report.md (default DIR/report), its plots (plots/<metric>.png) and the
    gallery (gallery/NN-<object>.png: `gallery` accepted grasps, one per object in turn; 0: none;
    each graspd.render_grasp's picture of `views` views of render_size (w, h) pixels each).

    Returns {"report": path, "objects": [{object, units, done, failed, grasps, accepted, rate}],
    "grasps", "accepted", "plots": [paths], "gallery": [paths], "throughput": {...}}."""
    out = Path(out_dir)
    m, cols, joints = load_dataset(out)
    rep = Path(report_dir) if report_dir is not None else out / "report"
    rep.mkdir(parents=True, exist_ok=True)
    n = len(cols.get("accepted", []))
    accepted = [bool(a) for a in cols.get("accepted", [])]
    objects = _yield(m, cols)
    thr = throughput(m)
    plot_paths = _plots(m, cols, rep / "plots") if plots and n else []
    gal, gal_errors = _gallery(m, cols, joints, rep / "gallery", gallery, render_size, views) if gallery and n else ([], [])
    lines = _header(m, out, n, sum(accepted))
    lines += _yield_md(objects)
    lines += _throughput_md(thr)
    lines += ["## Metric distributions", ""]
    if plot_paths:
        lines += ["Accepted (blue) and rejected (orange) grasps; the count of missing or non-finite values "
                  "is in each plot's title.", ""]
        lines += [f"![{p.stem}]({p.relative_to(rep).as_posix()})" for p in plot_paths] + [""]
    else:
        lines += ["(no grasps yet)" if not n else "(plots not drawn)", ""]
    lines += _failures_md(m)
    lines += ["## Gallery of accepted grasps", ""]
    if gal:
        for p, cap in gal:
            lines += [f"![{p.stem}]({p.relative_to(rep).as_posix()})", "", cap, ""]
    else:
        lines += ["(no accepted grasps)" if not any(accepted) else "(gallery not drawn)", ""]
    for e in gal_errors:
        lines += [f"- render failed: {e}"]
    path = rep / REPORT
    path.write_text("\n".join(lines).rstrip() + "\n")
    return dict(report=path, objects=objects, grasps=n, accepted=sum(accepted), plots=plot_paths,
                gallery=[p for p, _ in gal], gallery_errors=gal_errors, throughput=thr)


def _yield(m, cols):
    units = {}
    for u in m["units"]:
        units.setdefault(u["object"], []).append(u["key"])
    acc = cols.get("accepted", [])
    out = []
    for o, rows in by_object(m, cols):
        keys = units.get(o, [])
        a = sum(1 for i in rows if acc[i])
        out.append(dict(object=o, units=len(keys), done=sum(k in m["completed"] for k in keys),
                        failed=sum(k in m["failed"] for k in keys), grasps=len(rows), accepted=a,
                        rate=a / len(rows) if rows else None))
    return out


def throughput(m) -> dict:
    """Figures of the completed units from the manifest: wall seconds of each step (summed over
    units, as measured in the workers), CPU seconds, and accepted grasps per worker-minute."""
    done = list(m["completed"].values())
    steps = {s: sum(d["timings_s"].get(s, 0.0) for d in done) for s in STEPS}
    for d in done:  # a step this module does not know, should a later version record one
        for s, v in d["timings_s"].items():
            if s not in steps:
                steps[s] = steps.get(s, 0.0) + v
    wall = sum(steps.values())
    cpu = sum(d.get("cpu_s") or 0.0 for d in done)
    grasps = sum(d["grasps"] for d in done)
    acc = sum(d["accepted"] for d in done)
    finished = sorted(d["finished"] for d in done if d.get("finished"))
    return dict(units=len(done), grasps=grasps, accepted=acc, steps_s=steps, wall_s=wall, cpu_s=cpu,
                accepted_per_worker_min=60.0 * acc / wall if wall > 0 else None,
                created=m.get("created"), last_finished=finished[-1] if finished else None)


def _header(m, out, n, n_acc):
    ev = m["spec"]["evaluation"]
    return [f"# Dataset report: {out}", "",
            f"- spec: `{m['spec_path']}` (sha256 `{m['spec_sha256'][:12]}`), graspd {m['versions'].get('graspd')}, "
            f"created {m.get('created')}",
            f"- hand: `{m['hand']['urdf']}` ({len(m['hand']['joint_names'])} joints)",
            f"- units: {len(m['units'])} ({len(m['completed'])} done, {len(m['failed'])} failed, "
            f"{len(m['units']) - len(m['completed']) - len(m['failed'])} pending)",
            f"- grasps: {n_acc} accepted of {n}" + (f" ({100.0 * n_acc / n:.1f}%)" if n else ""),
            f"- metrics: {', '.join(ev['metrics'])}; rule: `{ev['accept']}`", ""]


def _yield_md(objects):
    lines = ["## Yield per object", "", "| object | units | done | failed | grasps | accepted | rate |",
             "|---|---|---|---|---|---|---|"]
    for o in objects:
        rate = "-" if o["rate"] is None else f"{100.0 * o['rate']:.1f}%"
        lines.append(f"| `{o['object']}` | {o['units']} | {o['done']} | {o['failed']} | {o['grasps']} | "
                     f"{o['accepted']} | {rate} |")
    g, a = sum(o["grasps"] for o in objects), sum(o["accepted"] for o in objects)
    lines.append(f"| all | {sum(o['units'] for o in objects)} | {sum(o['done'] for o in objects)} | "
                 f"{sum(o['failed'] for o in objects)} | {g} | {a} | "
                 + (f"{100.0 * a / g:.1f}% |" if g else "- |"))
    return lines + [""]


def _throughput_md(t):
    lines = ["## Throughput", ""]
    if not t["units"]:
        return lines + ["(no completed unit)", ""]
    u, g = t["units"], max(t["grasps"], 1)
    lines += ["Wall seconds of each step as measured in the workers, summed over the completed units "
              "(a resumed unit counts its last attempt only):", "",
              "| step | total [s] | per unit [s] | per grasp [s] | share |", "|---|---|---|---|---|"]
    for s, v in t["steps_s"].items():
        share = f"{100.0 * v / t['wall_s']:.1f}%" if t["wall_s"] > 0 else "-"
        lines.append(f"| {s} | {v:.2f} | {v / u:.3f} | {v / g:.3f} | {share} |")
    lines.append(f"| all steps | {t['wall_s']:.2f} | {t['wall_s'] / u:.3f} | {t['wall_s'] / g:.3f} | 100% |")
    lines += ["", f"- CPU seconds of the workers: {t['cpu_s']:.2f} ({t['cpu_s'] / u:.3f} per unit, "
                  f"{t['cpu_s'] / g:.3f} per grasp)"]
    if t["accepted_per_worker_min"] is not None:
        lines.append(f"- accepted grasps per worker-minute: {t['accepted_per_worker_min']:.2f} "
                     f"(N workers in parallel give about N times this)")
    lines.append(f"- dataset created {t['created']}, last unit finished {t['last_finished']} (the span includes "
                 f"any pause between resumed runs)")
    return lines + [""]


def _failures_md(m):
    lines = ["## Failures", ""]
    if not m["failed"]:
        return lines + ["(none)", ""]
    lines += [f"{len(m['failed'])} units failed; run them again with `graspd_cli dataset run SPEC -o DIR "
              f"--retry-failed`.", ""]
    for k, f in m["failed"].items():
        err = (f.get("error") or "").strip()
        first = err.splitlines()[0] if err else "(no message)"
        a = f.get("attempts", 1)
        lines.append(f"- `{k}` ({a} attempt{'s' if a != 1 else ''}, {f.get('finished')}): {first}")
        if len(err.splitlines()) > 1:
            lines += ["", "  ```", *("  " + x for x in err.splitlines()), "  ```", ""]
    return lines + [""]


def _values(cols, name):
    return [None if v is None or (isinstance(v, float) and not math.isfinite(v)) else v for v in cols[name]]


def _plots(m, cols, folder):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    folder.mkdir(parents=True, exist_ok=True)
    acc = [bool(a) for a in cols["accepted"]]
    paths = []
    for name in m["metric_names"]:
        vals = _values(cols, name)
        missing = sum(v is None for v in vals)
        fig = Figure(figsize=(5, 3.2), dpi=100)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        groups = [("accepted", [v for v, a in zip(vals, acc) if a and v is not None], "tab:blue"),
                  ("rejected", [v for v, a in zip(vals, acc) if not a and v is not None], "tab:orange")]
        if m["metric_kinds"].get(name) == "bool":
            for j, (label, vs, c) in enumerate(groups):
                counts = [sum(1 for v in vs if not v), sum(1 for v in vs if v)]
                ax.bar([x + (j - 0.5) * 0.4 for x in (0, 1)], counts, width=0.4, label=label, color=c)
            ax.set_xticks([0, 1], ["false", "true"])
            ax.set_ylabel("grasps")
        else:
            allv = [float(v) for _, vs, _ in groups for v in vs]
            if allv:
                lo, hi = min(allv), max(allv)
                if hi <= lo:
                    lo, hi = lo - 0.5, hi + 0.5
                bins = [lo + (hi - lo) * i / 20 for i in range(21)]
                for label, vs, c in groups:
                    if vs:
                        ax.hist([float(v) for v in vs], bins=bins, alpha=0.6, label=label, color=c)
            else:
                ax.text(0.5, 0.5, "no finite value", ha="center", va="center", transform=ax.transAxes)
            ax.set_ylabel("grasps")
        ax.set_xlabel(name)
        ax.set_title(f"{name} ({len(vals)} grasps, {missing} missing)", fontsize=10)
        if any(vs for _, vs, _ in groups):
            ax.legend(fontsize=8)
        fig.tight_layout()
        p = folder / f"{_safe(name)}.png"
        fig.savefig(p)
        paths.append(p)
    return paths


def _safe(s):
    return re.sub(r"[^A-Za-z0-9._-]+", "_", s).strip("_") or "x"


def _pick(m, cols, count):
    """Row indices of up to `count` accepted grasps: each object's first accepted in turn."""
    queues = [[i for i in rows if cols["accepted"][i]] for _, rows in by_object(m, cols)]
    picked = []
    while len(picked) < count and any(queues):
        for q in queues:
            if q and len(picked) < count:
                picked.append(q.pop(0))
    return picked


def _gallery(m, cols, joints, folder, count, size, views):
    from .grasps import Grasp
    from .hand import Hand
    from .mesh import ExactMesh
    from .render import render_grasp

    rows = _pick(m, cols, count)
    if not rows:
        return [], []
    h = m["hand"]
    kw = dict(base_link=h.get("base_link"), geometry=h.get("geometry", "collision"), n_points=0)
    if h.get("package_dirs"):
        kw["package_dirs"] = h["package_dirs"]
    try:
        hand = Hand.from_urdf(h["urdf"], **kw)
    except GraspdError as e:
        return [], [f"the hand {h['urdf']}: {e}"]
    folder.mkdir(parents=True, exist_ok=True)
    meshes, out, errors = {}, [], []
    for k, i in enumerate(rows):
        try:
            key = (cols["mesh"][i], cols["mesh_scale"][i])
            if key not in meshes:
                meshes[key] = ExactMesh.from_file(*key)
            g = Grasp(cols["base_position"][i], cols["base_quaternion_xyzw"][i],
                      dict(zip(joints, cols["joints"][i])), id=cols["id"][i])
            p = folder / f"{k:02d}-{_safe(Path(cols['object'][i]).stem)}.png"
            render_grasp(hand, meshes[key], g, p, size=tuple(size), views=views)
        except (GraspdError, OSError, ValueError) as e:
            errors.append(f"{cols['unit'][i]} grasp {cols['grasp'][i]}: {e}")
            continue
        mets = [f"{n} {cols[n][i]:.3g}" for n in m["metric_names"][:4]
                if isinstance(cols[n][i], float) and math.isfinite(cols[n][i])]
        out.append((p, f"`{cols['unit'][i]}` grasp {cols['grasp'][i]} (seed {cols['seed'][i]})"
                    + (": " + ", ".join(mets) if mets else "")))
    return out, errors
