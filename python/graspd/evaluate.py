"""Grasp evaluation as in the paper (appendix A.8): contact area, intersection volume,
Ferrari-Canny epsilon, grasp wrench space volume, simulation displacement, and the
6-direction hold test. See docs/evaluation.md for every definition and parameter.

Evaluation is independent of synthesis: it takes any hand (URDF), any object mesh and
any grasps, and measures against the object's true mesh, never the SDF grid's values.
"""

from __future__ import annotations

import math
import os
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from ._capi import GraspdError
from .grasps import Grasp
from .hand import Hand
from .mesh import ExactMesh

#: Default evaluation parameters (recorded in every result).
DEFAULTS = dict(
    voxel_size=1e-3,          # [m] voxels of IV and CA (the paper's 1 mm)
    contact_tolerance=5e-4,   # [m] a hand-shell voxel touches when the object is closer than this to its centre
    epsilon_tolerance=1e-3,   # [m] hand surface points this close to the object (or inside) are contacts
    epsilon_cluster=5e-3,     # [m] contacts kept for the hull are at least this far apart
    grid_resolution=96,       # cells of the object grid that decides which points need exact queries
    max_contacts=32,          # at most this many contacts (x friction_edges wrenches) in the hull
    mu=0.8,                   # friction coefficient of the wrench-space pyramid
    friction_edges=8,         # edges of the pyramid approximating the friction cone
    surface_density=9.0,      # hand surface samples per voxel face area (for CA and contacts)
    seed=0,
)

METRICS = ("ca", "iv", "iv_exact", "epsilon", "sd", "hold")


@dataclass
class _Context:
    hand: Hand
    obj_mesh: ExactMesh
    obj_name: str
    com: np.ndarray
    char_length: float
    obj_lo: np.ndarray
    obj_hi: np.ndarray
    link_meshes: dict  # link index -> ExactMesh in the link frame
    params: dict
    grid: object = None  # graspd.Object of the same mesh: decides where exact queries are needed
    band: float = 0.0    # [m] points with |grid phi| below this get exact queries
    link_shapes: dict = None  # link index -> hand.link_shapes(link) (the hold test's bodies)


def _make_context(hand, obj_mesh, obj_name, params):
    if not isinstance(obj_mesh, ExactMesh):
        raise GraspdError(f"internal: expected ExactMesh, got {type(obj_mesh).__name__}")
    com = obj_mesh.vertices.mean(axis=0)
    L = float(np.max(np.linalg.norm(obj_mesh.vertices - com, axis=1)))
    links, shapes = {}, {}
    for i in range(hand.num_links):
        v, f = hand.link_mesh(i)
        if len(f):
            links[i] = ExactMesh(v, f)
            shapes[i] = hand.link_shapes(i)
    lo, hi = obj_mesh.bounds
    import trimesh

    from .object import Object

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # holes: the exact queries decide near the surface
            grid = Object.from_mesh(trimesh.Trimesh(obj_mesh.vertices, obj_mesh.faces, process=False),
                                    resolution=params["grid_resolution"], padding=0.01)
    except GraspdError:
        # A mesh the grid refuses (thinner than a cell, mostly open): exact queries everywhere.
        return _Context(hand, obj_mesh, obj_name, com, L, lo, hi, links, params, None, math.inf, shapes)
    # Grid values are within sqrt(3) h of the exact distance (docs/sdf.md), and trilinear
    # interpolation of a 1-Lipschitz field adds at most sqrt(3) h / 2: beyond 3 h the grid's
    # sign is the exact one.
    return _Context(hand, obj_mesh, obj_name, com, L, lo, hi, links, params, grid, 3.0 * grid.spacing, shapes)


def _grid_phi(ctx, pts):
    """The grid's signed distance, or zeros (all 'near') when there is no grid."""
    if ctx.grid is None:
        return np.zeros(len(pts))
    return ctx.grid.sdf(pts)[0]


def _inside_object(ctx, pts):
    """Exact inside test of the object, with exact queries only near the surface."""
    phi = _grid_phi(ctx, pts)
    inside = phi < 0
    near = np.flatnonzero(np.abs(phi) < ctx.band)
    if len(near):
        inside[near] = ctx.obj_mesh.contains(pts[near])
    return inside


def _object_signed_distance(ctx, pts):
    """Signed distance to the object: exact near the surface (|grid phi| < band), the grid's
    value (sign exact, magnitude within sqrt(3) h) beyond."""
    phi = _grid_phi(ctx, pts)
    near = np.flatnonzero(np.abs(phi) < ctx.band)
    if len(near):
        phi[near] = ctx.obj_mesh.signed_distance(pts[near])
    return phi


def _hold_parts(ctx, T):
    """The hold test's hand bodies, one per URDF geometry element, in the object frame: spheres
    exact ({"sphere": (centre (3), radius)}), everything else its triangles
    ({"mesh": (vertices (n, 3), faces (m, 3))})."""
    parts = []
    for i, m in ctx.link_meshes.items():
        R, t = T[i, :3, :3], T[i, :3, 3]
        for s in ctx.link_shapes[i]:
            if s["type"] == "sphere":
                parts.append({"sphere": (R @ s["pose"][:3, 3] + t, s["radius"])})
            elif s["faces"].stop > s["faces"].start:
                v = m.vertices[s["vertices"]] @ R.T + t
                parts.append({"mesh": (v, m.faces[s["faces"]] - s["vertices"].start)})
    return parts


def _posed(ctx, base, q):
    """Link transforms and the posed hand mesh (object frame)."""
    T = ctx.hand.link_poses_batch(base, q)
    vs, fs, off = [], [], 0
    for i, m in ctx.link_meshes.items():
        vs.append(m.vertices @ T[i, :3, :3].T + T[i, :3, 3])
        fs.append(m.faces + off)
        off += len(m.vertices)
    return T, np.concatenate(vs), np.concatenate(fs)


def _hand_contains(ctx, T, pts):
    inside = np.zeros(len(pts), dtype=bool)
    for i, m in ctx.link_meshes.items():
        R, t = T[i, :3, :3], T[i, :3, 3]
        local = (pts - t) @ R
        lo, hi = m.bounds
        sel = np.flatnonzero(np.all((local >= lo) & (local <= hi), axis=1) & ~inside)
        if len(sel):
            inside[sel[m.contains(local[sel])]] = True
    return inside


def _lattice(lo, hi, vs):
    i0 = np.floor(lo / vs).astype(np.int64)
    i1 = np.ceil(hi / vs).astype(np.int64)
    return i0, i1


def intersection_volume(ctx, T, hv):
    """Voxels (centres on the vs lattice) inside both the posed hand solid and the object [cm^3]."""
    vs = ctx.params["voxel_size"]
    lo = np.maximum(hv.min(0), ctx.obj_lo)
    hi = np.minimum(hv.max(0), ctx.obj_hi)
    if np.any(hi <= lo):
        return 0.0
    i0, i1 = _lattice(lo, hi, vs)
    xs = (np.arange(i0[0], i1[0]) + 0.5) * vs
    ys = (np.arange(i0[1], i1[1]) + 0.5) * vs
    zs = (np.arange(i0[2], i1[2]) + 0.5) * vs
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    plane = np.stack([X.ravel(), Y.ravel()], 1)
    count = 0
    chunk = max(1, 400000 // max(1, len(plane)))
    for s in range(0, len(zs), chunk):
        z = zs[s:s + chunk]
        pts = np.concatenate([np.column_stack([plane, np.full(len(plane), zz)]) for zz in z])
        # The object's grid rejects most voxels; the hand test (bounding boxes, then winding
        # numbers) runs on the rest; the exact object test only near its surface.
        pts = pts[_grid_phi(ctx, pts) < ctx.band]
        if len(pts) == 0:
            continue
        pts = pts[_hand_contains(ctx, T, pts)]
        if len(pts):
            count += int(np.count_nonzero(_inside_object(ctx, pts)))
    return count * (vs * 100.0) ** 3


def intersection_volume_exact(ctx, T):
    """Exact intersection volume [cm^3] by manifold3d booleans (the union of the posed links,
    intersected with the object); None when the object or a link mesh is not manifold."""
    try:
        import manifold3d as m3d
    except ImportError:
        return None

    def manifold(v, f):
        try:
            m = m3d.Manifold(m3d.Mesh(vert_properties=np.asarray(v, dtype=np.float32),
                                      tri_verts=np.asarray(f, dtype=np.uint32)))
        except Exception:
            return None
        return m if m.status() == m3d.Error.NoError and not m.is_empty() else None

    obj = manifold(ctx.obj_mesh.vertices, ctx.obj_mesh.faces)
    if obj is None:
        return None
    links = []
    for i, m in ctx.link_meshes.items():
        lm = manifold(m.vertices @ T[i, :3, :3].T + T[i, :3, 3], m.faces)
        if lm is None:
            return None
        links.append(lm)
    hand = m3d.Manifold.batch_boolean(links, m3d.OpType.Add) if len(links) > 1 else links[0]
    return float((hand ^ obj).volume()) * 1e6


def _surface_samples(hv, hf, ctx):
    """Dense, deterministic samples of the posed hand surface near the object, with the
    outward normals of their triangles: ((m, 3), (m, 3))."""
    vs = ctx.params["voxel_size"]
    a, b, c = hv[hf[:, 0]], hv[hf[:, 1]], hv[hf[:, 2]]
    cr = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cr, axis=1)
    normal = cr / np.maximum(2 * area, 1e-300)[:, None]
    # Only triangles that reach the object's bounding sphere (grown by 2 voxels); the test
    # uses distances only, so the samples move with the grasp when both move together.
    reach = ctx.char_length + 2 * vs
    centre = (a + b + c) / 3
    radius = np.max(np.linalg.norm(np.stack([a, b, c]) - centre, axis=2), axis=0)
    near = np.linalg.norm(centre - ctx.com, axis=1) <= reach + radius
    if not np.any(near):
        return np.zeros((0, 3)), np.zeros((0, 3))
    a, b, c, area, normal = a[near], b[near], c[near], area[near], normal[near]
    # (the small slack keeps the counts, and so the random stream, the same when rounding
    # moves an area across an integer)
    n = np.maximum(1, np.ceil(area / vs ** 2 * ctx.params["surface_density"] - 1e-6)).astype(np.int64)
    rng = np.random.default_rng(ctx.params["seed"])
    idx = np.repeat(np.arange(len(a)), n)
    r1, r2 = rng.random(len(idx)), rng.random(len(idx))
    flip = r1 + r2 > 1
    r1[flip], r2[flip] = 1 - r1[flip], 1 - r2[flip]
    return a[idx] + r1[:, None] * (b - a)[idx] + r2[:, None] * (c - a)[idx], normal[idx]


def contact_area(ctx, samples):
    """Hand-shell voxels (voxels the hand surface passes through) whose centre is inside the
    object or within contact_tolerance of it, times the voxel face area [cm^2]."""
    vs = ctx.params["voxel_size"]
    if len(samples) == 0:
        return 0.0
    ijk = np.floor(samples / vs).astype(np.int64)
    lo = ijk.min(axis=0)
    ext = ijk.max(axis=0) - lo + 1
    key = np.unique(((ijk[:, 0] - lo[0]) * ext[1] + (ijk[:, 1] - lo[1])) * ext[2] + (ijk[:, 2] - lo[2]))
    vox = np.stack([key // (ext[1] * ext[2]), (key // ext[2]) % ext[1], key % ext[2]], axis=1) + lo
    centres = (vox + 0.5) * vs
    inbox = np.all((centres >= ctx.obj_lo - vs) & (centres <= ctx.obj_hi + vs), axis=1)
    centres = centres[inbox]
    if len(centres) == 0:
        return 0.0
    d = _object_signed_distance(ctx, centres)
    return int(np.count_nonzero(d < ctx.params["contact_tolerance"])) * (vs * 100.0) ** 2


def contacts(ctx, samples, hand_normals):
    """Contact points on the object surface and its outward normals there: hand surface
    samples within epsilon_tolerance of the object (or inside it) whose surface faces the
    object's (normals at more than 120 degrees), spread by farthest-point selection."""
    p = ctx.params
    if len(samples) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    # Candidates by the grid (inside, or near the surface), then exact closest points.
    phi = _grid_phi(ctx, samples)
    keep = np.flatnonzero(phi < ctx.band + p["epsilon_tolerance"])
    if len(keep) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    samples, hand_normals, phi = samples[keep], hand_normals[keep], phi[keep]
    dist, cp, face_n = ctx.obj_mesh.closest(samples)
    d = np.where(phi < 0, -dist, dist)
    near = np.flatnonzero(np.abs(phi) < ctx.band)
    if len(near):
        d[near] = np.where(ctx.obj_mesh.contains(samples[near]), -dist[near], dist[near])
    # Outward normal at the closest point: the distance gradient (p - c) / d, unique even at
    # edges and corners where the closest triangle is not; the face normal on the surface.
    away = np.abs(d) > 1e-7
    nrm = face_n.copy()
    nrm[away] = (samples[away] - cp[away]) / d[away, None]
    opposed = np.einsum("ij,ij->i", nrm, hand_normals) < -0.5
    sel = (d < p["epsilon_tolerance"]) & opposed
    if not np.any(sel):
        return np.zeros((0, 3)), np.zeros((0, 3))
    cp, nrm = cp[sel], nrm[sel]
    # Farthest-point selection: contacts at least epsilon_cluster apart (distances only, so
    # the choice moves with the grasp when hand and object move together).
    chosen = [0]
    dmin = np.linalg.norm(cp - cp[0], axis=1)
    while len(chosen) < p["max_contacts"]:
        i = int(np.argmax(dmin))
        if dmin[i] < p["epsilon_cluster"]:
            break
        chosen.append(i)
        dmin = np.minimum(dmin, np.linalg.norm(cp - cp[i], axis=1))
    return cp[chosen], nrm[chosen]


def grasp_wrenches(points, normals, com, char_length, mu, edges):
    """Wrenches (k * edges, 6): friction-pyramid edge forces (unit normal part, pointing into
    the object) and their torques about com divided by char_length."""
    ws = []
    for c, n in zip(points, normals):
        n = n / np.linalg.norm(n)
        t1 = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        for j in range(edges):
            th = 2 * np.pi * j / edges
            f = -n + mu * (np.cos(th) * t1 + np.sin(th) * t2)
            ws.append(np.concatenate([f, np.cross(c - com, f) / char_length]))
    return np.array(ws).reshape(-1, 6)


def epsilon_and_volume(W):
    """Ferrari-Canny epsilon (radius of the largest origin-centred ball in the convex hull of
    the wrenches W, 0 if the origin is outside) and the hull's 6-D volume."""
    if len(W) < 7:
        return 0.0, 0.0
    from scipy.spatial import ConvexHull
    from scipy.spatial import QhullError

    W = np.asarray(W, dtype=np.float64)
    # Fewer than 6 affine dimensions: the hull is flat, no ball fits, no 6-D volume.
    if np.linalg.matrix_rank(W - W.mean(axis=0), tol=1e-9 * max(1.0, np.abs(W).max())) < 6:
        return 0.0, 0.0
    try:
        hull = ConvexHull(W)
    except QhullError:
        # Many exactly coplanar wrenches (flat contact patches) can defeat qhull's merging:
        # joggle the input (perturbation ~1e-11 of the coordinates, far below any figure
        # reported).
        hull = ConvexHull(W, qhull_options="QJ")
    offsets = hull.equations[:, -1]  # normal . x + offset <= 0 inside, |normal| = 1
    eps = float(-offsets.max()) if np.all(offsets < 0) else 0.0
    return max(eps, 0.0), float(hull.volume)


def _evaluate_one(ctx, grasp, metrics):
    t0 = time.perf_counter()
    hand = ctx.hand
    q = hand.q_from_dict(grasp.joint_positions)
    base = grasp.base_pose()
    T, hv, hf = _posed(ctx, base, q)
    rec = dict(id=grasp.id, object=ctx.obj_name)
    samples, snormals = _surface_samples(hv, hf, ctx) if ({"ca", "epsilon"} & set(metrics)) else (None, None)
    if "iv" in metrics:
        rec["iv_cm3"] = intersection_volume(ctx, T, hv)
        rec["iv_method"] = "voxels"
    if "iv_exact" in metrics:
        rec["iv_exact_cm3"] = intersection_volume_exact(ctx, T)
    if "ca" in metrics:
        rec["ca_cm2"] = contact_area(ctx, samples)
        if "iv" in metrics:
            rec["ca_over_iv"] = rec["ca_cm2"] / rec["iv_cm3"] if rec["iv_cm3"] > 0 else math.inf
    if "epsilon" in metrics:
        cp, nrm = contacts(ctx, samples, snormals)
        W = grasp_wrenches(cp, nrm, ctx.com, ctx.char_length, ctx.params["mu"], ctx.params["friction_edges"])
        rec["epsilon"], rec["volume"] = epsilon_and_volume(W)
        rec["num_contacts"] = int(len(cp))
    if "sd" in metrics or "hold" in metrics:
        from .sim import simulate

        rec.update(simulate(hv, hf, ctx.obj_mesh.vertices, ctx.obj_mesh.faces, sd="sd" in metrics,
                            hold="hold" in metrics,
                            hand_parts=_hold_parts(ctx, T) if "hold" in metrics else None))
    rec["params"] = dict(ctx.params, com=ctx.com.tolist(), characteristic_length=ctx.char_length)
    rec["seconds"] = time.perf_counter() - t0
    return rec


# ---- process pool -------------------------------------------------------------
_WORKER = {}


def _worker_init(hand_spec, mesh_state, obj_name, params):
    import graspd

    graspd.set_num_threads(1)
    hand = Hand.from_urdf(**dict(hand_spec, n_points=0))
    mesh = ExactMesh(mesh_state["vertices"], mesh_state["faces"])
    _WORKER["ctx"] = _make_context(hand, mesh, obj_name, params)


def _worker_run(args):
    grasp, metrics = args
    return _evaluate_one(_WORKER["ctx"], grasp, metrics)


def _as_grasp(g, i):
    if isinstance(g, Grasp):
        return g if g.id is not None else Grasp(g.base_position, g.base_quaternion_xyzw, g.joint_positions, str(i),
                                                g.object, g.extra)
    gr = Grasp.from_dict(g, f"grasps[{i}]")
    if gr.id is None:
        gr.id = str(i)
    return gr


def _as_mesh(object_mesh, scale):
    if isinstance(object_mesh, ExactMesh):
        return object_mesh, "object"
    if hasattr(object_mesh, "mesh_arrays") and hasattr(object_mesh, "sdf"):  # graspd.Object
        v, f = object_mesh.mesh_arrays()
        if len(f) == 0:
            raise GraspdError("this graspd.Object was loaded from a grid file and has no mesh; "
                              "evaluation needs the true mesh")
        name = os.path.splitext(os.path.basename(object_mesh.source))[0] if object_mesh.source else "object"
        return ExactMesh(v, f), name
    if hasattr(object_mesh, "vertices") and hasattr(object_mesh, "faces"):
        return ExactMesh(np.asarray(object_mesh.vertices) * scale, np.asarray(object_mesh.faces)), "object"
    path = os.fspath(object_mesh)
    return ExactMesh.from_file(path, scale), os.path.splitext(os.path.basename(path))[0]


def _as_hand(hand):
    if isinstance(hand, Hand):
        return hand
    if isinstance(hand, dict):
        return Hand.from_urdf(**_hand_kwargs(hand))
    return Hand.from_urdf(hand)


def _hand_kwargs(spec):
    kw = dict(path=spec["urdf"], base_link=spec.get("base_link"), geometry=spec.get("geometry", "collision"),
              n_points=0)
    if spec.get("package_dirs"):
        kw["package_dirs"] = spec["package_dirs"]
    return kw


def evaluate(grasp_or_grasps, hand, object_mesh, *, scale=1.0, metrics=METRICS, workers=1, progress=False,
             object_name=None, **params):
    """Evaluate grasps of `hand` on `object_mesh`; returns a record (dict) per grasp.

    grasp_or_grasps: a Grasp, a dict in the grasp-file form, or a list of them.
    hand: a graspd.Hand, a URDF path, or a {urdf, base_link, geometry} spec.
    object_mesh: a mesh path (times `scale`), a trimesh.Trimesh, a graspd.Object or an ExactMesh,
    in the frame the grasps are expressed in. metrics: any of "ca", "iv", "iv_exact", "epsilon",
    "sd", "hold". workers: processes (0 = all cores); each evaluation is independent and
    deterministic. params override DEFAULTS (voxel_size, mu, ...).
    """
    single = not isinstance(grasp_or_grasps, (list, tuple))
    grasps = [_as_grasp(g, i) for i, g in enumerate([grasp_or_grasps] if single else grasp_or_grasps)]
    unknown = set(metrics) - set(METRICS)
    if unknown:
        raise GraspdError(f"unknown metrics {sorted(unknown)}; choose from {list(METRICS)}")
    bad = set(params) - set(DEFAULTS)
    if bad:
        raise GraspdError(f"unknown evaluation parameters {sorted(bad)}; known: {sorted(DEFAULTS)}")
    p = dict(DEFAULTS, **params)
    h = _as_hand(hand)
    mesh, name = _as_mesh(object_mesh, scale)
    name = object_name or name
    # Check every grasp's joints before any work, so a bad file fails fast.
    for g in grasps:
        try:
            h.q_from_dict(g.joint_positions)
        except GraspdError as e:
            raise GraspdError(f"grasp {g.id}: {e}", e.status) from None
    if "sd" in metrics or "hold" in metrics:
        from .sim import vhacd_decomposition

        vhacd_decomposition(mesh.vertices, mesh.faces)  # once, before the workers
    n_workers = (os.cpu_count() or 1) if workers == 0 else int(workers)
    records = []
    if n_workers <= 1 or len(grasps) <= 1:
        ctx = _make_context(h, mesh, name, p)
        for i, g in enumerate(grasps):
            records.append(_evaluate_one(ctx, g, metrics))
            if progress:
                print(f"  evaluated {i + 1}/{len(grasps)} ({records[-1]['seconds']:.2f} s)", flush=True)
    else:
        spec = getattr(h, "spec", None)
        if spec is None:
            raise GraspdError("evaluating with workers needs a hand loaded from a URDF file (Hand.from_urdf)")
        with ProcessPoolExecutor(n_workers, initializer=_worker_init,
                                 initargs=(spec, mesh.__getstate__(), name, p)) as pool:
            for i, rec in enumerate(pool.map(_worker_run, [(g, metrics) for g in grasps])):
                records.append(rec)
                if progress:
                    print(f"  evaluated {i + 1}/{len(grasps)}", flush=True)
    return records[0] if single else records


def evaluate_file(path, *, metrics=METRICS, workers=1, progress=False, **params):
    """Evaluate every grasp of a grasp file (grasps may name their own object)."""
    from .grasps import load_grasps

    gf = load_grasps(path)
    hand = Hand.from_urdf(**_hand_kwargs(gf.hand))
    groups = {}
    for g in gf.grasps:
        o = g.object or gf.object
        groups.setdefault((o["mesh"], o["scale"], o["name"]), []).append(g)
    records = []
    for (mesh, scale, name), gs in groups.items():
        records += evaluate(gs, hand, mesh, scale=scale, metrics=metrics, workers=workers, progress=progress,
                            object_name=name, **params)
    return records


# ---- the results table --------------------------------------------------------
COLUMNS = [("CA [cm^2]", "ca_cm2"), ("IV [cm^3]", "iv_cm3"), ("CA/IV [cm^-1]", None), ("epsilon", "epsilon"),
           ("Vol", "volume"), ("SD [cm]", "sd_cm"), ("hold", "hold")]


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
    """Rows per object and overall: means of the metrics, CA/IV as mean CA over mean IV, hold rate."""
    groups = {}
    for r in records:
        groups.setdefault(r["object"], []).append(r)
    rows = []
    for name, rs in list(groups.items()) + [("overall", records)]:
        row = {"object": name, "grasps": len(rs)}
        for label, key in COLUMNS:
            if key is None:
                continue
            vals = [float(r[key]) for r in rs if r.get(key) is not None]
            row[label] = float(np.mean(vals)) if vals else None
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


def table_markdown(rows):
    cols = ["object", "grasps"] + [c for c, _ in COLUMNS]
    lines = ["| " + " | ".join(cols).replace("hold", "hold rate") + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(r.get(c)) for c in cols) + " |")
    return "\n".join(lines)


def table_csv(rows):
    import csv
    import io

    cols = ["object", "grasps"] + [c for c, _ in COLUMNS]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow([c.replace("hold", "hold rate") for c in cols])
    for r in rows:
        w.writerow(["" if r.get(c) is None else r.get(c) for c in cols])
    return buf.getvalue()

