"""Hold-test speed: the per-grasp world of before (a new PyBullet client, the object's hulls
loaded again, the directions restoring one saved state, each to its end unless it left the
bounds) against the evaluation's reused world (graspd.sim.HoldWorld: one client and object
shape per hand and object, fresh bodies per direction, the 'settled' early stop), on the same
grasps in the same run, one core.

    python benchmarks/bench_hold.py [GRASPS.json ...] [--steps 300]

Without files it synthesises 2 grasps (--steps steps each, one thread) for each of the
Allegro right hand on the pybullet_data mug, the Panda gripper on a 4 x 10 cm cylinder and
Romeo's right hand (71 box elements) on a 5 cm cube. Prints per grasp the hold counts
(which must agree) and both times.

    python benchmarks/bench_hold.py --shift 1e-4 [GRASPS.json ...]

measures the judges' own verdict noise: per grasp the hold test (the evaluation's default hand)
and, when the mujoco extra is there, the MuJoCo judge, at the stored pose and with the hand's
base moved by the given distance [m] in two fixed random directions. A verdict that flips
under a 0.1 mm move is not a property of the grasp; comparisons of two hold tests grasp by
grasp are read against this floor.

    python benchmarks/bench_hold.py --hand [GRASPS.json ...]

compares instead, in the evaluation's world (reused, early stop), the hand as triangle meshes
(hold_hand "mesh", the default) with the hand as convex pieces (hold_hand "convex") and as
convex pieces at 50 solver iterations: per grasp the hold counts, the directions whose verdict
equals the mesh run's, and the times.
"""

import argparse
import dataclasses
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import trimesh

import graspd
from graspd import assets, metrics, sim
from graspd.grasps import load_grasps
from graspd.mesh import ExactMesh


from _machine import cpu_model  # noqa: E402


def synthesise(tmp, steps):
    robots = os.path.join(assets.example_robot_data_share(), "example-robot-data", "robots")
    trimesh.creation.cylinder(0.02, 0.1, sections=32).export(os.path.join(tmp, "cylinder.stl"))
    trimesh.creation.box((0.05, 0.05, 0.05)).export(os.path.join(tmp, "cube.stl"))
    cases = [("allegro_hand_description/urdf/allegro_right_hand.urdf", None, assets.pybullet_data_path("objects/mug.obj")),
             ("panda_description/urdf/panda.urdf", "panda_hand", os.path.join(tmp, "cylinder.stl")),
             ("romeo_description/urdf/romeo.urdf", "r_wrist", os.path.join(tmp, "cube.stl"))]
    files = []
    for k, (urdf, base, mesh) in enumerate(cases):
        out = os.path.join(tmp, f"grasps{k}.json")
        cmd = [sys.executable, "-m", "graspd", "synth", "--hand", os.path.join(robots, urdf), "--object", mesh,
               "--num", "2", "--steps", str(steps), "--threads", "1", "--resolution", "96", "--quiet", "--out", out]
        subprocess.run(cmd + (["--base-link", base] if base else []), check=True)
        files.append(out)
    return files


def bench(path):
    gf = load_grasps(path)
    hand = graspd.Hand.from_urdf(gf.hand["urdf"], base_link=gf.hand.get("base_link"), n_points=0)
    mesh = ExactMesh.from_file(gf.object["mesh"], gf.object["scale"])
    ctx = metrics._make_context(hand, mesh, os.path.basename(gf.object["mesh"]), dict(metrics.DEFAULTS))
    sim.vhacd_decomposition(mesh.vertices, mesh.faces)  # on disk before either is timed
    world = sim.HoldWorld(mesh.vertices, mesh.faces)
    rows = []
    try:
        for g in gf.grasps:
            T, hv, hf = metrics._posed(ctx, g.base_pose(), hand.q_from_dict(g.joint_positions))
            parts = metrics._hold_parts(ctx, T)
            t = time.perf_counter()
            old = sim.simulate(hv, hf, mesh.vertices, mesh.faces, sd=False, hold=True, hand_parts=parts,
                               early_stop=False, fresh_runs=False)  # the code of before, step for step
            t_old = time.perf_counter() - t
            t = time.perf_counter()
            new = world.test(parts)
            t_new = time.perf_counter() - t
            rows.append((os.path.basename(gf.hand["urdf"]), ctx.obj_name, g.id, len(parts), old["hold_passed"],
                         new["hold_passed"], sum(r["steps"] for r in new["hold_by_direction"].values()), t_old, t_new))
    finally:
        world.close()
    return rows


HAND_RUNS = (("mesh", None), ("convex", None), ("convex", 50))  # (hold_hand, solver iterations)


def bench_hand(path):
    """Per grasp: the evaluation's hold test (reused world, early stop) with the hand as meshes
    (the default), as convex pieces, and as convex pieces with 50 solver iterations."""
    gf = load_grasps(path)
    hand = graspd.Hand.from_urdf(gf.hand["urdf"], base_link=gf.hand.get("base_link"), n_points=0)
    mesh = ExactMesh.from_file(gf.object["mesh"], gf.object["scale"])
    ctx = metrics._make_context(hand, mesh, os.path.basename(gf.object["mesh"]), dict(metrics.DEFAULTS))
    sim.vhacd_decomposition(mesh.vertices, mesh.faces)
    worlds = [sim.HoldWorld(mesh.vertices, mesh.faces, solver_iterations=it) for _, it in HAND_RUNS]
    rows = []
    try:
        for g in gf.grasps:
            T = metrics._posed(ctx, g.base_pose(), hand.q_from_dict(g.joint_positions))[0]
            t = time.perf_counter()
            metrics._hold_parts(ctx, T, "convex")  # CoACD (cached on disk) once, outside the timings
            t_pieces = time.perf_counter() - t
            rec, secs, nparts = [], [], []
            for (kind, _), world in zip(HAND_RUNS, worlds):
                parts = metrics._hold_parts(ctx, T, kind)
                t = time.perf_counter()
                rec.append(world.test(parts))
                secs.append(time.perf_counter() - t)
                nparts.append(len(parts))
            dirs = [{d: r["passed"] for d, r in x["hold_by_direction"].items()} for x in rec]
            rows.append(dict(hand=os.path.basename(gf.hand["urdf"]), obj=ctx.obj_name, id=g.id, bodies=nparts[:2],
                             hold=[x["hold_passed"] for x in rec], secs=secs, pieces_s=t_pieces,
                             equal=[sum(dirs[0][d] == x[d] for d in dirs[0]) for x in dirs[1:]]))
    finally:
        for w in worlds:
            w.close()
    return rows


def main_hand(files):
    rows = [r for f in files for r in bench_hand(f)]
    print(f"{cpu_model()}, {os.cpu_count()} cores, one used\n")
    print("| hand | object | grasp | bodies mesh / convex | hold mesh | hold convex | hold convex, 50 it "
          "| dirs equal convex | dirs equal convex 50 | mesh [s] | convex [s] | convex 50 [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['hand']} | {r['obj']} | {r['id']} | {r['bodies'][0]} / {r['bodies'][1]} | "
              + " | ".join(str(h) for h in r["hold"]) + " | " + " | ".join(f"{e}/6" for e in r["equal"]) + " | "
              + " | ".join(f"{s:.2f}" for s in r["secs"]) + " |")
    for hand in sorted({r["hand"] for r in rows}) + [None]:
        sel = [r for r in rows if hand is None or r["hand"] == hand]
        n, t = len(sel), [sum(r["secs"][k] for r in sel) for k in range(3)]
        full = [sum((r["hold"][0] == 6) == (r["hold"][k] == 6) for r in sel) for k in (1, 2)]
        dirs = [sum(r["equal"][k] for r in sel) for k in (0, 1)]
        held = [sum(r["hold"][k] == 6 for r in sel) for k in range(3)]
        print(f"\n{hand or 'all'}: {n} grasps; s/grasp mesh {t[0] / n:.2f}, convex {t[1] / n:.2f} "
              f"({t[0] / t[1]:.1f}x), convex 50 it {t[2] / n:.2f} ({t[0] / t[2]:.1f}x); hold (6/6) "
              f"{held[0]} / {held[1]} / {held[2]}; verdicts equal convex {full[0]}/{n}, convex 50 {full[1]}/{n}; "
              f"directions equal convex {dirs[0]}/{6 * n}, convex 50 {dirs[1]}/{6 * n}; "
              f"CoACD/hulls (first use) {sum(r['pieces_s'] for r in sel):.1f} s")


SHIFT_SEEDS = (1, 2)  # the directions of --shift: unit normals drawn from these seeds


def shifted(grasps, distance, seed):
    d = np.random.default_rng(seed).normal(size=3)
    d *= distance / np.linalg.norm(d)
    return [dataclasses.replace(g, base_position=(np.asarray(g.base_position, dtype=float) + d).tolist())
            for g in grasps]


def main_shift(files, distance):
    from graspd.mj import require

    try:
        require()  # mujoco and coacd
        judges = ("hold", "mj_hold")
    except graspd.GraspdError:
        judges = ("hold",)
    rows = []
    for path in files:
        gf = load_grasps(path)
        hand = graspd.Hand.from_urdf(gf.hand["urdf"], base_link=gf.hand.get("base_link"), n_points=0)
        runs = [gf.grasps] + [shifted(gf.grasps, distance, s) for s in SHIFT_SEEDS]
        recs = [graspd.evaluate(gs, hand, gf.object["mesh"], scale=gf.object["scale"], metrics=judges, workers=1)
                for gs in runs]
        for k, g in enumerate(gf.grasps):
            rows.append(dict(obj=os.path.basename(gf.object["mesh"]), id=g.id,
                             **{j: [bool(r[k][j]) for r in recs] for j in judges},
                             dirs=[[d["passed"] for d in r[k]["hold_by_direction"].values()] for r in recs]))
    print(f"{cpu_model()}, {os.cpu_count()} cores, one used; the hand moved by {1000 * distance:g} mm\n")
    print("| object | grasp | " + " | ".join(f"{j}: as stored, moved {', '.join(map(str, SHIFT_SEEDS))}"
                                           for j in judges) + " |")
    print("|---|---|" + "---|" * len(judges))
    for r in rows:
        print(f"| {r['obj']} | {r['id']} | " + " | ".join(" ".join("1" if v else "0" for v in r[j]) for j in judges)
              + " |")
    n = len(rows)
    for j in judges:
        held = [sum(r[j][k] for r in rows) for k in range(1 + len(SHIFT_SEEDS))]
        same = [sum(r[j][k] == r[j][0] for r in rows) for k in range(1, 1 + len(SHIFT_SEEDS))]
        print(f"\n{j}: {n} grasps; holding {' / '.join(map(str, held))} (as stored / moved); "
              f"verdicts equal to the stored pose's: {', '.join(f'{x}/{n}' for x in same)}")
    same = [sum(a == b for r in rows for a, b in zip(r["dirs"][0], r["dirs"][k])) for k in range(1, 1 + len(SHIFT_SEEDS))]
    print(f"hold directions equal to the stored pose's: {', '.join(f'{x}/{6 * n}' for x in same)}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("files", nargs="*")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--shift", type=float, default=None, metavar="M",
                    help="the judges' verdicts with the hand moved by M metres (two directions) instead")
    ap.add_argument("--hand", action="store_true",
                    help="compare hold_hand 'mesh' with 'convex' (and convex at 50 solver iterations) instead")
    args = ap.parse_args()
    graspd.set_num_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        files = args.files or synthesise(tmp, args.steps)
        if args.shift is not None:
            return main_shift(files, args.shift)
        if args.hand:
            return main_hand(files)
        rows = [r for f in files for r in bench(f)]
    print(f"{cpu_model()}, {os.cpu_count()} cores, one used\n")
    print("| hand | object | grasp | bodies | hold (per-grasp world) | hold (reused, early stop) | steps run (of 1440) "
          "| per-grasp world [s] | reused [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for h, o, i, n, a, b, s, ta, tb in rows:
        print(f"| {h} | {o} | {i} | {n} | {a} | {b} | {s} | {ta:.2f} | {tb:.2f} |")
    ta, tb = sum(r[7] for r in rows), sum(r[8] for r in rows)
    print(f"\ntotal {ta:.1f} s -> {tb:.1f} s ({ta / tb:.2f}x); verdicts equal: {all(r[4] == r[5] for r in rows)}")


if __name__ == "__main__":
    main()
