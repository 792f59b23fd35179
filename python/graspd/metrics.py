"""The grasp metrics of the paper (appendix A.8), per grasp: contact area, intersection
volume, Ferrari-Canny epsilon and grasp wrench space volume, simulation displacement and the
6-direction hold test (graspd.sim). See docs/evaluation.md for every definition and parameter.

They measure against the object's true mesh (exact queries where the answer depends on it),
never the SDF grid's values, and share one sampling helper (graspd.sampling). The runner is
graspd.evaluate, the tables graspd.report.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from ._capi import GraspdError, GraspdWarning
from .approach import ApproachOptions
from .hand import Hand
from .mesh import ExactMesh
from .mj_scene import SCENE_PARAMS as _MJ_SCENE
from .self_penetration import SelfPenetration
from .sampling import farthest_points, sample_triangles, samples_per_triangle, triangle_areas_normals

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
    # Pre-grasp and squeeze of the MuJoCo judge (docs/method.md#pre-grasp-and-squeeze): "file"
    # uses a grasp's own poses where it carries them, "compute" always derives them by the rule
    # with these settings (graspd.ApproachOptions open_min, squeeze and squeeze_travel [m]).
    approach="file",
    pregrasp_open=ApproachOptions().open_min,
    squeeze=ApproachOptions().squeeze,
    squeeze_travel=ApproachOptions().squeeze_travel,
    # The MuJoCo judge's position gains: fingertip stiffness [N/m] (graspd.mj_scene.SCENE_PARAMS;
    # 120 gives DexGraspBench's Allegro gains; docs/evaluation.md#grippers-and-the-gains).
    mj_tip_stiffness=_MJ_SCENE["tip_stiffness"],
    # The PyBullet hold test's hand bodies (docs/evaluation.md#the-hands-bodies): "mesh" each
    # non-sphere element as its concave triangle mesh; "convex" as convex hulls (a convex element
    # its own hull, a concave one its CoACD pieces, graspd.mj_scene.convex_parts); "auto" the
    # meshes on a hand of at most HOLD_MESH_TRIANGLES triangles, the convex pieces above.
    hold_hand="auto",
    # The PyBullet hold test's object (docs/evaluation.md, "The object's shape in the hold test"):
    # "vhacd" the SD protocol's V-HACD hulls; "coacd" its CoACD pieces (graspd.convex.HOLD_OBJECT_COACD),
    # which follow a concave surface far closer (needs the coacd package).
    hold_object="vhacd",
)

#: hold_hand="auto": a hand whose non-sphere elements have more triangles than this is held by
#: its convex pieces (its meshes take minutes a grasp: 95,216 triangles of the G1 hand over 10
#: minutes, against 8 s as pieces; every development hand but Romeo's and the SO-100 is under it).
HOLD_MESH_TRIANGLES = 5000

METRICS = ("ca", "iv", "iv_exact", "epsilon", "sd", "hold", "self_penetration")
#: also accepted, never a default: the MuJoCo judge (graspd.mj; needs the mujoco extra)
OPTIONAL_METRICS = ("mj_hold",)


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
    link_names: list = None  # (num_links) the hand's link names, for messages
    self_penetration: object = None  # graspd.self_penetration.SelfPenetration, built on first use
    hold_world: object = None  # graspd.sim.HoldWorld of this object (client, hulls), built on first use
    convex_pieces: dict = None  # (link, element) -> convex pieces' vertices, hold_hand "convex" (_convex_pieces)
    warned_convex: bool = False  # hold_hand "auto" said once that it holds this hand by convex pieces
    mj: object = None  # graspd.mj.MjJudge of this hand and object, built on first use
    approach_hand: object = None  # the hand with contact points, for graspd.approach_poses (graspd.mj)


def object_grid(obj_mesh, resolution):
    """The evaluation's graspd.Object of an ExactMesh: `resolution` cells, 1 cm padding (it
    decides where exact queries are needed, and the pre-grasp rule runs on it)."""
    import trimesh

    from .object import Object

    return Object.from_mesh(trimesh.Trimesh(obj_mesh.vertices, obj_mesh.faces, process=False),
                            resolution=resolution, padding=0.01)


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
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # holes: the exact queries decide near the surface
            grid = object_grid(obj_mesh, params["grid_resolution"])
    except GraspdError:
        # A mesh the grid refuses (thinner than a cell, mostly open): exact queries everywhere.
        return _Context(hand, obj_mesh, obj_name, com, L, lo, hi, links, params, None, math.inf, shapes,
                        list(hand.link_names))
    # Grid values are within sqrt(3) h of the exact distance (docs/sdf.md), and trilinear
    # interpolation of a 1-Lipschitz field adds at most sqrt(3) h / 2: beyond 3 h the grid's
    # sign is the exact one.
    return _Context(hand, obj_mesh, obj_name, com, L, lo, hi, links, params, grid, 3.0 * grid.spacing, shapes,
                    list(hand.link_names))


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


#: hold_params["hand_bodies"] of each DEFAULTS["hold_hand"].
HOLD_BODIES = {"mesh": "one per link geometry element",
               "convex": "one per convex piece of each link geometry element (hulls; CoACD for concave meshes)"}


def hand_triangles(ctx):
    """Triangles of the hand's non-sphere geometry elements (what the hold test's meshes hold)."""
    return sum(s["faces"].stop - s["faces"].start for i in ctx.link_meshes for s in ctx.link_shapes[i]
               if s["type"] != "sphere")


def hold_hand_of(ctx, hold_hand=None):
    """The hold test's hand bodies for this context: "mesh" or "convex" (hold_hand None:
    ctx.params'; "auto" decides by hand_triangles against HOLD_MESH_TRIANGLES)."""
    hold_hand = hold_hand or ctx.params.get("hold_hand", "auto")
    if hold_hand not in ("auto", "mesh", "convex"):
        raise GraspdError(f"hold_hand must be 'auto', 'mesh' or 'convex', not {hold_hand!r}", "INVALID_ARGUMENT")
    if hold_hand == "auto":
        return "convex" if hand_triangles(ctx) > HOLD_MESH_TRIANGLES else "mesh"
    return hold_hand


def _hold_parts(ctx, T, hold_hand=None):
    """The hold test's hand bodies, one per URDF geometry element, in the object frame: spheres
    exact ({"sphere": (centre (3), radius)}), everything else its triangles
    ({"mesh": (vertices (n, 3), faces (m, 3))}) with hold_hand "mesh", or its convex pieces
    ({"convex": vertices (n, 3)}, _convex_pieces) with "convex" (hold_hand_of decides "auto"
    and None)."""
    hold_hand = hold_hand_of(ctx, hold_hand)
    parts = []
    for i, m in ctx.link_meshes.items():
        R, t = T[i, :3, :3], T[i, :3, 3]
        for k, s in enumerate(ctx.link_shapes[i]):
            if s["type"] == "sphere":
                parts.append({"sphere": (R @ s["pose"][:3, 3] + t, s["radius"])})
            elif s["faces"].stop > s["faces"].start:
                name = f"link '{ctx.link_names[i]}' ({s['type']})" if ctx.link_names else f"link {i}"
                if hold_hand == "convex":
                    parts += [{"convex": pv @ R.T + t, "name": name} for pv in _convex_pieces(ctx, i, k)]
                    continue
                v = m.vertices[s["vertices"]] @ R.T + t
                parts.append({"mesh": (v, m.faces[s["faces"]] - s["vertices"].start), "name": name})
    return parts


def _convex_pieces(ctx, i, k):
    """Vertices (n, 3) [m, link frame] of each convex piece of link i's geometry element k: the
    element's hull when it is convex (boxes, cylinders, convex meshes), else its CoACD
    decomposition (graspd.mj_scene.convex_parts, cached on disk; memoised in ctx)."""
    if ctx.convex_pieces is None:
        ctx.convex_pieces = {}
    if (i, k) not in ctx.convex_pieces:
        from .convex import convex_parts

        m, s = ctx.link_meshes[i], ctx.link_shapes[i][k]
        pieces = convex_parts(m.vertices[s["vertices"]], m.faces[s["faces"]] - s["vertices"].start)
        ctx.convex_pieces[(i, k)] = [np.asarray(pv, dtype=np.float64) for pv, _ in pieces]
    return ctx.convex_pieces[(i, k)]


def prepare_hand_pieces(hand, params, metrics):
    """Decompose the hand's concave link meshes into convex pieces now (CoACD, cached on disk)
    where the evaluation will use them: the hold test when it holds the hand by them
    (hold_hand_of), the MuJoCo judge ("mj_hold") always. The evaluation's workers then load them
    instead of each computing them again. Returns the seconds it took (0 when none is needed)."""
    from types import SimpleNamespace

    links, shapes = {}, {}
    for i in range(hand.num_links):
        v, f = hand.link_mesh(i)
        if len(f):
            links[i], shapes[i] = ExactMesh(v, f), hand.link_shapes(i)
    ctx = SimpleNamespace(link_meshes=links, link_shapes=shapes, params=params, convex_pieces=None)
    hold = "hold" in metrics and hold_hand_of(ctx) == "convex"  # every non-sphere element
    mj = "mj_hold" in metrics  # the mesh elements (graspd.mj_scene._add_link_geoms)
    if not (hold or mj):
        return 0.0
    t = time.perf_counter()
    for i in links:
        for k, sh in enumerate(shapes[i]):
            if sh["faces"].stop > sh["faces"].start and (sh["type"] == "mesh" or (hold and sh["type"] != "sphere")):
                _convex_pieces(ctx, i, k)
    return time.perf_counter() - t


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
    area, normal = triangle_areas_normals(a, b, c)
    # Only triangles that reach the object's bounding sphere (grown by 2 voxels); the test
    # uses distances only, so the samples move with the grasp when both move together.
    reach = ctx.char_length + 2 * vs
    centre = (a + b + c) / 3
    radius = np.max(np.linalg.norm(np.stack([a, b, c]) - centre, axis=2), axis=0)
    near = np.linalg.norm(centre - ctx.com, axis=1) <= reach + radius
    if not np.any(near):
        return np.zeros((0, 3)), np.zeros((0, 3))
    a, b, c, area, normal = a[near], b[near], c[near], area[near], normal[near]
    n = samples_per_triangle(area, vs ** 2, ctx.params["surface_density"])
    pts, idx = sample_triangles(a, b, c, n, np.random.default_rng(ctx.params["seed"]))
    return pts, normal[idx]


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
    chosen = farthest_points(cp, p["max_contacts"], p["epsilon_cluster"])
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
    for name, c in (grasp.extra.get("constraints") or {}).items():  # synthesis's status, when recorded
        if isinstance(c, dict) and "met" in c:
            rec[f"{name}_met"] = bool(c["met"])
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
    if "self_penetration" in metrics:
        if ctx.self_penetration is None:
            ctx.self_penetration = SelfPenetration(hand, ctx.link_meshes)
        rec["self_penetration_mm"] = 1e3 * ctx.self_penetration.depth(T)
    if "sd" in metrics:
        from .sim import simulate

        rec.update(simulate(hv, hf, ctx.obj_mesh.vertices, ctx.obj_mesh.faces, sd=True, hold=False))
    if "hold" in metrics:
        from .sim import HoldWorld

        if ctx.hold_world is None:  # one world per context: bodies and hulls built once
            ctx.hold_world = HoldWorld(ctx.obj_mesh.vertices, ctx.obj_mesh.faces,
                                       object_shape=ctx.params.get("hold_object", "vhacd"))
        how = hold_hand_of(ctx)
        if how == "convex" and ctx.params.get("hold_hand", "auto") == "auto" and not ctx.warned_convex:
            ctx.warned_convex = True
            warnings.warn(f"the hold test simulates this hand's links as convex pieces: their meshes have "
                          f"{hand_triangles(ctx):,} triangles (over {HOLD_MESH_TRIANGLES:,}), minutes a grasp as "
                          "triangle meshes; hold_hand='mesh' (--hold-hand mesh) to use them anyway", GraspdWarning,
                          stacklevel=2)
        parts = _hold_parts(ctx, T, how)
        rec.update(ctx.hold_world.test(parts, hand_bodies=HOLD_BODIES[how]))
        rec["hold_params"]["hold_hand"] = how
        rec["hold_params"]["hand_triangles"] = hand_triangles(ctx)
    if "mj_hold" in metrics:
        from .mj import mj_hold

        rec.update(mj_hold(ctx, grasp, q, base))
    rec["params"] = dict(ctx.params, com=ctx.com.tolist(), characteristic_length=ctx.char_length)
    rec["seconds"] = time.perf_counter() - t0
    return rec
