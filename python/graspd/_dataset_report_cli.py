"""`graspd_cli dataset summary / export` (dispatched by graspd._dataset_cli; docs/dataset.md#summary,
docs/dataset.md#export)."""

from __future__ import annotations

import argparse
import sys

#: the formats of `dataset export` (graspd.dataset_export.FORMATS; repeated here so that --help
#: does not import numpy's dependants)
FORMATS = ("dexgraspnet", "npz")


def summary_main(argv) -> int:
    ap = argparse.ArgumentParser(prog="graspd_cli dataset summary",
                                 description="Write the Markdown report of a dataset folder: yield per object, "
                                             "metric histograms, throughput, failures, a gallery of accepted grasps "
                                             "(read from DIR; nothing is re-run).")
    ap.add_argument("dir", metavar="DIR", help="the dataset folder")
    ap.add_argument("-o", "--out", metavar="REPORT_DIR", default=None, help="where to write it (default DIR/report)")
    ap.add_argument("--gallery", type=int, default=12, metavar="N",
                    help="renders of accepted grasps, one object after the other (default 12; 0: none)")
    args = ap.parse_args(argv)
    if args.gallery < 0:
        ap.error(f"--gallery must be at least 0, got {args.gallery}")

    import graspd
    from graspd.dataset_summary import summary

    try:
        r = summary(args.dir, args.out, gallery=args.gallery)
    except graspd.GraspdError as e:
        print(f"graspd_cli dataset summary: {e}", file=sys.stderr)
        return 1
    print(f"{r['report']}: {r['accepted']}/{r['grasps']} grasps accepted, {len(r['objects'])} objects, "
          f"{len(r['plots'])} plots, {len(r['gallery'])} renders")
    for e in r["gallery_errors"]:
        print(f"graspd_cli dataset summary: warning: render failed: {e}", file=sys.stderr)
    return 0


def export_main(argv) -> int:
    ap = argparse.ArgumentParser(prog="graspd_cli dataset export",
                                 description="Export the grasps of a dataset folder: DexGraspNet's layout (one .npy "
                                             "per object) or one NPZ of arrays (docs/dataset.md#export).")
    ap.add_argument("dir", metavar="DIR", help="the dataset folder")
    ap.add_argument("--format", required=True, choices=FORMATS, help="dexgraspnet (a folder) or npz (a file)")
    ap.add_argument("-o", "--out", required=True, metavar="OUT", help="the folder (dexgraspnet) or file (npz)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--accepted-only", dest="accepted_only", action="store_true", default=True,
                   help="only the grasps the rule accepted (default)")
    g.add_argument("--all", dest="accepted_only", action="store_false", help="every grasp, with its verdict")
    args = ap.parse_args(argv)

    import graspd
    from graspd.dataset_export import export

    try:
        r = export(args.dir, args.out, format=args.format, accepted_only=args.accepted_only)
    except graspd.GraspdError as e:
        print(f"graspd_cli dataset export: {e}", file=sys.stderr)
        return 1
    print(f"{r['out']}: {r['grasps']} grasps ({'accepted only' if args.accepted_only else 'all'}) in "
          f"{len(r['files'])} file{'s' if len(r['files']) != 1 else ''} ({r['format']})")
    return 0
