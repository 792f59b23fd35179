"""Grasp synthesis on depth reconstructions against the true mesh (the paper's sec. 4.3), over
several objects, each seen on a table and floating: render 15 noisy depth images (3 elevations
x 5 turntable angles, the Kinect-like noise model of docs/depth.md), fuse them, synthesise
Allegro grasps on the fused object and on the true mesh, and evaluate both against the TRUE mesh.

    python examples/depth_grasps.py [--objects mug,box,cylinder,r500] [--scenes table,floating]
        [--num 10] [--steps 7000] [--mj] [--raw out/depth_grasps] [--results docs/results.md]

Objects: the pybullet_data mug, the box (6 x 6 x 12 cm) and cylinder (r 3.5 cm, h 12 cm) of
examples/results_table.py, and rNNN: pybullet_data random_urdfs/NNN at its URDF scale (use 500-999;
000-499 are kept for checking). Scenes: "table" (the object on a 60 x 60 cm table in view, the
table plane given to the fusion) and "floating" (nothing else in view, no plane). Each (object,
model) writes its records to RAW/<object>_<model>.json and is skipped when that file exists, so
an interrupted run resumes; --from-raw only tabulates. --results puts the table into a markdown
file between the markers <!-- depth --> and <!-- /depth -->.
"""

import argparse
import json
import os
import re
import time
import warnings

import numpy as np
import trimesh

import graspd
from graspd import assets
from graspd import depth as D
from graspd.metrics import METRICS

W, H, DIST = 640, 480, 0.45


def true_mesh(name):
    """(trimesh in the object's own frame [m], description) of an object name."""
    if name == "mug":
        return trimesh.load(assets.pybullet_data_path("objects/mug.obj"), force="mesh"), "pybullet_data mug"
    if name == "box":
        return trimesh.creation.box((0.06, 0.06, 0.12)), "6 x 6 x 12 cm box"
    if name == "cylinder":
        return trimesh.creation.cylinder(0.035, 0.12, sections=64), "cylinder r 3.5 cm, h 12 cm"
    m = re.fullmatch(r"r(\d{3})", name)
    if not m:
        raise SystemExit(f"unknown object {name!r}: mug, box, cylinder or rNNN (pybullet_data random_urdfs)")
    urdf = assets.pybullet_data_path(f"random_urdfs/{m.group(1)}/{m.group(1)}.urdf")
    s = float(re.search(r'scale="([0-9.eE+-]+)', open(urdf).read()).group(1))
    mesh = trimesh.load(urdf[:-5] + ".obj", force="mesh")
    mesh.apply_scale(s)
    return mesh, f"random_urdfs/{m.group(1)} (URDF scale {s:g})"


def scene_views(true, scene, seed=0):
    """15 noisy depth images of the object, on a table or floating, and its segmentation masks
    (the object's own pixels, as a perfect segmentation gives them); (images, masks, K, poses,
    bounds, plane)."""
    lo, hi = true.bounds
    if scene == "table":
        table = trimesh.creation.box((0.6, 0.6, 0.02))
        table.apply_translation((0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2] - 0.01))
        seen = graspd.ExactMesh(np.concatenate([true.vertices, table.vertices]),
                                np.concatenate([true.faces, table.faces + len(true.vertices)]))
        plane = (0.0, 0.0, 1.0, -lo[2])
    else:
        seen, plane = graspd.ExactMesh(true.vertices, true.faces), None
    K = D.intrinsics(W, H, 45)
    poses = D.turntable_poses(0.5 * (lo + hi), DIST)
    imgs, masks = [], []
    for i, T in enumerate(poses):
        d, n = D.render_depth(seen, K, T, W, H, normals=True)
        imgs.append(D.add_sensor_noise(d, n, K, seed=seed + i))
        masks.append(D.render_depth(true, K, T, W, H) > 0)
    return np.stack(imgs), np.stack(masks), K, poses, (lo - 0.01, hi + 0.01), plane


def geometry(fused, true):
    """Surface distance 90th percentile [mm] (20,000 samples each way) of a fused mesh."""
    a, b = graspd.ExactMesh(true.vertices, true.faces), graspd.ExactMesh(fused.vertices, fused.faces)
    d = np.abs(np.concatenate([a.signed_distance(fused.sample(20000, seed=1)),
                               b.signed_distance(true.sample(20000, seed=2))]))
    return float(np.percentile(d, 90) * 1e3)


def run(oname, args, hand, spec):
    """Synthesise and evaluate every model of one object whose records are not in args.raw yet."""
    true, _ = true_mesh(oname)
    scale = 1.0
    if oname == "mug":  # the files themselves: their decompositions for PyBullet and MuJoCo are cached by content
        path = assets.pybullet_data_path("objects/mug.obj")
    elif re.fullmatch(r"r\d{3}", oname):
        urdf = assets.pybullet_data_path(f"random_urdfs/{oname[1:]}/{oname[1:]}.urdf")
        path, scale = urdf[:-5] + ".obj", float(re.search(r'scale="([0-9.eE+-]+)', open(urdf).read()).group(1))
    else:
        path = os.path.join(args.raw, f"{oname}.stl")
        true.export(path)  # the evaluation's true mesh, as a file
    metrics = tuple(args.metrics.split(",")) + (("mj_hold",) if args.mj else ())
    for model in ["gt"] + args.scenes.split(","):
        out = os.path.join(args.raw, f"{oname}_{model}.json")
        if os.path.exists(out):
            continue
        t0 = time.perf_counter()
        info = {}
        if model == "gt":
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                obj = graspd.Object.from_mesh(path, scale=scale)
        else:
            imgs, masks, K, poses, bounds, plane = scene_views(true, model)
            how = dict(masks=masks) if args.fusion == "masks" else dict(missing=args.fusion)
            obj = graspd.Object.from_depth(imgs, K, poses, resolution=128, bounds=bounds, plane=plane, **how)
            obj.mesh.export(os.path.join(args.raw, f"{oname}_{model}_fused.stl"))
            info = dict(surface_90_mm=geometry(obj.mesh, true), volume_ratio=float(obj.mesh.volume / true.volume)
                        if true.is_watertight else None, fuse_s=time.perf_counter() - t0)
        t1 = time.perf_counter()
        gs = graspd.synthesize(hand, obj, num=args.num, steps=args.steps, seed=0, hand_spec=spec, progress=False)
        ts = time.perf_counter() - t1
        # The grasps too, in the true mesh's frame (graspd_cli eval FILE adds metrics without synthesising again).
        graspd.save_grasps(os.path.join(args.raw, f"{oname}_{model}.grasps.json"),
                           {"urdf": assets.allegro_right_hand_urdf(), "base_link": None, "geometry": "collision"},
                           {"mesh": os.path.abspath(path), "scale": scale, "name": oname}, gs)
        recs = graspd.evaluate(gs, hand, path, scale=scale, workers=0, object_name=oname, metrics=metrics)  # TRUE mesh
        for r in recs:
            r.update(info, model=model, synth_s_per_grasp=ts / len(gs))
        with open(out, "w") as f:
            json.dump(recs, f, indent=1, default=str)
        s = stats(recs)
        print(f"{oname:9s} {model:9s} SD {s['sd']:.3f} cm, hold {s['hold']}, MuJoCo hold {s['mj']} "
              f"({time.perf_counter() - t0:.0f} s) {info}", flush=True)


def stats(recs):
    rs = sorted(recs, key=lambda r: r["sd_cm"])
    mj = [bool(r["mj_hold"]) for r in recs if "mj_hold" in r]
    return dict(sd=float(np.mean([r["sd_cm"] for r in recs])), sd2=float(np.mean([r["sd_cm"] for r in rs[:2]])),
                iv=float(np.mean([r["iv_cm3"] for r in recs])), ca=float(np.mean([r["ca_cm2"] for r in recs])),
                hold=float(np.mean([bool(r["hold"]) for r in recs])) if all("hold" in r for r in recs) else None,
                mj=float(np.mean(mj)) if len(mj) == len(recs) else None, n=len(recs),
                surf=recs[0].get("surface_90_mm"))


def table(args):
    """The markdown table of every (object, model) record file in args.raw, and the summary."""
    names = {"gt": "true mesh", "table": "depth, on a table", "floating": "depth, floating"}
    models = ["gt"] + args.scenes.split(",")
    got = {}
    for o in args.objects.split(","):
        for m in models:
            p = os.path.join(args.raw, f"{o}_{m}.json")
            if os.path.exists(p):
                with open(p) as f:
                    got[(o, m)] = stats(json.load(f))
    fmt = lambda v, k=3: "" if v is None else f"{v:.{k}f}"  # noqa: E731
    lines = ["| object | object model | grasps | SD [cm] | SD / true mesh's | top-2 SD [cm] | IV [cm^3] | CA [cm^2] | "
             "hold | MuJoCo hold | surface 90% [mm] |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (o, m), s in got.items():
        gt = got.get((o, "gt"))
        ratio = f"{s['sd'] / gt['sd']:.2f}x" if gt and m != "gt" else ""
        lines.append(f"| {o} | {names[m]} | {s['n']} | {s['sd']:.3f} | {ratio} | {s['sd2']:.3f} | {s['iv']:.3f} | "
                     f"{s['ca']:.2f} | {fmt(s['hold'], 2)} | {fmt(s['mj'], 2)} | {fmt(s['surf'], 2)} |")
    lines += ["", "Mean over the objects that have every model:", "",
              "| object model | objects | SD [cm] | SD / true mesh's | top-2 SD [cm] | IV [cm^3] | hold | MuJoCo hold |",
              "|---|---|---|---|---|---|---|---|"]
    full = [o for o in args.objects.split(",") if all((o, m) in got for m in models)]
    for m in models if full else []:
        rows = [got[(o, m)] for o in full]
        mean = {k: float(np.mean([r[k] for r in rows])) if all(r[k] is not None for r in rows) else None
                for k in ("sd", "sd2", "iv", "hold", "mj")}
        gt_sd = float(np.mean([got[(o, "gt")]["sd"] for o in full]))
        ratio = "" if m == "gt" else f"{mean['sd'] / gt_sd:.2f}x"
        lines.append(f"| {names[m]} | {len(full)} | {mean['sd']:.3f} | {ratio} | {mean['sd2']:.3f} | {mean['iv']:.3f} | "
                     f"{fmt(mean['hold'], 2)} | {fmt(mean['mj'], 2)} |")
    return "\n".join(lines), full


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", default="mug,box,cylinder,r500")
    ap.add_argument("--scenes", default="table,floating")
    ap.add_argument("--num", type=int, default=10)
    ap.add_argument("--steps", type=int, default=7000)
    ap.add_argument("--fusion", choices=("masks", "free", "unknown"), default="masks",
                    help="fuse with the segmentation masks (default), or without them with missing='free' or 'unknown'")
    ap.add_argument("--metrics", default=",".join(METRICS),
                    help="evaluation metrics (default: all of graspd.metrics.METRICS; the table needs ca, iv, sd)")
    ap.add_argument("--mj", action="store_true", help="also the MuJoCo judge (metric mj_hold; the [mujoco] extra)")
    ap.add_argument("--raw", default="out/depth_grasps")
    ap.add_argument("--from-raw", action="store_true", help="only tabulate the records in --raw")
    ap.add_argument("--results", default=None, metavar="MD",
                    help="also put the table into this markdown file (e.g. docs/results.md), between the "
                         "markers <!-- depth --> and <!-- /depth -->, replacing what was there")
    args = ap.parse_args()
    os.makedirs(args.raw, exist_ok=True)
    if not args.from_raw:
        hand = graspd.Hand.from_urdf(assets.allegro_right_hand_urdf(), n_points=3000)
        spec = assets.allegro_right_hand_spec()
        for o in args.objects.split(","):
            run(o, args, hand, spec)
    text, full = table(args)
    print(text)
    if args.results:
        desc = ", ".join(f"{o} ({true_mesh(o)[1]})" for o in args.objects.split(","))
        cmd = (f"python examples/depth_grasps.py --objects {args.objects} --scenes {args.scenes} --num {args.num} "
               f"--steps {args.steps} --fusion {args.fusion} --metrics {args.metrics}{' --mj' if args.mj else ''} "
               f"--raw {args.raw} "
               f"--results {args.results}")
        section = ("<!-- depth -->\n## Grasps on a depth reconstruction (paper sec. 4.3)\n\n"
                   f"Generated by `{cmd}` ({time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores). Objects: {desc}. "
                   f"Each seen by 15 depth images of {W} x {H} (3 elevations 10/35/60 degrees x 5 turntable angles "
                   f"at {DIST} m, 45 degree field of view) with the sensor noise model (docs/depth.md) and "
                   + ("the object's segmentation masks (its own pixels)" if args.fusion == "masks" else
                      f"no masks (missing='{args.fusion}')")
                   + ", on a 60 x 60 cm table (the table plane given to the fusion) or floating (nothing else in "
                   "view, no plane); fused at resolution 128 over the true bounds grown by 1 cm, final grid 256. Allegro grasps "
                   "(3,000 contact points, hand-spec, seeds 0..N-1) synthesised on the fused object and on the "
                   "true mesh, all evaluated against the true mesh: SD the simulation displacement, hold the PyBullet "
                   "hold test, MuJoCo hold the MuJoCo judge (docs/evaluation.md); surface 90%: the 90th percentile "
                   "of the symmetric distance between the fused and the true surface. The paper's table: CA 42.6 vs "
                   "25.5 cm^2, IV 2.83 vs 7.82 cm^3, SD 0.41 vs 5.68 cm (MANO hand, YCB).\n\n" + text +
                   "\n<!-- /depth -->\n")
        old = open(args.results).read() if os.path.exists(args.results) else ""
        if "<!-- depth -->" in old:
            a, rest = old.split("<!-- depth -->", 1)
            old = a + section + rest.split("<!-- /depth -->\n", 1)[-1]
        else:
            old = old.rstrip("\n") + "\n\n" + section
        with open(args.results, "w") as f:
            f.write(old)
        print(f"wrote {args.results}")


if __name__ == "__main__":
    main()
