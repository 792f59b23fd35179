"""How many hold-test failures are decided with no load at all (docs/results.md, "Why the rest fail").

    python examples/noload_table.py HAND=GRASPS_FOLDER[:RECORDS_FOLDER] ...

For every grasp file `*.grasps.json` in GRASPS_FOLDER (as examples/hands_table.py writes them) and
its hold records (`<object>.json` in RECORDS_FOLDER, default the same folder), run the hold test's
world (graspd.sim.HoldWorld, the hand's bodies as evaluation builds them) once more for its 1 s
with **zero** acceleration, stopping when the object has left the test's bounds (2 cm, 15
degrees). Prints, per hand: failing grasps and how many of them leave with no load; holding
grasps and how many of them do; the median no-load turn of each group.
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
    rows = []  # (held in the hold test, left the bounds with no load, turned [deg], moved [m])
    steps = int(round(HOLD_PARAMS["duration"] / SD_PARAMS["time_step"]))
    t_max, r_max = HOLD_PARAMS["max_translation"], HOLD_PARAMS["max_rotation_deg"]
    for path in sorted(glob.glob(f"{grasps_dir}/*.grasps.json")):
        name = path.split("/")[-1][: -len(".grasps.json")]
        held = {r["id"]: bool(r["hold"]) for r in json.load(open(f"{records_dir}/{name}.json"))}
        gf = load_grasps(path)
        hand = graspd.Hand.from_urdf(**_hand_kwargs(gf.hand))
        mesh = ExactMesh.from_file(gf.object["mesh"], gf.object["scale"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ctx = M._make_context(hand, mesh, name, dict(M.DEFAULTS))
            world = HoldWorld(mesh.vertices, mesh.faces)
            for g in gf.grasps:
                T = hand.link_poses_batch(g.base_pose(), hand.q_from_dict(g.joint_positions))
                world.world.place(M._hold_parts(ctx, T, M.hold_hand_of(ctx)))
                moved, turned, _, why = world.world._run(np.zeros(3), steps,
                                                         stop_when=lambda m, t: m >= t_max or t >= r_max)
                rows.append((held[g.id], why == "left", turned, moved))
            world.close()
    return rows


def main(argv):
    if not argv:
        print(__doc__)
        return 2
    print("| hand | grasps | failing | failing that leave with no load | holding | holding that leave with no load "
          "| median no-load turn, failing [deg] | holding [deg] |")
    print("|---|---|---|---|---|---|---|---|")
    for spec in argv:
        hand, folders = spec.split("=", 1)
        grasps_dir, _, records_dir = folders.partition(":")
        rows = no_load_runs(grasps_dir, records_dir or grasps_dir)
        f = [r for r in rows if not r[0]]
        h = [r for r in rows if r[0]]
        med = lambda rs: f"{np.median([r[2] for r in rs]):.1f}" if rs else "-"
        print(f"| {hand} | {len(rows)} | {len(f)} | {sum(r[1] for r in f)} | {len(h)} | {sum(r[1] for r in h)} "
              f"| {med(f)} | {med(h)} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
