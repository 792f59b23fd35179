"""`graspd.dataset.export`: the grasps of a dataset folder in other layouts (docs/dataset.md#export),
read from grasps.parquet (checked against the manifest), nothing re-run.

- "dexgraspnet": DexGraspNet's dataset layout: OUT/<object>.npy per object, a list of dicts
  {"scale": float, "qpos": {"WRJTx", "WRJTy", "WRJTz", "WRJRx", "WRJRy", "WRJRz", joint name: value}}
  (as PKU-EPIC/DexGraspNet grasp_generation/scripts/validate_grasps.py writes and reads it; the
  root rotation as transforms3d's euler angles, axes "sxyz"), plus OUT/index.json.
- "npz": one NPZ of plain arrays (no pickles)."""

from __future__ import annotations

import hashlib
import io
import json
import math
import re
from pathlib import Path

import numpy as np

from ._capi import GraspdError
from .dataset_io import write_atomic
from .dataset_read import by_object, load_dataset

FORMATS = ("dexgraspnet", "npz")
TRANSLATION_NAMES = ("WRJTx", "WRJTy", "WRJTz")
ROTATION_NAMES = ("WRJRx", "WRJRy", "WRJRz")
INDEX = "index.json"


def export(out_dir, out, format="dexgraspnet", accepted_only=True) -> dict:
    """Export the grasps of dataset folder `out_dir` to `out` (a folder for "dexgraspnet", a file
    for "npz"). accepted_only: only the grasps the rule accepted (default), else every grasp.
    Returns {"format", "out", "grasps", "files"}."""
    if format not in FORMATS:
        raise GraspdError(f"unknown export format {format!r}; the formats are {', '.join(FORMATS)}", "INVALID")
    m, cols, joints = load_dataset(out_dir)
    rows = [i for i, a in enumerate(cols.get("accepted", [])) if a or not accepted_only]
    if format == "npz":
        return _npz(m, cols, joints, rows, Path(out), accepted_only)
    return _dexgraspnet(m, cols, joints, rows, Path(out), accepted_only)


def quat_to_matrix(q_xyzw):
    """(3, 3) rotation of a unit quaternion (x, y, z, w); normalised first."""
    x, y, z, w = np.asarray(q_xyzw, dtype=np.float64) / np.linalg.norm(q_xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_to_euler_sxyz(R):
    """(ax, ay, az) with R = Rz(az) Ry(ay) Rx(ax): static axes x, y, z, transforms3d's
    mat2euler(R, axes="sxyz") (the convention DexGraspNet saves WRJRx/y/z in)."""
    R = np.asarray(R, dtype=np.float64)
    cy = math.hypot(R[0, 0], R[1, 0])
    if cy > 4 * np.finfo(np.float64).eps:
        return math.atan2(R[2, 1], R[2, 2]), math.atan2(-R[2, 0], cy), math.atan2(R[1, 0], R[0, 0])
    return math.atan2(-R[1, 2], R[1, 1]), math.atan2(-R[2, 0], cy), 0.0


def _file_names(objects):
    """{object id: file stem}: the id with every character but [A-Za-z0-9._-] as '-', made unique."""
    stems, used = {}, set()
    for o in objects:
        s = re.sub(r"[^A-Za-z0-9._-]+", "-", o).strip("-") or "object"
        if s in used:
            s = f"{s}-{hashlib.sha256(o.encode()).hexdigest()[:8]}"
        used.add(s)
        stems[o] = s
    return stems


def _dexgraspnet(m, cols, joints, rows, out, accepted_only):
    if out.exists() and not out.is_dir():
        raise GraspdError(f"{out}: exists and is not a folder (the dexgraspnet export writes a folder)", "IO")
    out.mkdir(parents=True, exist_ok=True)
    keep, every = set(rows), dict(by_object(m, cols))
    groups = [(o, [i for i in r if i in keep]) for o, r in every.items() if r]
    stems = _file_names([o for o, _ in groups])
    objects, files = [], []
    for o, idx in groups:
        data = []
        for i in idx:
            qpos = {n: float(v) for n, v in zip(joints, cols["joints"][i])}
            qpos.update(zip(ROTATION_NAMES, matrix_to_euler_sxyz(quat_to_matrix(cols["base_quaternion_xyzw"][i]))))
            qpos.update(zip(TRANSLATION_NAMES, map(float, cols["base_position"][i])))
            data.append(dict(scale=float(cols["mesh_scale"][i]), qpos=qpos))
        buf = io.BytesIO()
        np.save(buf, np.array(data, dtype=object), allow_pickle=True)
        p = out / f"{stems[o]}.npy"
        write_atomic(p, buf.getvalue())
        files.append(p)
        first = every[o][0]
        objects.append(dict(file=p.name, object=o, mesh=cols["mesh"][first], mesh_sha256=cols["mesh_sha256"][first],
                            grasps=[dict(unit=cols["unit"][i], id=cols["id"][i], grasp=cols["grasp"][i],
                                         seed=cols["seed"][i], scale=cols["scale"][i], accepted=cols["accepted"][i])
                                    for i in idx]))
    index = dict(format="graspd-dexgraspnet-export", version=1, spec_sha256=m["spec_sha256"],
                 accepted_only=accepted_only,
                 hand=dict(urdf=m["hand"]["urdf"], base_link=m["hand"].get("base_link"), joint_names=joints),
                 frames=("qpos WRJTx/y/z [m] and WRJRx/y/z [rad] (transforms3d euler, axes 'sxyz': R = Rz Ry Rx) "
                         "are the pose of the hand's root link in the frame of the object's mesh file scaled by "
                         "'scale' (nothing recentred or normalised); joints [rad or m] by URDF joint name"),
                 objects=objects)
    write_atomic(out / INDEX, (json.dumps(index, indent=1) + "\n").encode())
    return dict(format="dexgraspnet", out=out, grasps=len(rows), files=files + [out / INDEX])


def _npz(m, cols, joints, rows, out, accepted_only):
    if out.is_dir():
        raise GraspdError(f"{out}: is a folder (the npz export writes one file, e.g. {out / 'grasps.npz'})", "IO")
    out.parent.mkdir(parents=True, exist_ok=True)
    n, nj = len(rows), len(joints)
    order = [o for o, r in by_object(m, cols) if r]
    first = {o: r[0] for o, r in by_object(m, cols) if r}
    oi = {o: k for k, o in enumerate(order)}

    def f64(name, width):
        a = np.full((n, width), np.nan)
        for k, i in enumerate(rows):
            if cols[name][i] is not None:
                a[k] = cols[name][i]
        return a

    names = list(m["metric_names"])
    metrics = np.full((n, len(names)), np.nan)
    for j, name in enumerate(names):
        for k, i in enumerate(rows):
            v = cols[name][i]
            if v is not None:
                metrics[k, j] = float(v)
    pos, quat = f64("base_position", 3), f64("base_quaternion_xyzw", 4)
    arrays = dict(
        base_position=pos, base_quaternion_xyzw=quat, base_pose=np.concatenate([pos, quat], axis=1),
        joints=f64("joints", nj), pregrasp_joints=f64("pregrasp_joints", nj), squeeze_joints=f64("squeeze_joints", nj),
        joint_names=np.array(joints, dtype=str).reshape(nj),
        object_index=np.array([oi[cols["object"][i]] for i in rows], dtype=np.int64),
        objects=np.array(order, dtype=str).reshape(len(order)),
        object_meshes=np.array([cols["mesh"][first[o]] for o in order], dtype=str).reshape(len(order)),
        object_mesh_sha256=np.array([cols["mesh_sha256"][first[o]] for o in order], dtype=str).reshape(len(order)),
        unit=np.array([cols["unit"][i] for i in rows], dtype=str).reshape(n),
        grasp=np.array([cols["grasp"][i] for i in rows], dtype=np.int32),
        grasp_id=np.array([cols["id"][i] or "" for i in rows], dtype=str).reshape(n),
        seed=np.array([cols["seed"][i] for i in rows], dtype=np.int64),
        scale=np.array([cols["scale"][i] for i in rows], dtype=np.float64),
        mesh_scale=np.array([cols["mesh_scale"][i] for i in rows], dtype=np.float64),
        metrics=metrics, metric_names=np.array(names, dtype=str).reshape(len(names)),
        metric_kinds=np.array([m["metric_kinds"][x] for x in names], dtype=str).reshape(len(names)),
        accepted=np.array([bool(cols["accepted"][i]) for i in rows], dtype=bool),
        accepted_only=np.array(bool(accepted_only)), hand_urdf=np.array(m["hand"]["urdf"]),
        spec_sha256=np.array(m["spec_sha256"]))
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    write_atomic(out, buf.getvalue())
    return dict(format="npz", out=out, grasps=n, files=[out])
