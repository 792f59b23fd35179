"""The main job: synthesise Allegro grasps of the pybullet_data mug with Grasp'D, evaluate them
(CA, IV, epsilon, Vol, SD, hold test) and write the table and a picture of the best grasp.

    python examples/synthesize_mug.py [--num 10] [--steps 7000] [--out out/synth_mug]

Writes OUT/grasps.json (grasp file format), OUT/results.md / results.csv / records.json and
OUT/grasp_*.png (three views, rendered headless by graspd.render_grasp).
"""

import argparse
import os
import time
import warnings

import graspd
from graspd import assets


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num", type=int, default=10)
    ap.add_argument("--steps", type=int, default=7000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=0, help="evaluation processes (0: all cores)")
    ap.add_argument("--out", default="out/synth_mug")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    urdf, mesh = assets.allegro_right_hand_urdf(), assets.pybullet_data_path("objects/mug.obj")
    hand = graspd.Hand.from_urdf(urdf, n_points=3000)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the mug mesh has small holes (signs are voted)
        obj = graspd.Object.from_mesh(mesh)
    t0 = time.perf_counter()
    grasps = graspd.synthesize(hand, obj, num=args.num, steps=args.steps, seed=args.seed,
                               hand_spec=assets.allegro_right_hand_spec(), progress=True)
    secs = time.perf_counter() - t0
    print(f"synthesised {len(grasps)} grasps x {args.steps} steps in {secs:.1f} s "
          f"({secs / len(grasps):.2f} s per grasp, {graspd.get_num_threads()} threads)")
    path = os.path.join(args.out, "grasps.json")
    graspd.save_grasps(path, {"urdf": urdf, "base_link": None, "geometry": "collision"},
                       {"mesh": mesh, "scale": 1.0}, grasps)
    print(f"wrote {path}")
    from graspd._cli import eval_main

    return eval_main([path, "-o", args.out, "-j", str(args.workers), "--render", "1"])


if __name__ == "__main__":
    raise SystemExit(main())
