"""Export grasp files to DexGraspBench's format (docs/grasp_format.md#export-to-dexgraspbench):
the hand MJCF, the objects' convex pieces and info, one .npy per grasp, laid out as their
evaluator (src/task/eval_func/fc_mocap.py, src/util/hand_util.py MjHO) reads them.

    DIR/hand/<hand name>.xml (+ DIR/hand/meshes/*.obj)   unless mjcf= gives the user's MJCF
    DIR/object/<object>/urdf/meshes/convex_piece_<k>.obj  pieces at scale 1 (the mesh's units)
    DIR/object/<object>/info/simplified.json              mass, density, scale
    DIR/grasp/<object>/<i>.npy                            np.save of a dict (allow_pickle)
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ._capi import GraspdError
from .export_mjcf import HandMjcf, _write_obj, write_hand_mjcf
from .mj_scene import SCENE_PARAMS, object_parts

#: The layouts written: "qpos" (root pose inside every qpos: DexGraspBench e051dd6, the BODex
#: mocap branch of src/task/convert_format.py) and "pose_qpos" (their later layout: *_pose and
#: *_qpos apart, as src/task/eval_func/tabletop_mocap.py reads them).
LAYOUTS = ("qpos", "pose_qpos")


def _safe(name):
    return "".join(c if c.isalnum() or c in "-_+." else "_" for c in str(name)) or "object"


def _export_object(obj, out_dir, taken):
    """Write one object's pieces and info; returns (its folder, the mesh in the grasps' frame)."""
    from .mesh import ExactMesh

    name = _safe(obj["name"])
    while name in taken:
        name += "_"
    mesh = ExactMesh.from_file(obj["mesh"], obj["scale"])  # the judge's vertices: its CoACD cache
    parts, volume = object_parts(mesh.vertices, mesh.faces)
    d = Path(out_dir) / "object" / name
    pieces = d / "urdf" / "meshes"
    pieces.mkdir(parents=True, exist_ok=True)
    for old in pieces.glob("*.obj"):  # MjHO loads every file of this folder
        old.unlink()
    s = float(obj["scale"])
    for k, (pv, pf) in enumerate(parts):
        _write_obj(pieces / f"convex_piece_{k}.obj", np.asarray(pv) / s, pf)
    (d / "info").mkdir(exist_ok=True)
    mass = SCENE_PARAMS["object_mass"]
    # Their density rule (base.py): obj_coef = mass / (density * scale^3) is the volume at
    # scale 1; the object gets task.obj_mass / (obj_coef * obj_scale^3).
    info = dict(mass=mass, density=mass / volume, scale=s, volume_m3=volume, num_pieces=len(parts),
                source_mesh=obj["mesh"])
    (d / "info" / "simplified.json").write_text(json.dumps(info, indent=1) + "\n")
    taken[name] = d
    return d, mesh


def _approach_q(hand, mesh, grasps, cache):
    """(q_pre, q_squeeze) per grasp index for grasps without their own poses: graspd.approach_poses
    on the evaluation's object grid of the mesh (metrics.object_grid) with a hand that has
    contact points (approach.hand_with_points: the rule needs them)."""
    from .approach import ApproachOptions, approach_poses, hand_with_points
    from .metrics import DEFAULTS, object_grid

    if "hand" not in cache:
        cache["hand"] = hand_with_points(hand)
    grid = object_grid(mesh, DEFAULTS["grid_resolution"])
    base = np.array([g.base_pose() for g in grasps])
    q = np.array([hand.q_from_dict(g.joint_positions) for g in grasps])
    a = approach_poses(cache["hand"], grid, base, q, ApproachOptions.of_evaluation(DEFAULTS))
    return a.pregrasp, a.squeeze


def export_dexgraspbench(grasp_file_or_path, out_dir, mjcf=None, layout="qpos", hand_meshes="coacd"):
    """Write the grasps of a grasp file (path or graspd.GraspFile, or a list of them with one hand) to out_dir in DexGraspBench's
    layout (module docstring). mjcf: the user's hand MJCF (its body and joint names the URDF's;
    DIR/hand is then not written), else graspd writes the hand from the URDF. layout: one of
    LAYOUTS. Grasps without pre-grasp / squeeze poses (version-1 files) get graspd.approach_poses'.
    Returns a summary dict: hand_xml, joint_names (the qpos order after the 7 root values),
    root_offset, objects {name: folder}, grasps [(npy path, graspd id)], link_error_m,
    link_error_rad (largest MJCF-vs-graspd link frame difference over the grasps)."""
    from .evaluate import _hand_kwargs
    from .grasps import GraspFile, load_grasps
    from .hand import Hand

    if layout not in LAYOUTS:
        raise GraspdError(f"layout must be one of {', '.join(LAYOUTS)}, got {layout!r}")
    many = grasp_file_or_path if isinstance(grasp_file_or_path, (list, tuple)) else [grasp_file_or_path]
    files = [f if isinstance(f, GraspFile) else load_grasps(f) for f in many]
    if not files:
        raise GraspdError("export_dexgraspbench: no grasp files")
    gf = files[0]
    key = lambda h: (h["urdf"], h.get("base_link"), h.get("geometry", "collision"))  # noqa: E731
    for f in files[1:]:
        if key(f.hand) != key(gf.hand):
            raise GraspdError(f"{f.path}: another hand ({f.hand['urdf']}) than {gf.path} ({gf.hand['urdf']}); "
                              "export each hand to its own folder")
    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    hand = Hand.from_urdf(**_hand_kwargs(gf.hand))
    if mjcf is None:
        hand_name = _safe(Path(gf.hand["urdf"]).stem)
        xml = write_hand_mjcf(hand, out / "hand" / f"{hand_name}.xml", hand_meshes, model=hand_name)
    else:
        xml = Path(mjcf).resolve()
        if not xml.is_file():
            raise GraspdError(f"cannot open the hand MJCF '{mjcf}'", "IO")
    hm = HandMjcf(xml, hand)

    groups = {}
    for f in files:
        for g in f.grasps:
            o = g.object or f.object
            groups.setdefault((o["mesh"], o["scale"]), (o, []))[1].append(g)
    taken, objects, written, cache = {}, {}, [], {}
    err_p = err_r = 0.0
    for o, gs in groups.values():
        d, mesh = _export_object(o, out, taken)
        objects[d.name] = str(d)
        need = [k for k, g in enumerate(gs) if g.pregrasp_joint_positions is None or g.squeeze_joint_positions is None]
        pre_sq = {}
        if need:
            P, S = _approach_q(hand, mesh, [gs[k] for k in need], cache)
            pre_sq = {k: (P[i], S[i]) for i, k in enumerate(need)}
        gdir = out / "grasp" / d.name
        gdir.mkdir(parents=True, exist_ok=True)
        for stale in gdir.glob("*.npy"):  # their evaluator globs the folder
            stale.unlink()
        for k, g in enumerate(gs):
            base, q = g.base_pose(), hand.q_from_dict(g.joint_positions)
            if k in pre_sq:
                q_pre, q_sq = pre_sq[k]
            else:
                q_pre = hand.q_from_dict(g.pregrasp_joint_positions, default=q)
                q_sq = hand.q_from_dict(g.squeeze_joint_positions, default=q)
            rec = dict(obj_path=str(d), obj_pose=np.array([0.0, 0, 0, 1, 0, 0, 0]), obj_scale=float(o["scale"]),
                       graspd_id=str(g.id))
            for key, qq in (("pregrasp", q_pre), ("grasp", q), ("squeeze", q_sq)):
                full = hm.qpos(base, qq)
                if layout == "qpos":
                    rec[f"{key}_qpos"] = full
                else:
                    rec[f"{key}_pose"], rec[f"{key}_qpos"] = full[:7].copy(), full[7:].copy()
            if layout == "qpos":
                rec["init_qpos"] = rec["pregrasp_qpos"].copy()
            ep, er = hm.link_frame_error(base, q)
            err_p, err_r = max(err_p, ep), max(err_r, er)
            path = gdir / f"{k}.npy"
            np.save(path, rec, allow_pickle=True)
            written.append((str(path), str(g.id)))
    return dict(hand_xml=str(xml), joint_names=list(hm.joint_names), root_offset=hm.root_offset.tolist(),
                objects=objects, grasps=written, layout=layout, link_error_m=err_p, link_error_rad=err_r,
                out_dir=os.fspath(out))
