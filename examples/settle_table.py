"""Grasps moved to rest in graspd's own contact model, judged again (docs/results.md, "Most hold
failures need no load": a grasp at rest).

    python examples/settle_table.py HAND=GRASPS:RECORDS ... --out DIR

For every grasp file `*.grasps.json` in GRASPS (as examples/hands_table.py writes them): the hand
is moved rigidly, its joints kept, down the penalty energy of its penetrations (the sum of the
squared depths of its contact points inside the object, graspd's Hand.contact on a grid of
resolution 128), which is where the object would come to rest with no load in a penalty model:
each step moves the hand by the inverse of the object's motion along its contact wrench (force,
and torque about the mean vertex over the characteristic length L), the best of step lengths
0.02-2 mm, until no step lowers the energy (at most 40 steps and 4 mm). The moved grasps go to
DIR/HAND/ and are judged by the hold test (defaults); the table compares them with RECORDS
(`<name>.json`, the hold records of the grasps as they were), grasp by grasp.
"""

import argparse
import glob
import json
import os
import sys
import warnings

import numpy as np

import graspd
from graspd.evaluate import _hand_kwargs
from graspd.grasps import load_grasps, save_grasps
from graspd.mesh import ExactMesh


def rotation(w):
    """Rotation matrix (3, 3) of a rotation vector w (3) [rad] (Rodrigues)."""
    th = float(np.linalg.norm(w))
    if th < 1e-15:
        return np.eye(3)
    k = w / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def moved(base, com, dx, dth):
    """The hand's base pose (7: position, quaternion xyzw) after the object moved by dx (3) [m] and
    turned by dth (3) [rad] about com: the hand moves by the inverse, in the object frame."""
    from scipy.spatial.transform import Rotation

    Rm = rotation(-dth)
    t = Rm @ (base[:3] - com) + com - dx
    R = Rm @ Rotation.from_quat(base[3:]).as_matrix()
    return np.concatenate([t, Rotation.from_matrix(R).as_quat()])


def settle(hand, grid, base, q, com, L, iters=40, max_move=0.004):
    """The rest pose (module docstring) of the hand at base (7) with joints q: (base (7), energy [m^2])."""
    steps = np.array([0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0]) * 1e-3

    def energy(bases):
        c = hand.contact(grid, np.array(bases), np.tile(q, (len(bases), 1)))
        return (np.minimum(c["phi"], 0.0) ** 2).sum(axis=1), c["wrench"]

    b0 = base.copy()
    E, W = energy([base])
    E, W = E[0], W[0]
    for _ in range(iters):
        F, tau = W[:3], W[3:] - np.cross(com, W[:3])
        g = np.concatenate([F, tau / L])  # the object's motion: translation, L x rotation
        n = float(np.linalg.norm(g))
        if n < 1e-12 or E == 0:
            break
        cands = [moved(base, com, s * g[:3] / n, s * g[3:] / n / L) for s in steps]
        Es, Ws = energy(cands)
        k = int(np.argmin(Es))
        if Es[k] >= E or np.linalg.norm(cands[k][:3] - b0[:3]) > max_move:
            break
        base, E, W = cands[k], Es[k], Ws[k]
    return base, E


def settle_file(path, out_dir):
    gf = load_grasps(path)
    hand = graspd.Hand.from_urdf(**dict(_hand_kwargs(gf.hand), n_points=3000))
    grid = graspd.Object.from_mesh(gf.object["mesh"], scale=gf.object["scale"], resolution=128)
    mesh = ExactMesh.from_file(gf.object["mesh"], gf.object["scale"])
    com = mesh.vertices.mean(axis=0)
    L = float(np.max(np.linalg.norm(mesh.vertices - com, axis=1)))
    out, moves = [], []
    for g in gf.grasps:
        q = hand.q_from_dict(g.joint_positions)
        b, _ = settle(hand, grid, g.base_pose(), q, com, L)
        moves.append(float(np.linalg.norm(b[:3] - g.base_pose()[:3])))
        out.append(graspd.Grasp(b[:3].tolist(), b[3:].tolist(), g.joint_positions, id=g.id))
    dst = os.path.join(out_dir, os.path.basename(path))
    save_grasps(dst, gf.hand, gf.object, out)
    return dst, moves


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("hands", nargs="+", metavar="HAND=GRASPS:RECORDS")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    print("| hand | grasps | hold, as synthesised | hold, at rest | fail -> hold | hold -> fail | hand moved, median [mm] |")
    print("|---|---|---|---|---|---|---|")
    for spec in args.hands:
        hand, folders = spec.split("=", 1)
        grasps, _, records = folders.partition(":")
        os.makedirs(os.path.join(args.out, hand), exist_ok=True)
        rows, moved = [], []
        for path in sorted(glob.glob(os.path.join(grasps, "*.grasps.json"))):
            name = os.path.basename(path)[: -len(".grasps.json")]
            dst, moves = settle_file(path, os.path.join(args.out, hand))
            moved += moves
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                new = graspd.evaluate_file(dst, metrics=("hold",))
            with open(dst[: -len(".grasps.json")] + ".json", "w") as f:
                json.dump(new, f, default=float)
            old = {r["id"]: bool(r["hold"]) for r in json.load(open(os.path.join(records or grasps, f"{name}.json")))}
            rows += [(old[r["id"]], bool(r["hold"])) for r in new]
        o, n = sum(a for a, _ in rows), sum(b for _, b in rows)
        print(f"| {hand} | {len(rows)} | {o} | {n} | {sum(b and not a for a, b in rows)} "
              f"| {sum(a and not b for a, b in rows)} | {1e3 * np.median(moved):.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
