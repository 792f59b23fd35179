"""SDF grid construction: graspd vs Open3D's RaycastingScene (when installed).

Builds a 256-cell grid of a ~50,000-triangle mesh (the pybullet_data duck, subdivided)
and of the 864-triangle pybullet_data mug, and prints a table with both tools timed in
the same run and the largest difference between them on the grid nodes.

    python benchmarks/bench_sdf.py [--resolution 256] [--threads N]
"""

import argparse
import os
import time
import warnings

import numpy as np
import trimesh

import graspd


def open3d_sdf(mesh, nodes):
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    tm = o3d.t.geometry.TriangleMesh()
    tm.vertex.positions = o3d.core.Tensor(np.asarray(mesh.vertices, dtype=np.float32))
    tm.triangle.indices = o3d.core.Tensor(np.asarray(mesh.faces, dtype=np.int32))
    scene.add_triangles(tm)
    t = time.perf_counter()
    d = scene.compute_signed_distance(o3d.core.Tensor(nodes.astype(np.float32))).numpy()
    return d, time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    graspd.set_num_threads(args.threads)
    duck = trimesh.load(graspd.assets.pybullet_data_path("duck.obj"), force="mesh", skip_materials=True)
    duck.apply_scale(0.08 / duck.extents.max())
    big = duck.subdivide().subdivide()  # 67,392 faces
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mug = graspd.Object.from_mesh(graspd.assets.pybullet_data_path("objects/mug.obj"), resolution=8).mesh
    cases = [("duck x16 (subdivided twice)", big), ("pybullet mug", mug)]
    try:
        import open3d  # noqa: F401

        have_o3d = True
    except ImportError:
        have_o3d = False
    rows = []
    for name, mesh in cases:
        t = time.perf_counter()
        obj = graspd.Object.from_mesh(mesh, resolution=args.resolution)
        tg = time.perf_counter() - t
        row = [name, len(mesh.faces), "x".join(map(str, obj.dims)), f"{tg:.2f}"]
        if have_o3d:
            nz, ny, nx = obj.values.shape
            k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
            nodes = (obj.origin + obj.spacing * np.stack([i, j, k], -1)).reshape(-1, 3)
            d, to = open3d_sdf(mesh, nodes)
            diff = np.abs(obj.values.ravel() - d)
            row += [f"{to:.2f}", f"{to / tg:.1f}x", f"{diff.max():.2e}", f"{np.median(diff):.1e}"]
        else:
            row += ["n/a (pip install open3d)", "", "", ""]
        rows.append(row)
    hdr = ["mesh", "faces", "grid", "graspd [s]", "Open3D [s]", "speed-up", "max |diff| [m]", "median |diff|"]
    print(f"SDF grid build, resolution {args.resolution}, {graspd.get_num_threads()} threads, "
          f"{os.cpu_count()} cores\n")
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    for r in rows:
        print("| " + " | ".join(str(c) for c in r) + " |")


if __name__ == "__main__":
    main()
