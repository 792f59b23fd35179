"""`graspd_cli plot`: plots of a grasp file's synthesis history or of an evaluation's metrics,
and an animation of one grasp's optimisation (run by the binary through graspd._commands;
docs/cli.md#plot)."""

from __future__ import annotations

import argparse
import json
import os
import sys


def plot_main(argv) -> int:
    ap = argparse.ArgumentParser(
        prog="graspd_cli plot",
        description="Plot a grasp file's synthesis history (loss terms and MDMM constraints against the steps; "
                    "grasps synthesised with --history-every K) or an evaluation's metrics (histograms; the "
                    "folder graspd_cli eval wrote, its records.json or grasps.csv). Needs matplotlib: "
                    "pip install 'graspd[plot]'.")
    ap.add_argument("file", help="a grasp file (JSON), or an evaluation folder, records.json or grasps.csv")
    ap.add_argument("-o", "--out", default=None, metavar="OUT.png",
                    help="the figure (default: FILE_history.png for a grasp file, FILE_metrics.png or "
                         "DIR/metrics.png for an evaluation)")
    ap.add_argument("--grasp", default=None, metavar="ID",
                    help="plot (and animate) this grasp alone (default: every grasp with a history; the "
                         "animation takes the first)")
    ap.add_argument("--animate", default=None, metavar="OUT.gif",
                    help="also write one grasp's optimisation as an animation: .gif, or .mp4 where ffmpeg is "
                         "on the PATH")
    ap.add_argument("--frames", type=int, default=30, help="history records in the animation, at most (30)")
    ap.add_argument("--views", type=int, default=1, help="views side by side in each animation frame (1)")
    ap.add_argument("--size", default="360x300", metavar="WxH", help="pixels of each view in the animation (360x300)")
    args = ap.parse_args(argv)
    try:
        args.size = tuple(int(v) for v in args.size.lower().split("x"))
        assert len(args.size) == 2 and min(args.size) > 0
    except (ValueError, AssertionError):
        ap.error(f"--size: expected WxH in pixels (360x300), got {args.size!r}")

    import graspd
    from graspd.plot import load_records, plot_history, plot_metrics

    try:
        kind = _kind(args.file)
        if kind == "records":
            if args.animate or args.grasp:
                raise graspd.GraspdError("--animate and --grasp take a grasp file, not an evaluation")
            records = load_records(args.file)
            out = args.out or (os.path.join(args.file, "metrics.png") if os.path.isdir(args.file)
                               else os.path.splitext(args.file)[0] + "_metrics.png")
            plot_metrics(records, out)
            print(f"wrote {out} ({len(records)} grasps)")
            return 0
        gf = graspd.load_grasps(args.file)
        grasps = gf.grasps
        if args.grasp is not None:
            grasps = [g for g in gf.grasps if str(g.id) == args.grasp]
            if not grasps:
                raise graspd.GraspdError(f"{args.file}: no grasp with id {args.grasp!r} (ids: "
                                         f"{', '.join(str(g.id) for g in gf.grasps[:10])}"
                                         f"{', ...' if len(gf.grasps) > 10 else ''})")
        out = args.out or os.path.splitext(args.file)[0] + "_history.png"
        plot_history(grasps, out)
        print(f"wrote {out}")
        if args.animate:
            g = next((g for g in grasps if (g.extra or {}).get("history")), None)
            if g is None:
                raise graspd.GraspdError(f"{args.file}: no grasp to animate has a history")
            n = _animate(gf, g, args)
            print(f"wrote {args.animate} ({n} frames, grasp {g.id})")
    except graspd.GraspdError as e:
        print(f"graspd_cli plot: {e}", file=sys.stderr)
        return 1
    return 0


def _kind(path):
    """'records' for an evaluation's output, 'grasps' for a grasp file."""
    import graspd

    if os.path.isdir(path) or path.endswith(".csv"):
        return "records"
    try:
        with open(path) as f:
            data = json.load(f)
    except OSError as e:
        raise graspd.GraspdError(f"{path}: {e.strerror}") from None
    except ValueError as e:
        raise graspd.GraspdError(f"{path}: not JSON ({e})") from None
    return "records" if isinstance(data, list) else "grasps"


def _animate(gf, g, args):
    import graspd
    from graspd.animate import animate_history
    from graspd.evaluate import _hand_kwargs

    hand = graspd.Hand.from_urdf(**_hand_kwargs(gf.hand))
    obj = g.object or gf.object
    if not obj or "mesh" not in obj:
        raise graspd.GraspdError(f"{args.file}: grasp {g.id!r} names no object mesh to draw")
    mesh = graspd.ExactMesh.from_file(obj["mesh"], obj.get("scale", 1.0))
    return animate_history(g, hand, mesh, args.animate, frames=args.frames, views=args.views,
                           size=args.size)
