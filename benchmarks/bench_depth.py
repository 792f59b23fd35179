"""Fusion speed: 15 depth images of 640 x 480 (the paper's 3 elevations x 5 turntable angles)
of the pybullet_data mug into a 256^3 grid, graspd side by side with Open3D's TSDF volume
(when open3d is installed) in the same run; and the depth renderer (graspd.depth.render_depth)
against trimesh's ray caster on the same rays of one view.

    python benchmarks/bench_depth.py [--resolution 256]

graspd's figures: the fusion alone (depth.fuse_field: TSDF with space carving) and the whole
of Object.from_depth (fusion, watertight mesh, its SDF grid); Open3D's is TSDF integration
only (no carving, no mesh).
"""

import argparse
import os
import time
import warnings

import numpy as np

import graspd
from graspd import depth as D

import sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _machine import cpu_model  # noqa: E402


def trimesh_view(mesh, K, T, W, H):
    """One view's z-depth by trimesh's ray caster (first hits of the same pixel rays)."""
    c, r = np.meshgrid(np.arange(W), np.arange(H))
    d_cam = np.stack([(c - K[2]) / K[0], (r - K[3]) / K[1], np.ones((H, W))], -1).reshape(-1, 3)
    d = d_cam @ T[:3, :3].T
    t = time.perf_counter()
    loc, ray, _ = mesh.ray.intersects_location(np.repeat(T[:3, 3][None], len(d), 0), d, multiple_hits=False)
    dt = time.perf_counter() - t
    z = np.zeros(len(d))
    z[ray] = (loc - T[:3, 3]) @ T[:3, 2]
    return z.reshape(H, W), dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--resolution", type=int, default=256)
    args = ap.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mug = graspd.Object.from_mesh(graspd.assets.pybullet_data_path("objects/mug.obj"))
    true = mug.mesh
    lo, hi = mug.bbox_min, mug.bbox_max
    K = D.intrinsics(640, 480, 45)
    poses = D.turntable_poses(0.5 * (lo + hi), 0.45)
    exact = graspd.ExactMesh(true.vertices, true.faces)
    t = time.perf_counter()
    imgs = np.stack([D.render_depth(exact, K, T, 640, 480) for T in poses])
    t_render = time.perf_counter() - t
    bounds = (lo - 0.01, hi + 0.01)
    D.fuse_field(imgs[:1], K, poses[:1], resolution=16, bounds=bounds)  # warm-up
    t = time.perf_counter()
    D.fuse_field(imgs, K, poses, resolution=args.resolution, bounds=bounds)
    t_fuse = time.perf_counter() - t
    t = time.perf_counter()
    obj = graspd.Object.from_depth(imgs, K, poses, resolution=args.resolution, bounds=bounds,
                                   sdf_resolution=args.resolution)
    t_graspd = time.perf_counter() - t
    peer = "n/a (pip install open3d)"
    try:
        import open3d as o3d

        vol = o3d.pipelines.integration.UniformTSDFVolume(
            length=float((hi - lo).max() + 0.02), resolution=args.resolution,
            sdf_trunc=float(3 * ((hi - lo).max() + 0.02) / args.resolution),
            color_type=o3d.pipelines.integration.TSDFVolumeColorType.NoColor, origin=(lo - 0.01).tolist())
        intr = o3d.camera.PinholeCameraIntrinsic(640, 480, *K)
        t = time.perf_counter()
        for d, T in zip(imgs, poses):
            rgbd = o3d.geometry.RGBDImage.create_from_color_and_depth(
                o3d.geometry.Image(np.zeros((480, 640, 3), np.uint8)), o3d.geometry.Image(d), depth_scale=1.0,
                depth_trunc=10.0, convert_rgb_to_intensity=False)
            vol.integrate(rgbd, intr, np.linalg.inv(T))
        peer = f"{time.perf_counter() - t:.2f} s"
    except ImportError:
        pass
    t = time.perf_counter()
    ours = D.render_depth(exact, K, poses[7], 640, 480)
    t_one = time.perf_counter() - t
    theirs, t_peer = trimesh_view(true, K, poses[7], 640, 480)
    agree = np.mean((ours > 0) == (theirs > 0))
    print(f"{cpu_model()}, {os.cpu_count()} cores; mug, 15 views of 640 x 480, {args.resolution}^3\n")
    print("| depth renderer, one view of 640 x 480 | graspd render_depth | trimesh ray.intersects_location |")
    print("|---|---|---|")
    print(f"| time | {t_one:.3f} s (all 15 views: {t_render:.2f} s) | {t_peer:.2f} s "
          f"({type(true.ray).__module__.split('.')[-1]}) |")
    print(f"| hit/miss agreement | {agree:.5f} | |\n")
    print("| | graspd | Open3D UniformTSDFVolume.integrate |")
    print("|---|---|---|")
    print(f"| fusion (TSDF + carving), {args.resolution}^3 nodes | {t_fuse:.2f} s | {peer} |")
    print(f"| Object.from_depth (fusion, mesh, SDF grid) | {t_graspd:.2f} s | |")
    print(f"\nfused mesh: {len(obj.mesh.faces)} triangles, watertight {obj.mesh.is_watertight}")


if __name__ == "__main__":
    main()
