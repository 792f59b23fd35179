"""Grasp evaluation as in the paper (appendix A.8): the runner. It takes any hand (URDF), any
object mesh and any grasps, checks them, and measures each grasp (graspd.metrics) in this
process or a pool of them; graspd.report makes the tables. See docs/evaluation.md.

Evaluation is independent of synthesis: it measures against the object's true mesh, never the
SDF grid's values.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from ._capi import GraspdError
from .grasps import Grasp
from .hand import Hand
from .mesh import ExactMesh
from .sim import check_hold_object
# The metrics and the tables, importable from here as before.
from .metrics import (DEFAULTS, METRICS, OPTIONAL_METRICS, _evaluate_one, _hold_parts, _make_context, _posed,  # noqa: F401
                      _surface_samples, contact_area, contacts, epsilon_and_volume, grasp_wrenches,
                      intersection_volume, intersection_volume_exact)
from .report import COLUMNS, grasps_csv, summarize, table_csv, table_markdown, top_k  # noqa: F401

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
    for k in ("extra_collision_pairs", "remove_collision_pairs", "self_collision_margin"):
        if spec.get(k) is not None:
            kw[k] = spec[k]
    return kw


def evaluate(grasp_or_grasps, hand, object_mesh, *, scale=1.0, metrics=METRICS, workers=1, progress=False,
             object_name=None, **params):
    """Evaluate grasps of `hand` on `object_mesh`; returns a record (dict) per grasp.

    grasp_or_grasps: a Grasp, a dict in the grasp-file form, or a list of them.
    hand: a graspd.Hand, a URDF path, or a {urdf, base_link, geometry} spec.
    object_mesh: a mesh path (times `scale`), a trimesh.Trimesh, a graspd.Object or an ExactMesh,
    in the frame the grasps are expressed in. metrics: any of "ca", "iv", "iv_exact", "epsilon",
    "sd", "hold", "self_penetration", and "mj_hold" (the MuJoCo judge, graspd.mj; needs the mujoco
    extra). workers: processes (0 = all cores); each evaluation is independent and
    deterministic. params override DEFAULTS (voxel_size, mu, ...).
    """
    single = not isinstance(grasp_or_grasps, (list, tuple))
    grasps = [_as_grasp(g, i) for i, g in enumerate([grasp_or_grasps] if single else grasp_or_grasps)]
    unknown = set(metrics) - set(METRICS + OPTIONAL_METRICS)
    if unknown:
        raise GraspdError(f"unknown metrics {sorted(unknown)}; choose from {list(METRICS + OPTIONAL_METRICS)}")
    bad = set(params) - set(DEFAULTS)
    if bad:
        raise GraspdError(f"unknown evaluation parameters {sorted(bad)}; known: {sorted(DEFAULTS)}")
    p = dict(DEFAULTS, **params)
    check_hold_object(p["hold_object"], "hold_object")
    h = _as_hand(hand)
    mesh, name = _as_mesh(object_mesh, scale)
    name = object_name or name
    # Check every grasp's joints before any work, so a bad file fails fast.
    for g in grasps:
        try:
            h.q_from_dict(g.joint_positions)
        except GraspdError as e:
            raise GraspdError(f"grasp {g.id}: {e}", e.status) from None
    if "sd" in metrics:
        from .sim import vhacd_decomposition

        vhacd_decomposition(mesh.vertices, mesh.faces)  # once, before the workers
    if "hold" in metrics:
        from .sim import hold_object_shape

        # once, before the workers (CoACD, hold_object="coacd": tens of seconds a concave object, then cached)
        hold_object_shape(mesh.vertices, mesh.faces, p["hold_object"])
    if "mj_hold" in metrics:
        from .mj import prepare_object

        prepare_object(mesh.vertices, mesh.faces)  # checks mujoco/coacd; CoACD once, before the workers
    n_workers = (os.cpu_count() or 1) if workers == 0 else int(workers)
    records = []
    parallel = n_workers > 1 and len(grasps) > 1
    if parallel and getattr(h, "spec", None) is None:
        raise GraspdError("evaluating with workers needs a hand loaded from a URDF file (Hand.from_urdf)")
    if parallel:
        from .metrics import prepare_hand_pieces

        # once, before the workers (CoACD of each concave link mesh: seconds to minutes, then cached)
        took = prepare_hand_pieces(h, p, metrics)
        if progress and took > 1.0:
            print(f"  the hand's convex pieces: {took:.1f} s (cached from now on)", flush=True)
    if not parallel:
        ctx = _make_context(h, mesh, name, p)
        for i, g in enumerate(grasps):
            records.append(_evaluate_one(ctx, g, metrics))
            if progress:
                print(f"  evaluated {i + 1}/{len(grasps)} ({records[-1]['seconds']:.2f} s)", flush=True)
    else:
        with ProcessPoolExecutor(n_workers, initializer=_worker_init,
                                 initargs=(h.spec, mesh.__getstate__(), name, p)) as pool:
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
