"""How many hold-test failures are decided with no load at all (docs/results.md, "Why the rest fail").

    python examples/noload_table.py HAND=GRASPS_FOLDER[:RECORDS_FOLDER] ...

For every grasp file `*.grasps.json` in GRASPS_FOLDER (as examples/hands_table.py writes them) and
its hold records (`<object>.json` in RECORDS_FOLDER, default the same folder), run the hold test's
world (graspd.sim.HoldWorld, the hand's bodies as evaluation builds them) once more for its 1 s
with **zero** acceleration, stopping when the object has left the test's bounds (2 cm, 15
degrees). Prints, per hand: failing grasps and how many of them leave with no load; holding
grasps and how many of them do; the median no-load turn of each group; and the imbalance of the
hand's own penalty forces on the object at rest (graspd's contact model, Hand.contact: net force
plus net torque about the mean vertex over the characteristic length, over the sum of the force
magnitudes; 0 is a grasp in equilibrium) for the grasps that leave with no load and the others.
"""

import glob
import json
import sys
import warnings

import numpy as np

import graspd
from graspd import metrics as M
from graspd.evaluate import _hand_kwargs
from graspd.grasps import load_grasps
from graspd.mesh import ExactMesh
from graspd.sim import HOLD_PARAMS, SD_PARAMS, HoldWorld


def no_load_runs(grasps_dir, records_dir):
    rows = []  # (held in the hold test, left the bounds with no load, turned [deg], moved [m], imbalance)
    steps = int(round(HOLD_PARAMS["duration"] / SD_PARAMS["time_step"]))
    t_max, r_max = HOLD_PARAMS["max_translation"], HOLD_PARAMS["max_rotation_deg"]
    for path in sorted(glob.glob(f"{grasps_dir}/*.grasps.json")):
        name = path.split("/")[-1][: -len(".grasps.json")]
        held = {r["id"]: bool(r["hold"]) for r in json.load(open(f"{records_dir}/{name}.json"))}
        gf = load_grasps(path)
        hand = graspd.Hand.from_urdf(**dict(_hand_kwargs(gf.hand), n_points=3000))
        mesh = ExactMesh.from_file(gf.object["mesh"], gf.object["scale"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ctx = M._make_context(hand, mesh, name, dict(M.DEFAULTS))
            world = HoldWorld(mesh.vertices, mesh.faces)
            grid = graspd.Object.from_mesh(gf.object["mesh"], scale=gf.object["scale"], resolution=128)
            for g in gf.grasps:
                q = hand.q_from_dict(g.joint_positions)
                c = hand.contact(grid, g.base_pose(), q)
                F, torque = c["wrench"][:3], c["wrench"][3:] - np.cross(ctx.com, c["wrench"][:3])
                total = float(np.linalg.norm(c["forces"], axis=1).sum())
                imbalance = (np.linalg.norm(F) + np.linalg.norm(torque) / ctx.char_length) / max(total, 1e-12)
                T = hand.link_poses_batch(g.base_pose(), q)
                world.world.place(M._hold_parts(ctx, T, M.hold_hand_of(ctx)))
                moved, turned, _, why = world.world._run(np.zeros(3), steps,
                                                         stop_when=lambda m, t: m >= t_max or t >= r_max)
                rows.append((held[g.id], why == "left", turned, moved, imbalance))
            world.close()
    return rows


def main(argv):
    if not argv:
        print(__doc__)
        return 2
    print("| hand | grasps | failing | failing that leave with no load | holding | holding that leave with no load "
          "| median no-load turn, failing [deg] | holding [deg] | median imbalance, leave / stay | AUC |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for spec in argv:
        hand, folders = spec.split("=", 1)
        grasps_dir, _, records_dir = folders.partition(":")
        rows = no_load_runs(grasps_dir, records_dir or grasps_dir)
        f = [r for r in rows if not r[0]]
        h = [r for r in rows if r[0]]
        med = lambda rs, k=2, d=1: f"{np.median([r[k] for r in rs]):.{d}f}" if rs else "-"
        leave, stay = [r for r in rows if r[1]], [r for r in rows if not r[1]]
        # AUC: the chance that a grasp that leaves has the larger imbalance than one that stays
        auc = np.mean([a[4] > b[4] for a in leave for b in stay]) if leave and stay else float("nan")
        print(f"| {hand} | {len(rows)} | {len(f)} | {sum(r[1] for r in f)} | {len(h)} | {sum(r[1] for r in h)} "
              f"| {med(f)} | {med(h)} | {med(leave, 4, 2)} / {med(stay, 4, 2)} | {auc:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
