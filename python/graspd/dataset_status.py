"""`graspd.dataset.status`: where a dataset folder stands (docs/dataset.md), read from its
manifest and lock file only (no shard is read)."""

from __future__ import annotations

import json
from pathlib import Path

from ._capi import GraspdError
from .dataset_io import LOCK, _alive, read_manifest


def status(out_dir) -> dict:
    """{"spec_path", "units", "completed", "failed", "pending", "grasps", "accepted",
    "failures": [{key, error, attempts}], "running": lock info or None, "table"}."""
    m = read_manifest(out_dir)
    if m is None:
        raise GraspdError(f"{out_dir}: no dataset here (no manifest.json)", "IO")
    running = None
    lock = Path(out_dir) / LOCK
    if lock.exists():
        try:
            info = json.loads(lock.read_text() or "{}")
        except (OSError, ValueError):
            info = {}
        running = dict(info, alive=_alive(info))
    done = m["completed"]
    return dict(spec_path=m["spec_path"], spec_sha256=m["spec_sha256"], versions=m["versions"],
                units=len(m["units"]), completed=len(done), failed=len(m["failed"]),
                pending=len(m["units"]) - len(done) - len(m["failed"]),
                grasps=sum(d["grasps"] for d in done.values()), accepted=sum(d["accepted"] for d in done.values()),
                seconds=sum(sum(d["timings_s"].values()) for d in done.values()),
                failures=[dict(key=k, error=f["error"], attempts=f["attempts"]) for k, f in m["failed"].items()],
                running=running, table=m.get("table"))


def format_status(s: dict, out_dir) -> str:
    lines = [f"dataset {out_dir} (spec {s['spec_path']}, graspd {s['versions'].get('graspd')})",
             f"units: {s['units']} ({s['completed']} done, {s['failed']} failed, {s['pending']} pending)",
             f"grasps: {s['accepted']} accepted of {s['grasps']}"
             + (f" ({100.0 * s['accepted'] / s['grasps']:.1f}%)" if s["grasps"] else "")
             + f"; {s['seconds']:.1f} s of unit work"]
    r = s["running"]
    if r:
        state = "running" if r["alive"] else "not running (a stale lock; the next run replaces it)"
        lines.append(f"lock: pid {r.get('pid')} on {r.get('host')} since {r.get('since')}: {state}")
    t = s["table"]
    lines.append(f"table: {t['path']}, {t['rows']} rows of {t['units']} units" if t else "table: not written yet")
    if s["failures"]:
        lines.append(f"failed units ({len(s['failures'])}; rerun them with dataset run ... --retry-failed):")
        for f in s["failures"]:
            lines.append(f"  {f['key']} ({f['attempts']} attempt{'s' if f['attempts'] != 1 else ''}): "
                         f"{f['error'].splitlines()[0] if f['error'] else ''}")
    return "\n".join(lines)
