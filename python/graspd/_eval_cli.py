"""`graspd_cli eval`: evaluate grasp files and write the results table (run by the binary
through graspd._commands)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def eval_main(argv) -> int:
    from graspd.metrics import HOLD_MESH_TRIANGLES

    ap = argparse.ArgumentParser(
        prog="graspd_cli eval",
        description="Evaluate the grasps of one or more grasp files (docs/grasp_format.md) and print the "
                    "results table: CA, IV, CA/IV, epsilon, Vol, SD and hold rate per object and overall.")
    ap.add_argument("files", nargs="+", help="grasp files (JSON)")
    ap.add_argument("--top-k", type=int, default=None, metavar="K",
                    help="keep the K grasps of each object with the lowest simulation displacement")
    ap.add_argument("-o", "--out", default=None, metavar="DIR",
                    help="write results.md, results.csv, grasps.csv and records.json here "
                         "(default: <first file>_eval/)")
    ap.add_argument("-j", "--workers", type=int, default=0, help="processes (0 = all cores, the default)")
    ap.add_argument("--metrics", default=",".join(("ca", "iv", "iv_exact", "epsilon", "sd", "hold")),
                    help="comma-separated subset of ca,iv,iv_exact,epsilon,sd,hold,self_penetration,mj_hold "
                         "(mj_hold: the MuJoCo judge, needs pip install 'graspd[mujoco]')")
    ap.add_argument("--voxel-size", type=float, default=None, help="voxel size of CA and IV [m] (1e-3)")
    ap.add_argument("--mu", type=float, default=None, help="friction coefficient of the wrench space (0.8)")
    ap.add_argument("--approach", choices=("file", "compute"), default=None,
                    help="mj_hold's pre-grasp and squeeze: the grasps' own where they carry them (file, the "
                         "default) or always derived by the rule (compute)")
    ap.add_argument("--pregrasp-open", type=float, default=None, metavar="F",
                    help="the rule's smallest share of a finger's way to its opening limits (0.05)")
    ap.add_argument("--squeeze", type=float, default=None, metavar="F",
                    help="the rule's share of that way the squeeze closes past the grasp (0.4)")
    ap.add_argument("--squeeze-travel", type=float, default=None, metavar="M",
                    help="the rule's least travel of a finger's contact points in the squeeze [m] (0.02; 0: off)")
    ap.add_argument("--mj-tip-stiffness", type=float, default=None, metavar="N_PER_M",
                    help="mj_hold's position gains as a fingertip stiffness [N/m] (120, DexGraspBench's Allegro gains)")
    ap.add_argument("--hold-hand", choices=("auto", "mesh", "convex"), default=None,
                    help="the hold test's hand bodies: the link geometry as triangle meshes (mesh) or as convex "
                         "pieces (convex: far faster on hands of large meshes, but a quarter of the verdicts "
                         f"differ, docs/benchmarks.md); auto (the default): mesh up to {HOLD_MESH_TRIANGLES:,} triangles, "
                         "else convex")
    ap.add_argument("--hold-object", choices=("vhacd", "coacd"), default=None,
                    help="the hold test's object shape: the SD protocol's V-HACD hulls (vhacd, the default) or its "
                         "CoACD pieces (coacd: 5x closer to a concave surface, about 2x slower there; "
                         "docs/evaluation.md)")
    ap.add_argument("--render", type=int, default=0, metavar="N",
                    help="write PNG pictures of the N best grasps (lowest SD, else file order) to DIR")
    ap.add_argument("--render-quality", type=float, default=1.0, metavar="Q",
                    help="the pictures' light-map quality (graspd.render_meshes' quality): below 1 faster and "
                         "coarser shadows, e.g. 0.3 about 3x faster (default 1)")
    ap.add_argument("--export", default=None, metavar="EXT",
                    help="also write each evaluated grasp's posed hand mesh to DIR as hand_<id>.EXT (obj, ply, glb, stl)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    args = ap.parse_args(argv)
    if not (args.render_quality > 0 and args.render_quality < float("inf")):
        ap.error(f"--render-quality must be a finite number > 0, got {args.render_quality}")

    import graspd
    from graspd.report import grasps_csv, summarize, table_csv, table_markdown, top_k

    metrics = tuple(m.strip() for m in args.metrics.split(",") if m.strip())
    params = {}
    if args.voxel_size is not None:
        params["voxel_size"] = args.voxel_size
    if args.mu is not None:
        params["mu"] = args.mu
    for k in ("approach", "pregrasp_open", "squeeze", "squeeze_travel", "mj_tip_stiffness", "hold_hand", "hold_object"):
        if getattr(args, k) is not None:
            params[k] = getattr(args, k)
    t0 = time.perf_counter()
    records = []
    try:
        for f in args.files:
            if not args.quiet:
                print(f"evaluating {f}", flush=True)
            records += graspd.evaluate_file(f, metrics=metrics, workers=args.workers, progress=not args.quiet,
                                            **params)
        if args.top_k is not None:
            records = top_k(records, args.top_k)
    except graspd.GraspdError as e:
        print(f"graspd_cli eval: {e}", file=sys.stderr)
        return 1
    secs = time.perf_counter() - t0
    rows = summarize(records)
    md = table_markdown(rows)
    print()
    print(md)
    print(f"\n{len(records)} grasps in {secs:.1f} s ({secs / max(1, len(records)):.2f} s per grasp)")
    out = Path(args.out) if args.out else Path(args.files[0]).with_suffix("").with_name(
        Path(args.files[0]).stem + "_eval")
    out.mkdir(parents=True, exist_ok=True)
    title = "top-%d grasps per object by SD" % args.top_k if args.top_k else "all grasps"
    (out / "results.md").write_text(f"# Grasp evaluation ({title})\n\n{md}\n")
    (out / "results.csv").write_text(table_csv(rows))
    (out / "grasps.csv").write_text(grasps_csv(records))
    (out / "records.json").write_text(json.dumps(records, indent=1, default=float) + "\n")
    print(f"wrote {out}/results.md, results.csv, grasps.csv, records.json")
    if args.render or args.export:
        try:
            _pictures_and_meshes(args, records, out)
        except graspd.GraspdError as e:
            print(f"graspd_cli eval: {e}", file=sys.stderr)
            return 1
    return 0


def _pictures_and_meshes(args, records, out):
    """Render the best grasps and export posed hand meshes, per grasp file."""
    import graspd
    from graspd.evaluate import _hand_kwargs
    from graspd.render import render_grasp

    wanted = {(r["object"], r["id"]) for r in records}
    ranked = sorted(records, key=lambda r: r.get("sd_cm", 0.0))
    best = {(r["object"], r["id"]) for r in ranked[:args.render]}
    for f in args.files:
        gf = graspd.load_grasps(f)
        hand = graspd.Hand.from_urdf(**_hand_kwargs(gf.hand))
        for g in gf.grasps:
            obj = g.object or gf.object
            key = (obj["name"], g.id)
            if key not in wanted:
                continue
            safe = "".join(c if c.isalnum() or c in "-_+." else "_" for c in f"{obj['name']}_{g.id}")
            if args.export:
                q = hand.q_from_dict(g.joint_positions)
                path = out / f"hand_{safe}.{args.export}"
                hand.mesh(g.base_pose(), q).export(path)
                print(f"wrote {path}")
            if key in best:
                mesh = graspd.ExactMesh.from_file(obj["mesh"], obj["scale"])
                path = out / f"grasp_{safe}.png"
                render_grasp(hand, mesh, g, str(path), quality=args.render_quality)
                print(f"wrote {path}")
