"""Grasp synthesis on a depth reconstruction (the paper's sec. 4.3): render 15 noisy depth images
of the pybullet_data mug on a table (3 elevations x 5 turntable angles, Kinect-like noise), fuse
them, synthesise Allegro grasps on the fused object and evaluate them against the TRUE mesh, next
to grasps synthesised on the true mesh.

    python examples/depth_mug.py [--num 10] [--steps 7000] [--out out/depth_mug]

Prints the GT-vs-depth table (markdown) and writes it to OUT/table.md.
"""

import argparse
import os
import time
import warnings

import numpy as np
import trimesh

import graspd
from graspd import assets
from graspd import depth as D


def scene_views(true, W=640, H=480, seed=0):
    lo, hi = true.bounds
    table = trimesh.creation.box((0.6, 0.6, 0.02))
    table.apply_translation((0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2] - 0.01))
    scene = graspd.ExactMesh(np.concatenate([true.vertices, table.vertices]),
                             np.concatenate([true.faces, table.faces + len(true.vertices)]))
    K = D.intrinsics(W, H, 45)
    poses = D.turntable_poses(0.5 * (lo + hi), 0.45)
    imgs = []
    for i, T in enumerate(poses):
        d, n = D.render_depth(scene, K, T, W, H, normals=True)
        imgs.append(D.add_sensor_noise(d, n, K, seed=seed + i))
    return np.stack(imgs), K, poses, (lo - 0.01, hi + 0.01), (0.0, 0.0, 1.0, -lo[2])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num", type=int, default=10)
    ap.add_argument("--steps", type=int, default=7000)
    ap.add_argument("--out", default="out/depth_mug")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    mesh_path = assets.pybullet_data_path("objects/mug.obj")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gt = graspd.Object.from_mesh(mesh_path)
    t = time.perf_counter()
    imgs, K, poses, bounds, plane = scene_views(gt.mesh)
    print(f"rendered 15 noisy views in {time.perf_counter() - t:.1f} s")
    t = time.perf_counter()
    fused = graspd.Object.from_depth(imgs, K, poses, resolution=128, bounds=bounds, plane=plane)
    print(f"fused in {time.perf_counter() - t:.1f} s: {fused}")
    fused.mesh.export(os.path.join(args.out, "fused_mug.stl"))
    hand = graspd.Hand.from_urdf(assets.allegro_right_hand_urdf())
    spec = assets.allegro_right_hand_spec()
    rows = []
    for name, obj in (("GT mesh", gt), ("RGB-D (15 noisy views)", fused)):
        gs = graspd.synthesize(hand, obj, num=args.num, steps=args.steps, seed=0, hand_spec=spec, progress=True)
        recs = graspd.evaluate(gs, hand, mesh_path, workers=0, object_name="mug")  # against the TRUE mesh
        r = graspd.summarize(recs)[0]
        rs = sorted(recs, key=lambda x: x["sd_cm"])
        rows.append((name, r["CA [cm^2]"], r["IV [cm^3]"], r["SD [cm]"], np.mean([x["sd_cm"] for x in rs[:2]]),
                     r["hold"]))
        print(name, rows[-1])
    lines = ["| object model | CA [cm^2] | IV [cm^3] | SD [cm] | top-2 SD [cm] | hold rate |", "|---|---|---|---|---|---|"]
    lines += [f"| {n} | {ca:.2f} | {iv:.3f} | {sd:.3f} | {sd2:.3f} | {h:.2f} |" for n, ca, iv, sd, sd2, h in rows]
    table = "\n".join(lines)
    print(table)
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write(table + "\n")


if __name__ == "__main__":
    main()
