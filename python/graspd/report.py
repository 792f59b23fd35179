"""The results table of an evaluation: top-k by simulation displacement, per-object and
overall means, Markdown and CSV (docs/evaluation.md#the-results-table)."""

from __future__ import annotations

import math

import numpy as np

from ._capi import GraspdError

COLUMNS = [("CA [cm^2]", "ca_cm2"), ("IV [cm^3]", "iv_cm3"), ("CA/IV [cm^-1]", None), ("epsilon", "epsilon"),
           ("Vol", "volume"), ("SD [cm]", "sd_cm"), ("hold", "hold")]

#: Synthesis constraint counts (graspd.synthesize's Grasp.extra["constraints"], the grasp file's
#: grasps[].constraints): label, record key. A row counts the grasps whose status says met; the
#: tables show these columns only when some grasp carries a status.
CONSTRAINT_COLUMNS = [("task met", "task_met"), ("limit met", "limit_met")]
#: Columns shown only when some grasp carries the metric: the MuJoCo judge's hold rate (graspd.mj).
OPTIONAL_COLUMNS = [("MuJoCo hold", "mj_hold")]


def top_k(records, k):
    """The k grasps of each object with the lowest simulation displacement."""
    by_obj = {}
    for r in records:
        by_obj.setdefault(r["object"], []).append(r)
    out = []
    for rs in by_obj.values():
        if any("sd_cm" not in r for r in rs):
            raise GraspdError("--top-k ranks by simulation displacement: evaluate with the 'sd' metric")
        out += sorted(rs, key=lambda r: r["sd_cm"])[:k]
    return out


def summarize(records):
    """Rows per object and overall: means of the metrics, CA/IV as mean CA over mean IV, hold
    rate, and where grasps carry a synthesis constraint status the number that met each
    constraint ("task met", out of "task met of" grasps with a status; None without)."""
    groups = {}
    for r in records:
        groups.setdefault(r["object"], []).append(r)
    rows = []
    for name, rs in list(groups.items()) + [("overall", records)]:
        row = {"object": name, "grasps": len(rs)}
        for label, key in COLUMNS + OPTIONAL_COLUMNS:
            if key is None:
                continue
            vals = [float(r[key]) for r in rs if r.get(key) is not None]
            row[label] = float(np.mean(vals)) if vals else None
        for label, key in CONSTRAINT_COLUMNS:
            carried = [bool(r[key]) for r in rs if r.get(key) is not None]
            row[label] = sum(carried) if carried else None
            row[label + " of"] = len(carried)
        ca, iv = row.get("CA [cm^2]"), row.get("IV [cm^3]")
        row["CA/IV [cm^-1]"] = (ca / iv if iv else math.inf) if ca is not None and iv is not None else None
        rows.append(row)
    return rows


def _fmt(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return "inf" if math.isinf(v) else f"{v:.4g}"
    return str(v)


def _columns(rows):
    cons = [c for c, _ in CONSTRAINT_COLUMNS if any(r.get(c) is not None for r in rows)]
    opt = [c for c, _ in OPTIONAL_COLUMNS if any(r.get(c) is not None for r in rows)]
    return ["object", "grasps"] + [c for c, _ in COLUMNS] + opt + cons


def table_markdown(rows):
    cols = _columns(rows)
    lines = ["| " + " | ".join(cols).replace("hold", "hold rate") + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(r.get(c)) for c in cols) + " |")
    return "\n".join(lines)


def table_csv(rows):
    import csv
    import io

    cols = _columns(rows)
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow([c.replace("hold", "hold rate") for c in cols])
    for r in rows:
        w.writerow(["" if r.get(c) is None else r.get(c) for c in cols])
    return buf.getvalue()


#: The per-grasp columns of grasps.csv (graspd_cli eval).
RECORD_KEYS = ["object", "id", "ca_cm2", "iv_cm3", "iv_exact_cm3", "ca_over_iv", "epsilon", "volume", "num_contacts",
               "sd_cm", "sd_max_cm", "hold_passed", "hold", "seconds", "task_met", "limit_met", "mj_hold_passed", "mj_hold"]


def grasps_csv(records):
    """One line per grasp record: RECORD_KEYS, empty where a metric was not computed."""
    lines = [",".join(RECORD_KEYS)]
    lines += [",".join("" if r.get(k) is None else str(r.get(k)) for k in RECORD_KEYS) for r in records]
    return "\n".join(lines) + "\n"
