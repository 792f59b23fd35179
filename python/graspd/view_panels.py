"""The viewer's panels as text and its colour scale (graspd.viewer; no viser here)."""

from __future__ import annotations

import numpy as np

from .view_data import METRIC_LABELS


def force_colors(normal):
    """RGB (k, 3) uint8 of normal forces [N] (k,): blue (the smallest) through green and yellow
    to red (the largest of the grasp)."""
    stops = np.array([[40, 60, 220], [40, 200, 120], [250, 220, 40], [220, 40, 30]], dtype=np.float64)
    n = np.asarray(normal, dtype=np.float64)
    t = n / n.max() if len(n) and n.max() > 0 else np.zeros_like(n)
    x = np.clip(t, 0, 1) * (len(stops) - 1)
    i = np.minimum(x.astype(int), len(stops) - 2)
    w = (x - i)[:, None]
    return ((1 - w) * stops[i] + w * stops[i + 1]).astype(np.uint8)


def details_text(it):
    """Markdown: the grasp's name, its metrics, final losses and constraint status."""
    g = it.grasp
    lines = [f"**{it.object_name} / {g.id}**" + (f" (unit {it.unit})" if it.unit else "")]
    r = it.record or {}
    rows = [(label, r[k]) for k, label in METRIC_LABELS if r.get(k) is not None]
    if "accepted" in r:
        rows.append(("accepted", r["accepted"]))
    losses = g.extra.get("losses") or {}
    rows += [(f"loss {k}", v) for k, v in losses.items()]
    for name, c in (g.extra.get("constraints") or {}).items():
        if isinstance(c, dict) and "value" in c:
            verdict = "met" if c.get("met") else "missed"
            rows.append((f"{name} constraint", f"{c['value']:.3g} <= {c['bound']:.3g}: {verdict}"))
    if rows:
        lines += ["", "| | |", "|---|---|"] + [f"| {a} | {_fmt(b)} |" for a, b in rows]
    else:
        lines.append("\nno metrics: evaluate with graspd_cli eval (records.json next to the file is read)")
    return "\n".join(lines)


def _fmt(v):
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def step_text(hist, k, it):
    """Markdown: recorded step k of a History (view_data.History): the step, r, the terms the
    synthesis computes with the constraint bounds."""
    r = "not recorded" if hist.r is None else f"{hist.r[k] * 1e3:.4g} mm"
    lines = [f"**step {hist.step[k]}** of {(it.grasp.extra.get('synthesis') or {}).get('steps', '?')}, "
             f"coarse-to-fine r = {r}", "", "| term | value | bound |", "|---|---|---|"]
    for j, t in enumerate(hist.names):
        if t in hist.computed:
            b = hist.bounds.get(t)
            mark = "" if b is None else f"{b:.3g} ({'met' if hist.terms[k, j] <= b else 'missed'})"
            lines.append(f"| {t} | {hist.terms[k, j]:.4g} | {mark} |")
    return "\n".join(lines)
