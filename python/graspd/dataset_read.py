"""Reading a finished dataset folder (docs/dataset.md#the-output-folder) for the report and the
exports: the manifest and DIR/grasps.parquet, the table checked against the manifest's sha256 so
that nothing corrupt or stale is read. Nothing is re-run."""

from __future__ import annotations

import json
from pathlib import Path

from ._capi import GraspdError
from .dataset_io import read_manifest, sha256_bytes


def load_dataset(out_dir):
    """(manifest, table as {column: list}, joint_names) of a dataset folder.

    The table is {} when no unit has completed yet. Raises GraspdError naming the folder or file
    when there is no dataset, the table is missing, or it does not match the manifest."""
    out = Path(out_dir)
    if not out.is_dir():
        raise GraspdError(f"{out_dir}: no such folder", "IO")
    m = read_manifest(out)
    if m is None:
        raise GraspdError(f"{out_dir}: no dataset here (no manifest.json)", "IO")
    t = m.get("table")
    if not t:
        if m["completed"]:
            raise GraspdError(f"{out_dir}: the manifest lists completed units but no table; run the dataset "
                              f"again to write {out / 'grasps.parquet'}", "IO")
        return m, {}, list(m["hand"]["joint_names"])
    path = out / t["path"]
    try:
        data = path.read_bytes()
    except OSError as e:
        raise GraspdError(f"{path}: cannot read the dataset table ({e.strerror}); run the dataset again to "
                          f"rewrite it", "IO") from None
    if sha256_bytes(data) != t["sha256"]:
        raise GraspdError(f"{path}: the table does not match the manifest's checksum (changed or damaged); run "
                          f"the dataset again to rewrite it", "IO")
    from .dataset_table import _pyarrow

    pa, pq = _pyarrow()
    table = pq.read_table(pa.BufferReader(data))
    meta = table.schema.metadata or {}
    joints = json.loads(meta[b"graspd_joint_names"]) if b"graspd_joint_names" in meta else m["hand"]["joint_names"]
    return m, table.to_pydict(), list(joints)


def by_object(manifest, cols):
    """[(object id, [row indices])] in plan order, every object of the unit list (possibly no rows)."""
    order = list(dict.fromkeys(u["object"] for u in manifest["units"]))
    rows = {o: [] for o in order}
    for i, o in enumerate(cols.get("object", [])):
        rows.setdefault(o, []).append(i)
    return [(o, rows[o]) for o in rows]
