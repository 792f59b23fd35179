"""Accuracy of objects fused from depth (docs/depth.md): the 6x6x12 cm box and the
pybullet_data mug on a table, 15 views of 320 x 240 (3 elevations x 5 azimuths at 0.45 m),
exact depth (fused with missing="free") and with the sensor noise model (fused with the
object's segmentation masks, and without masks with missing="unknown"), and the box floating,
seen from 15-65 degrees only; fused at resolution 128. Prints the symmetric surface distance to
the true mesh, the volume, the share of agreeing signs more than 2 voxels from the surface, and
whether the fused surface is closed (the set-up tests_py/test_depth.py asserts).

    python examples/depth_accuracy.py
"""

import warnings

import numpy as np
import trimesh

import graspd
from graspd import depth as D

W, H = 320, 240


def views(mesh, center, table_z, noise, elevations=(10.0, 35.0, 60.0)):
    """(images, masks, K, poses): the object on a 60 cm table (table_z: its top) or floating (None)."""
    seen = graspd.ExactMesh(mesh.vertices, mesh.faces)
    if table_z is not None:
        table = trimesh.creation.box((0.6, 0.6, 0.02))
        table.apply_translation((0, 0, table_z - 0.01))
        seen = graspd.ExactMesh(np.concatenate([mesh.vertices, table.vertices]),
                                np.concatenate([mesh.faces, table.faces + len(mesh.vertices)]))
    K = D.intrinsics(W, H, 45)
    poses = D.turntable_poses(center, 0.45, elevations_deg=elevations)
    imgs, masks = [], []
    for i, T in enumerate(poses):
        d, n = D.render_depth(seen, K, T, W, H, normals=True)
        imgs.append(D.add_sensor_noise(d, n, K, seed=i) if noise else d)
        masks.append(D.render_depth(mesh, K, T, W, H) > 0)
    return np.stack(imgs), np.stack(masks), K, poses


def main():
    box = trimesh.creation.box((0.06, 0.06, 0.12))
    box.apply_translation((0, 0, 0.06))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mug = graspd.Object.from_mesh(graspd.assets.pybullet_data_path("objects/mug.obj"), resolution=128)
    cases = []
    for name, true in (("6x6x12 cm box", box), ("pybullet_data mug", mug.mesh)):
        cases += [(name, true, "on a table", "exact", "free"), (name, true, "on a table", "noise model", "masks"),
                  (name, true, "on a table", "noise model", "unknown")]
    cases += [("6x6x12 cm box", box, "floating, 15-65 deg", "exact", "free"),
              ("6x6x12 cm box", box, "floating, 15-65 deg", "noise model", "masks")]
    print("| object | scene | depth | fused with | voxel [mm] | surface distance 90% [mm] | 99% [mm] | volume | "
          "signs agreeing | closed |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, true, scene, depth, how in cases:
        lo, hi = true.bounds
        floating = scene.startswith("floating")
        imgs, masks, K, poses = views(true, 0.5 * (lo + hi), None if floating else lo[2], depth != "exact",
                                      (15.0, 40.0, 65.0) if floating else (10.0, 35.0, 60.0))
        kw = dict(masks=masks) if how == "masks" else dict(missing=how)
        obj = graspd.Object.from_depth(imgs, K, poses, resolution=128, bounds=(lo - 0.01, hi + 0.01),
                                       plane=None if floating else (0, 0, 1, -lo[2]), **kw)
        fused = obj.mesh
        voxel = (obj.bbox_max - obj.bbox_min).max() / 127
        a, b = graspd.ExactMesh(true.vertices, true.faces), graspd.ExactMesh(fused.vertices, fused.faces)
        d = np.abs(np.concatenate([a.signed_distance(fused.sample(20000, seed=1)),
                                   b.signed_distance(true.sample(20000, seed=2))]))
        g = np.stack(np.meshgrid(*[np.linspace(obj.bbox_min[k], obj.bbox_max[k], 40) for k in range(3)],
                                 indexing="ij"), -1).reshape(-1, 3)
        s_true = a.signed_distance(g)
        far = np.abs(s_true) > 2 * voxel
        agree = np.mean(np.sign(obj.sdf(g)[0][far]) == np.sign(s_true[far]))
        vol = f"{100 * (fused.volume / true.volume - 1):+.1f}%" if true.is_watertight else ""
        print(f"| {name} | {scene} | {depth} | {'masks' if how == 'masks' else f'missing={how}'} | "
              f"{voxel * 1e3:.2f} | {np.percentile(d, 90) * 1e3:.2f} | {np.percentile(d, 99) * 1e3:.2f} | {vol} | "
              f"{100 * agree:.1f}% | {'yes' if fused.is_watertight else 'no'} |", flush=True)


if __name__ == "__main__":
    main()
