"""`graspd_cli fuse`: depth images (16-bit PNG or NPY), optional segmentation masks and a JSON of cameras ->
object grid + mesh."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from ._png import read_png  # noqa: F401 (graspd._fuse_cli.read_png, as before)
from .depth import metres_per_unit, read_depth, read_mask

CAMERAS_HELP = """cameras JSON (docs/depth.md):
  {"intrinsics": [fx, fy, cx, cy],            (or per image)
   "depth_scale": 1000,                       (PNG units per metre, 1000 = millimetres; or metres
                                               per unit if < 1, e.g. 0.001; --depth-scale wins)
   "bounds": [[x0, y0, z0], [x1, y1, z1]],    (optional region to fuse, object frame)
   "plane": [nx, ny, nz, d],                  (optional support plane n.x + d = 0)
   "images": [{"file": "0000.png",            (16-bit greyscale PNG, 0 = invalid; or .npy)
               "mask": "0000_mask.png",       (optional, for every image or none: 0 = not the object)
               "pose": [[...4x4 camera-to-object...]]}, ...]}"""


def fuse_main(argv) -> int:
    ap = argparse.ArgumentParser(prog="graspd_cli fuse", formatter_class=argparse.RawDescriptionHelpFormatter,
                                 description="Fuse depth images into an object (docs/depth.md): writes the SDF "
                                             "grid and the fused watertight mesh.", epilog=CAMERAS_HELP)
    ap.add_argument("cameras", help="cameras JSON; image files are relative to it")
    ap.add_argument("-o", "--out", required=True, help="output grid file (.sdf, for Object.load / graspd_cli sdf)")
    ap.add_argument("--mesh", default=None, help="also write the fused mesh (.obj, .stl, .ply)")
    ap.add_argument("--resolution", type=int, default=128, help="fusion nodes along the longest side (128)")
    ap.add_argument("--sdf-resolution", type=int, default=256, help="cells of the final grid (256)")
    ap.add_argument("--trunc", type=float, default=0.0, help="truncation distance [m] (0: 3 node spacings)")
    ap.add_argument("--depth-scale", default=None, metavar="S",
                    help="PNG depth units per metre (1000 = millimetres, as RealSense and Azure Kinect write), or "
                         "metres per unit if below 1 (0.001); overrides the cameras file's depth_scale (default 1000)")
    ap.add_argument("--missing", choices=("free", "unknown"), default="free",
                    help="without masks, what a 0 pixel away from valid depth means: background (free, the default) "
                         "or no information")
    args = ap.parse_args(argv)
    import graspd

    try:
        path = Path(args.cameras)
        try:
            cfg = json.loads(path.read_text())
        except OSError as e:
            raise graspd.GraspdError(f"cannot read cameras file '{path}': {e.strerror}", "IO") from None
        except json.JSONDecodeError as e:
            raise graspd.GraspdError(f"{path}:{e.lineno}: not valid JSON: {e.msg}", "PARSE") from None
        images = cfg.get("images")
        if not isinstance(images, list) or not images:
            raise graspd.GraspdError(f"{path}: 'images' must be a non-empty list", "PARSE")
        if args.depth_scale is not None:
            scale = metres_per_unit(args.depth_scale, "--depth-scale")
        else:
            scale = metres_per_unit(cfg.get("depth_scale", 1000), f"{path}: depth_scale")
        has_mask = [isinstance(im, dict) and im.get("mask") is not None for im in images]
        if any(has_mask) and not all(has_mask):
            raise graspd.GraspdError(
                f"{path}: images {', '.join(str(i) for i, m in enumerate(has_mask) if m)} have a 'mask' and "
                f"images {', '.join(str(i) for i, m in enumerate(has_mask) if not m)} do not: give a mask for every "
                "image or for none", "INVALID_ARGUMENT")
        depth, masks, poses, K = [], [], [], []
        for i, im in enumerate(images):
            f = path.parent / im["file"]
            if not f.exists():
                raise graspd.GraspdError(f"{path}: images[{i}]: no such file '{f}'", "IO")
            try:
                d = read_depth(f, scale)
            except ValueError as e:
                raise graspd.GraspdError(str(e), "PARSE") from None
            if depth and d.shape != depth[0].shape:
                raise graspd.GraspdError(f"{path}: images[{i}] '{f.name}' is {d.shape[1]} x {d.shape[0]}, images[0] "
                                         f"{depth[0].shape[1]} x {depth[0].shape[0]}: the depth images differ in size",
                                         "INVALID_ARGUMENT")
            if has_mask[i]:
                mf = path.parent / im["mask"]
                if not mf.exists():
                    raise graspd.GraspdError(f"{path}: images[{i}]: no such mask file '{mf}'", "IO")
                try:
                    m = read_mask(mf)
                except ValueError as e:
                    raise graspd.GraspdError(str(e), "PARSE") from None
                if m.shape != d.shape:
                    raise graspd.GraspdError(f"{path}: images[{i}]: mask '{mf.name}' is {m.shape[1]} x {m.shape[0]}, "
                                             f"its depth image '{f.name}' {d.shape[1]} x {d.shape[0]}",
                                             "INVALID_ARGUMENT")
                masks.append(m)
            depth.append(d)
            poses.append(np.asarray(im["pose"], dtype=np.float64))
            K.append(np.asarray(im.get("intrinsics", cfg.get("intrinsics")), dtype=np.float64))
        depth = np.stack(depth)
        masks = np.stack(masks) if masks else None
        valid = depth[depth > 0] if masks is None else depth[(depth > 0) & masks]
        if valid.size:
            print(f"depth {valid.min():.3g} - {valid.max():.3g} m (median {np.median(valid):.3g} m) at "
                  f"{scale:.6g} m per unit" + ("" if masks is None else f", {masks.mean():.1%} of pixels in the masks"))
        t0 = time.perf_counter()
        obj = graspd.Object.from_depth(depth, np.stack(K), np.stack(poses), resolution=args.resolution,
                                       bounds=cfg.get("bounds"), trunc=args.trunc, plane=cfg.get("plane"),
                                       missing=args.missing, sdf_resolution=args.sdf_resolution, masks=masks)
        secs = time.perf_counter() - t0
        obj.save(args.out)
        print(f"fused {len(depth)} images ({depth.shape[2]} x {depth.shape[1]}"
              f"{', masked' if masks is not None else ''}) in {secs:.2f} s: {obj}")
        print(f"wrote {args.out}")
        if args.mesh:
            obj.mesh.export(args.mesh)
            print(f"wrote {args.mesh} ({len(obj.mesh.faces)} triangles, watertight {obj.mesh.is_watertight})")
    except (graspd.GraspdError, KeyError, TypeError) as e:
        msg = f"missing field {e}" if isinstance(e, KeyError) else str(e)
        print(f"graspd_cli fuse: {msg}", file=sys.stderr)
        return 1
    return 0
