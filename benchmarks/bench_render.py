"""Rendering speed: one Allegro grasp of the pybullet_data mug (5,300 + 860 triangles), graspd's
numpy renderer (soft shadows, ambient occlusion, translucent object; docs/plots.md) side by side
with PyBullet's TinyRenderer (flat-shaded, opaque: what graspd used before) in the same run.

    python benchmarks/bench_render.py [--size 480x400] [--repeat 3]

Prints CPU seconds of this process (time.process_time; the machine may be shared) and wall
seconds, the best of --repeat runs.
"""

import argparse
import time

import numpy as np
import trimesh

import graspd


from _machine import cpu_model  # noqa: E402


def tiny_renderer(meshes, size, view_dir=(1.0, -1.2, 0.8), distance_scale=2.2):
    """PyBullet's TinyRenderer on flat-shaded meshes (graspd.render before the numpy renderer)."""
    import pybullet as p

    cid = p.connect(p.DIRECT)
    try:
        allv = []
        for v, f, rgba in meshes:
            tri = v[f].reshape(-1, 3)
            n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
            n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
            vs = p.createVisualShape(p.GEOM_MESH, vertices=tri.tolist(), indices=list(range(len(tri))),
                                     normals=np.repeat(n, 3, axis=0).tolist(), rgbaColor=list(rgba),
                                     physicsClientId=cid)
            p.createMultiBody(baseMass=0, baseVisualShapeIndex=vs, physicsClientId=cid)
            allv.append(v)
        pts = np.concatenate(allv)
        centre = 0.5 * (pts.min(0) + pts.max(0))
        radius = float(np.linalg.norm(pts.max(0) - pts.min(0))) / 2
        d = np.asarray(view_dir, dtype=float)
        eye = centre + d / np.linalg.norm(d) * radius * distance_scale
        w, h = size
        view = p.computeViewMatrix(eye.tolist(), centre.tolist(), [0, 0, 1], physicsClientId=cid)
        proj = p.computeProjectionMatrixFOV(45, w / h, radius * 0.05, radius * 10, physicsClientId=cid)
        img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=cid)
        return np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))[:, :, :3]
    finally:
        p.disconnect(cid)


def best(fn, repeat):
    cpu, wall = [], []
    for _ in range(repeat):
        c, t = time.process_time(), time.perf_counter()
        fn()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - t)
    return min(cpu), min(wall)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="480x400")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    hand = graspd.Hand.from_urdf(graspd.assets.allegro_right_hand_urdf(), n_points=3000)
    mug = trimesh.load(graspd.assets.pybullet_data_path("objects/mug.obj"), force="mesh")
    base = np.array([0.0, 0.02, 0.16, 1.0, 0.0, 0.0, 0.0])
    q = hand.neutral()
    meshes = graspd.render.grasp_meshes(hand, mug, base, q)
    opaque = [(np.asarray(v), np.asarray(f), (*c[:3], 1.0)) for v, f, c in meshes[:2]]
    print(f"{cpu_model()}, {size[0]} x {size[1]} per view, best of {args.repeat}\n")
    print("| renderer | views | CPU s | wall s |")
    print("|---|---|---|---|")
    rows = [("graspd (numpy: shadows, AO, translucent)", 1, lambda: graspd.render_meshes(meshes, None, size)),
            ("graspd (numpy: shadows, AO, translucent)", 3, lambda: graspd.render_meshes(meshes, None, size, views=3)),
            ("graspd, quality 0.5 (the animation's)", 1,
             lambda: graspd.render_meshes(meshes, None, size, quality=0.5)),
            ("PyBullet TinyRenderer (flat, opaque)", 1, lambda: tiny_renderer(opaque, size))]
    for name, views, fn in rows:
        cpu, wall = best(fn, args.repeat)
        print(f"| {name} | {views} | {cpu:.2f} | {wall:.2f} |")


if __name__ == "__main__":
    main()
