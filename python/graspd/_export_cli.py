"""`graspd_cli export`: write grasp files in another benchmark's format (run by the binary
through graspd._commands; docs/cli.md#export)."""

from __future__ import annotations

import argparse
import sys


def export_main(argv) -> int:
    ap = argparse.ArgumentParser(
        prog="graspd_cli export",
        description="Write the grasps of grasp files (docs/grasp_format.md) in DexGraspBench's layout: "
                    "DIR/hand/<hand>.xml, DIR/object/<object>/..., DIR/grasp/<object>/<i>.npy "
                    "(docs/grasp_format.md#export-to-dexgraspbench).")
    ap.add_argument("files", nargs="+", help="grasp files (JSON)")
    ap.add_argument("--format", required=True, choices=("dexgraspbench",), help="the target format")
    ap.add_argument("-o", "--out", required=True, metavar="DIR", help="output folder (one per hand)")
    ap.add_argument("--mjcf", default=None, metavar="HAND.xml",
                    help="the hand's own MJCF (body and joint names the URDF's) instead of the one graspd writes")
    ap.add_argument("--layout", choices=("qpos", "pose_qpos"), default="qpos",
                    help="qpos: root pose inside each *_qpos (DexGraspBench e051dd6, the default); pose_qpos: "
                         "*_pose and *_qpos apart (their later revisions)")
    ap.add_argument("--hand-meshes", choices=("coacd", "hull"), default="coacd",
                    help="link meshes of the written MJCF: CoACD pieces of concave meshes (the MuJoCo judge's) "
                         "or one hull each")
    args = ap.parse_args(argv)

    import graspd
    from graspd.export import export_dexgraspbench

    try:
        r = export_dexgraspbench(args.files, args.out, mjcf=args.mjcf, layout=args.layout, hand_meshes=args.hand_meshes)
        print(f"{len(r['grasps'])} grasps on {', '.join(r['objects'])} -> {r['out_dir']}/grasp/")
        print(f"hand {r['hand_xml']}: root + {len(r['joint_names'])} joints ({', '.join(r['joint_names'])}); "
              f"link frames agree with the URDF to {r['link_error_m']:.2g} m, {r['link_error_rad']:.2g} rad")
    except graspd.GraspdError as e:
        print(f"graspd_cli export: {e}", file=sys.stderr)
        return 1
    return 0
