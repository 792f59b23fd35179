"""DIR/grasps.parquet (docs/dataset.md#graspsparquet): one row per grasp of every completed
unit, in plan order, built from the shards (each checked against the manifest's checksum)."""

from __future__ import annotations

import io
import json
from pathlib import Path

from ._capi import GraspdError
from .dataset_io import sha256_bytes, write_atomic
from .dataset_spec import INT_FIELDS

TABLE = "grasps.parquet"


def _pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ModuleNotFoundError:
        raise GraspdError("the dataset table needs pyarrow: pip install 'graspd[dataset]'") from None
    return pa, pq


def table_rows(out_dir, manifest):
    """The rows of the table as a dict of columns (lists), read from the completed shards."""
    from .dataset_unit import rule_values

    names = manifest["metric_names"]
    joints = manifest["hand"]["joint_names"]
    cols = {c: [] for c in ("unit", "object", "source", "mesh", "mesh_sha256", "scale", "mesh_scale", "grasp", "id",
                            "seed", "base_position", "base_quaternion_xyzw", "joints", "pregrasp_joints",
                            "squeeze_joints")}
    cols.update({n: [] for n in names})
    cols["accepted"] = []
    for u in manifest["units"]:
        done = manifest["completed"].get(u["key"])
        if done is None:
            continue
        b = (Path(out_dir) / u["shard"]).read_bytes()
        if sha256_bytes(b) != done["shard_sha256"]:
            raise GraspdError(f"{u['shard']}: the shard fails its checksum; run the dataset again to redo it")
        shard = json.loads(b)
        for k, g in enumerate(shard["grasps"]):
            for c, v in (("unit", u["key"]), ("object", u["object"]), ("source", u["source"]), ("mesh", u["mesh"]),
                         ("mesh_sha256", u["mesh_sha256"]), ("scale", u["scale"]), ("mesh_scale", u["mesh_scale"]),
                         ("grasp", k), ("id", g.get("id")), ("seed", g.get("seed")),
                         ("base_position", g["base_position"]), ("base_quaternion_xyzw", g["base_quaternion_xyzw"]),
                         ("accepted", bool(g["accepted"]))):
                cols[c].append(v)
            for c, key in (("joints", "joint_positions"), ("pregrasp_joints", "pregrasp_joint_positions"),
                           ("squeeze_joints", "squeeze_joint_positions")):
                jp = g.get(key)
                cols[c].append(None if jp is None else [float(jp[j]) for j in joints])
            vals = rule_values(g, g["metrics"], {n: None for n in names})
            for n in names:
                cols[n].append(vals[n])
    return cols


def write_table(out_dir, manifest) -> dict:
    """Write DIR/grasps.parquet atomically; returns the manifest's `table` entry."""
    pa, pq = _pyarrow()
    cols = table_rows(out_dir, manifest)
    kinds = {n: k for n, k in manifest["metric_kinds"].items()}
    f64, lst = pa.float64(), pa.list_(pa.float64())
    types = dict(unit=pa.string(), object=pa.string(), source=pa.string(), mesh=pa.string(), mesh_sha256=pa.string(),
                 scale=f64, mesh_scale=f64, grasp=pa.int32(), id=pa.string(), seed=pa.int64(), base_position=lst,
                 base_quaternion_xyzw=lst, joints=lst, pregrasp_joints=lst, squeeze_joints=lst, accepted=pa.bool_())
    for n in manifest["metric_names"]:
        types[n] = pa.bool_() if kinds[n] == "bool" else pa.int64() if n in INT_FIELDS else f64
    arrays = {}
    for c, v in cols.items():
        if types[c] == f64:
            v = [None if x is None else float(x) for x in v]
        arrays[c] = pa.array(v, type=types[c])
    meta = {b"graspd_joint_names": json.dumps(manifest["hand"]["joint_names"]).encode(),
            b"graspd_spec_sha256": manifest["spec_sha256"].encode()}
    table = pa.table(arrays).replace_schema_metadata(meta)
    buf = io.BytesIO()
    pq.write_table(table, buf)
    data = buf.getvalue()
    write_atomic(Path(out_dir) / TABLE, data)
    return dict(path=TABLE, rows=table.num_rows, units=len(manifest["completed"]), sha256=sha256_bytes(data))
