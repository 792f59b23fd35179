"""Synthesis speed: a full synthesis of N Allegro grasps of the mug (3,000 contact points),
time per grasp and per step, and the grasps per second that pass the hold test.

    python benchmarks/bench_synth.py [--num 10] [--steps 7000] [--hold]

The peer, measured in the same run when torch and pytorch_kinematics are installed: the
batched PyTorch CPU stack of bench_contact.py (FK + SDF + normal force + autograd, no friction,
no self-collision, no optimiser), times 7,000 steps: the cost of the normal-force part alone of a
PyTorch implementation of the same synthesis. The paper reports about 5 minutes per grasp on a
laptop GPU (RTX 2070).
"""

import argparse
import os
import sys
import time
import warnings

import numpy as np

import graspd
from graspd import assets

sys.path.insert(0, os.path.dirname(__file__))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--num", type=int, default=10)
    ap.add_argument("--steps", type=int, default=7000)
    ap.add_argument("--hold", action="store_true", help="also run the hold test on every grasp")
    args = ap.parse_args()
    cores = os.cpu_count()
    hand = graspd.Hand.from_urdf(assets.allegro_right_hand_urdf(), n_points=3000)
    mesh = assets.pybullet_data_path("objects/mug.obj")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = graspd.Object.from_mesh(mesh)
    spec = assets.allegro_right_hand_spec()
    graspd.synthesize(hand, obj, num=1, steps=20, hand_spec=spec, progress=False)  # warm-up
    t = time.perf_counter()
    grasps = graspd.synthesize(hand, obj, num=args.num, steps=args.steps, hand_spec=spec, progress=False)
    wall = time.perf_counter() - t
    per_grasp = wall / args.num
    per_step_core = wall * graspd.get_num_threads() / (args.num * args.steps)
    peer = "n/a (pip install torch pytorch-kinematics)"
    try:
        import bench_contact

        rng = np.random.default_rng(0)
        tt = bench_contact.time_torch(hand, obj, 16, cores, 3, rng)  # s per configuration
        peer = f"{tt * args.steps:.2f} s per grasp ({tt * 1e6:.0f} us per step)"
    except ImportError:
        pass
    print(f"Allegro hand, {hand.num_points} contact points, mug, {args.num} grasps x {args.steps} steps, "
          f"{graspd.get_num_threads()} threads\n")
    print("| | graspd synthesis (all terms, optimiser) | PyTorch peer: normal force + autograd only |")
    print("|---|---|---|")
    print(f"| time per grasp (wall, batch of {args.num}) | {per_grasp:.2f} s | {peer} |")
    print(f"| core-time per grasp-step | {per_step_core * 1e6:.0f} us | |")
    print(f"| total | {wall:.1f} s | |")
    if args.hold:
        recs = graspd.evaluate(grasps, hand, mesh, metrics=("hold",), workers=0)
        n_hold = sum(bool(r["hold"]) for r in recs)
        print(f"| grasps passing the hold test | {n_hold}/{args.num} = {n_hold / wall:.3f} per second of synthesis | |")


if __name__ == "__main__":
    main()
