"""`graspd_cli view`: open grasp files, evaluation results or a dataset in the 3-D web viewer
(run by the binary through graspd._commands; docs/cli.md#view, docs/viewer.md)."""

from __future__ import annotations

import argparse
import sys


def view_main(argv) -> int:
    from .view_data import SORTS

    ap = argparse.ArgumentParser(
        prog="graspd_cli view",
        description="Serve a 3-D web viewer (viser) of grasps: the object, the posed hand, contact points coloured "
                    "by normal force with force arrows, the grasps with their metrics to step through, and the "
                    "optimisation history on a slider (docs/viewer.md). Open the printed address in a browser.")
    ap.add_argument("files", nargs="+", metavar="FILE",
                    help="grasp files, an evaluation's records.json (or its folder), dataset folders")
    ap.add_argument("--port", type=int, default=8080,
                    help="port to serve on (8080; 0: a free one; a busy one: the next)")
    ap.add_argument("--host", default="127.0.0.1", help="address to bind (127.0.0.1; 0.0.0.0 serves other machines)")
    ap.add_argument("--sort", choices=list(SORTS), default="file order", help="initial order of the grasp list")
    ap.add_argument("--points", type=int, default=3000, help="contact points of the hand, for the forces (3000)")
    ap.add_argument("--resolution", type=int, default=256,
                    help="SDF grid cells of the object along its longest axis, for the forces (256, as synthesis)")
    ap.add_argument("--grasp", default=None, metavar="ID", help="show this grasp first (its id in the file)")
    ap.add_argument("--step", type=int, default=None, metavar="K",
                    help="show the grasp at its K-th recorded history step (0: the first; default: the final grasp)")
    ap.add_argument("--screenshot", default=None, metavar="PNG",
                    help="write a picture of the viewer from headless Chromium to PNG and exit")
    ap.add_argument("--size", default="1280x720", metavar="WxH", help="--screenshot's size in pixels (1280x720)")
    args = ap.parse_args(argv)

    import graspd
    from graspd.viewer import view

    try:
        if args.screenshot:
            try:
                size = tuple(int(s) for s in args.size.lower().split("x"))
                assert len(size) == 2 and min(size) > 0
            except (ValueError, AssertionError):
                ap.error(f"--size: expected WxH in pixels, got {args.size!r}")
            v = view(args.files, port=args.port, host=args.host, block=False, n_points=args.points,
                     resolution=args.resolution, sort=args.sort, grasp=args.grasp, step=args.step)
            try:
                v.screenshot(args.screenshot, size=size)
            finally:
                v.stop()
            print(f"wrote {args.screenshot}")
        else:
            view(args.files, port=args.port, host=args.host, block=True, n_points=args.points,
                 resolution=args.resolution, sort=args.sort, grasp=args.grasp, step=args.step)
    except graspd.GraspdError as e:
        print(f"graspd_cli view: {e}", file=sys.stderr)
        return 1
    return 0
