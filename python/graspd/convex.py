"""Convex decompositions of meshes, the one source of the judges' collision shapes.

Both simulated judges need convex pieces: PyBullet's dynamic bodies and MuJoCo collide convex
shapes only. Every concave mesh they simulate (the object in the PyBullet hold test and in the
MuJoCo judge, concave hand link meshes held as convex pieces) is decomposed here, by CoACD
(Wei et al., SIGGRAPH 2022; the `coacd` package), cached on disk under $GRASPD_CACHE/coacd by
the mesh's content and the settings. A (near-)convex watertight mesh is its own hull.

`COACD_PARAMS` are the settings of the MuJoCo judge (DexGraspBench's threshold); the PyBullet hold
test's option hold_object="coacd" adds `HOLD_OBJECT_COACD` (each piece decimated to at most 64
vertices, as V-HACD's are, so separating-axis clipping stays affordable). What that option
changes: docs/evaluation.md, "The object's shape in the hold test".
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ._cache import cache_dir, publish
from ._capi import GraspdError

#: CoACD settings (coacd.run_coacd keywords): concavity threshold 0.05 of the mesh's size.
COACD_PARAMS = dict(threshold=0.05, max_convex_hull=-1, preprocess_mode="auto", resolution=2000, seed=0)
#: The PyBullet hold test's object: COACD_PARAMS plus at most 64 vertices per piece.
HOLD_OBJECT_COACD = dict(COACD_PARAMS, decimate=True, max_ch_vertex=64)
#: A mesh within 1% of its convex hull's volume is used as that hull.
CONVEX_TOLERANCE = 0.01


def _cache_dir() -> Path:
    return cache_dir("coacd")


def convex_parts(vertices, faces, settings=None):
    """Convex pieces of a mesh: [(vertices (n, 3) [m], faces (m, 3))]. vertices (n, 3), faces
    (m, 3) int. A (near-)convex watertight mesh (CONVEX_TOLERANCE) is its own hull (unless settings
    decimate and the hull has more than max_ch_vertex vertices); otherwise CoACD's decomposition
    with COACD_PARAMS updated by settings, cached on disk."""
    import trimesh

    v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    settings = dict(COACD_PARAMS, **(settings or {}))
    m = trimesh.Trimesh(v, f, process=True)
    hull = m.convex_hull
    if m.is_watertight and m.volume > 0 and m.volume >= (1 - CONVEX_TOLERANCE) * hull.volume and not (
            settings.get("decimate") and len(hull.vertices) > settings.get("max_ch_vertex", 256)):  # (CoACD's default)
        return [(np.asarray(hull.vertices), np.asarray(hull.faces))]  # else CoACD decimates the one hull
    key = hashlib.sha1(v.tobytes() + f.tobytes() + repr(sorted(settings.items())).encode()).hexdigest()
    path = _cache_dir() / f"{key}.npz"
    if path.exists():
        with np.load(path) as z:
            n = int(z["n"])
            return [(z[f"v{i}"], z[f"f{i}"]) for i in range(n)]
    try:
        import coacd
    except ImportError:
        raise GraspdError("decomposing a concave mesh into convex pieces (the MuJoCo judge, the hold test's "
                          "hold_object='coacd') needs the coacd package: pip install 'graspd[mujoco]' (or: pip "
                          "install coacd)", "INVALID_ARGUMENT") from None
    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(v, f), **settings)
    parts = [(np.asarray(pv, dtype=np.float64), np.asarray(pf, dtype=np.int64)) for pv, pf in parts]
    if not parts:
        raise GraspdError("CoACD returned no convex parts for a mesh", "INTERNAL")
    def write(tmp):  # (a file object: np.savez adds no suffix)
        with open(tmp, "wb") as fh:
            np.savez(fh, n=len(parts), **{f"v{i}": pv for i, (pv, _) in enumerate(parts)},
                     **{f"f{i}": pf for i, (_, pf) in enumerate(parts)})

    publish(path, write)  # atomic: pool workers may race
    return parts


def parts_obj(parts) -> str:
    """Path of a Wavefront OBJ holding convex pieces [(vertices (n, 3), faces (m, 3))], one `o`
    object per piece (PyBullet loads such a file as a compound of convex hulls, as it does
    V-HACD's output); cached under $GRASPD_CACHE/coacd by content."""
    h = hashlib.sha1()
    for pv, pf in parts:
        h.update(np.ascontiguousarray(pv, dtype=np.float64).tobytes())
        h.update(np.ascontiguousarray(pf, dtype=np.int64).tobytes())
    path = _cache_dir() / f"{h.hexdigest()}.obj"
    if path.exists() and path.stat().st_size > 0:
        return str(path)

    def write(tmp):
        with open(tmp, "w") as fh:
            off = 1
            for i, (pv, pf) in enumerate(parts):
                fh.write(f"o piece_{i}\n")
                fh.writelines(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in np.asarray(pv, dtype=np.float64))
                fh.writelines(f"f {a + off} {b + off} {c + off}\n" for a, b, c in np.asarray(pf, dtype=np.int64))
                off += len(pv)

    publish(path, write)
    return str(path)


def read_parts_obj(path):
    """The vertices (n, 3) of each convex piece of an OBJ file: one piece per `o` object (parts_obj's
    files, V-HACD's output), the vertices before the first `o` a piece of their own."""
    pieces, cur = [], None
    with open(path) as fh:
        for line in fh:
            if line.startswith("o ") or (cur is None and line.startswith("v ")):
                cur = []
                pieces.append(cur)
            if line.startswith("v "):
                cur.append([float(x) for x in line.split()[1:4]])
    return [np.array(v, dtype=np.float64).reshape(-1, 3) for v in pieces if v]


def hold_object_decomposition(vertices, faces) -> str:
    """Path of the PyBullet hold test's object shape: the OBJ of convex_parts(vertices, faces,
    HOLD_OBJECT_COACD) (cached)."""
    return parts_obj(convex_parts(vertices, faces, HOLD_OBJECT_COACD))
