"""Bit-for-bit check of synthesis against a reference made on another commit (for refactors:
the same grasps bit for bit where the maths does not change).

    python benchmarks/bitcheck.py make  REF.npz   # with the reference build installed
    python benchmarks/bitcheck.py check REF.npz   # with the changed build: max |diff| per case

Cases: the Allegro hand (1,000 points) on the mug and a box, five variants (default, no
relaxation, coarse-to-fine, axes+spin, paper disturbances), 2 grasps x 400 steps each, plus the
energy and its gradient at two initial parameter vectors: 22 cases, a few seconds on 2 cores."""
import sys
import numpy as np
import trimesh, tempfile, os
import graspd
from graspd import assets

def cases():
    tmp = tempfile.mkdtemp()
    box = os.path.join(tmp, "box.stl"); trimesh.creation.box((0.06, 0.06, 0.12)).export(box)
    hand = graspd.Hand.from_urdf(assets.allegro_right_hand_urdf(), n_points=1000)
    out = {}
    for oname, path in [("mug", assets.pybullet_data_path("objects/mug.obj")), ("box", box)]:
        obj = graspd.Object.from_mesh(path, resolution=64)
        for var, kw in [("default", {}), ("norelax", {"relaxed": False}), ("c2f", {"coarse_to_fine": True}),
                        ("spin", {"disturbances": "axes+spin"}), ("paper", {"disturbances": "paper"})]:
            g = graspd.synthesize(hand, obj, num=2, steps=400, seed=3, hand_spec=assets.allegro_right_hand_spec(),
                                  progress=False, threads=2, **kw)
            for k, gr in enumerate(g):
                q = np.array([gr.joint_positions[n] for n in hand.joint_names])
                losses = np.array([gr.extra["losses"][t] for t in ("task", "phys", "range", "limit", "inter", "grasp")])
                out[f"{oname}_{var}_{k}"] = np.concatenate([np.asarray(gr.base_pose(), float).ravel(), q, losses])
        # The energy and its gradient at a few parameter vectors.
        E = graspd.GraspEnergy(hand, obj)
        x = E.initial_params([0, 1])
        terms, total, grad = E.value_and_grad(x, r=0.01)
        out[f"{oname}_energy"] = np.concatenate([np.ravel(terms), np.ravel(total), np.ravel(grad)])
    return out

if __name__ == "__main__":
    mode, ref = sys.argv[1], sys.argv[2]
    got = cases()
    if mode == "make":
        np.savez(ref, **got); print("wrote", ref, len(got), "cases")
    else:
        r = np.load(ref); bad = 0
        for k in r.files:
            d = np.max(np.abs(r[k] - got[k])) if r[k].shape == got[k].shape else float("inf")
            bad += d != 0
            print(f"{k:24s} max|diff| = {d:.3g}")
        print("BITWISE EQUAL" if not bad else f"{bad} cases differ")
        sys.exit(1 if bad else 0)
