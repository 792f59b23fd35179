"""`graspd_cli fuse`: depth images (16-bit PNG or NPY) + a JSON of cameras -> object grid + mesh."""

from __future__ import annotations

import argparse
import json
import struct
import sys
import time
import zlib
from pathlib import Path

import numpy as np

CAMERAS_HELP = """cameras JSON (docs/depth.md):
  {"intrinsics": [fx, fy, cx, cy],            (or per image)
   "depth_scale": 0.001,                      (metres per PNG unit; NPY files are metres)
   "bounds": [[x0, y0, z0], [x1, y1, z1]],    (optional region to fuse, object frame)
   "plane": [nx, ny, nz, d],                  (optional support plane n.x + d = 0)
   "images": [{"file": "0000.png", "pose": [[...4x4 camera-to-object...]]}, ...]}"""


def read_png(path):
    """A non-interlaced 8- or 16-bit greyscale PNG as a (H, W) integer array."""
    data = Path(path).read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG file")
    pos, idat, hdr = 8, [], None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if hdr is None:
        raise ValueError(f"{path}: no IHDR chunk")
    W, H, depth, ctype, _, _, interlace = hdr
    if ctype != 0 or depth not in (8, 16) or interlace:
        raise ValueError(f"{path}: depth PNGs must be 8- or 16-bit greyscale, not interlaced "
                         f"(got colour type {ctype}, {depth} bits)")
    bpp = depth // 8
    raw = zlib.decompress(b"".join(idat))
    stride = W * bpp
    out = np.zeros((H, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for r in range(H):
        f = raw[r * (stride + 1)]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=r * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        if f == 0:
            cur = line
        elif f == 1:  # Sub: a running sum along each byte lane
            for j in range(bpp):
                cur[j::bpp] = np.cumsum(line[j::bpp]) & 255
        elif f == 2:
            cur = (line + prev) & 255
        else:
            for i in range(stride):
                a = cur[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                if f == 3:
                    cur[i] = (line[i] + (a + b) // 2) & 255
                elif f == 4:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                    cur[i] = (line[i] + pr) & 255
                else:
                    raise ValueError(f"{path}: bad PNG filter {f}")
        out[r] = cur
        prev = cur
    if bpp == 2:
        return out.reshape(H, W, 2).astype(np.uint16) @ np.array([256, 1], dtype=np.uint16)
    return out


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
    ap.add_argument("--missing", choices=("free", "unknown"), default="free",
                    help="what a 0 pixel means: background (free, the default) or no information")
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
        scale = float(cfg.get("depth_scale", 0.001))
        depth, poses, K = [], [], []
        for i, im in enumerate(images):
            f = path.parent / im["file"]
            if not f.exists():
                raise graspd.GraspdError(f"{path}: images[{i}]: no such file '{f}'", "IO")
            try:
                d = np.load(f).astype(np.float32) if f.suffix == ".npy" else read_png(f).astype(np.float32) * scale
            except ValueError as e:
                raise graspd.GraspdError(str(e), "PARSE") from None
            depth.append(d)
            poses.append(np.asarray(im["pose"], dtype=np.float64))
            K.append(np.asarray(im.get("intrinsics", cfg.get("intrinsics")), dtype=np.float64))
        if len({d.shape for d in depth}) != 1:
            raise graspd.GraspdError(f"{path}: the depth images differ in size", "INVALID_ARGUMENT")
        t0 = time.perf_counter()
        obj = graspd.Object.from_depth(np.stack(depth), np.stack(K), np.stack(poses), resolution=args.resolution,
                                       bounds=cfg.get("bounds"), trunc=args.trunc, plane=cfg.get("plane"),
                                       missing=args.missing, sdf_resolution=args.sdf_resolution)
        secs = time.perf_counter() - t0
        obj.save(args.out)
        print(f"fused {len(depth)} images ({depth[0].shape[1]} x {depth[0].shape[0]}) in {secs:.2f} s: {obj}")
        print(f"wrote {args.out}")
        if args.mesh:
            obj.mesh.export(args.mesh)
            print(f"wrote {args.mesh} ({len(obj.mesh.faces)} triangles, watertight {obj.mesh.is_watertight})")
    except (graspd.GraspdError, KeyError, TypeError) as e:
        msg = f"missing field {e}" if isinstance(e, KeyError) else str(e)
        print(f"graspd_cli fuse: {msg}", file=sys.stderr)
        return 1
    return 0
