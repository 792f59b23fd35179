"""Generates docs/results.md: Grasp'D and its ablations on the Allegro right hand, 10 grasps per
object on the pybullet_data mug, a 6x6x12 cm box, a cylinder (r 3.5 cm, h 12 cm) and a sphere
(r 4 cm), with every metric of the evaluation; the issue's targets are judged on the top-2 (SD)
and top-5 grasps of each object.

    python examples/results_table.py [--num 10] [--steps 7000] [--variants all] [--out docs/results.md]

Takes about 2 minutes per object and variant on 2 cores (synthesis ~1 min, evaluation ~1 min);
the MuJoCo judge (mj_hold, docs/evaluation.md#mujoco-judge) needs the [mujoco] extra.
Raw records go to out/results/<variant>.json, the grasps to out/results/grasps/<variant>_<object>.json
(grasp files: `python -m graspd eval FILE` judges them again).
"""

import argparse
import json
import os
import time
import warnings

import numpy as np
import trimesh

import graspd
from graspd import assets
from graspd.metrics import METRICS as DEFAULT_METRICS

VARIANTS = {
    "Grasp'D": {},  # graspd's defaults: r = 0 throughout
    "with coarse-to-fine": {"coarse_to_fine": True},  # the paper's schedule
    "w/o relaxation": {"relaxed": False},
    "w/o leaky gradient": {"leaky": False},
}


#: every default metric and the MuJoCo judge (docs/evaluation.md#mujoco-judge)
METRICS = DEFAULT_METRICS + ("mj_hold",)


def raw_name(variant):
    return variant.replace("/", "").replace(" ", "_").replace("'", "") + ".json"


def objects(tmp):
    os.makedirs(tmp, exist_ok=True)
    out = {"mug": assets.pybullet_data_path("objects/mug.obj")}
    for name, m in [("box", trimesh.creation.box((0.06, 0.06, 0.12))),
                    ("cylinder", trimesh.creation.cylinder(0.035, 0.12, sections=64)),
                    ("sphere", trimesh.creation.icosphere(4, 0.04))]:
        p = os.path.join(tmp, f"{name}.stl")
        m.export(p)
        out[name] = p
    return out


def judge(records):
    """The issue's target figures for one object's records."""
    rs = sorted(records, key=lambda r: r["sd_cm"])
    top2, top5 = rs[:2], rs[:5]
    return dict(sd_top2=float(np.mean([r["sd_cm"] for r in top2])),
                hold_top2=float(np.mean([bool(r["hold"]) for r in top2])),
                eps_top5=float(np.mean([r["epsilon"] > 0 for r in top5])),
                iv=float(np.mean([r["iv_cm3"] for r in records])),
                ca=float(np.mean([r["ca_cm2"] for r in records])),
                sd=float(np.mean([r["sd_cm"] for r in records])),
                hold=float(np.mean([bool(r["hold"]) for r in records])),
                mj_hold=float(np.mean([bool(r["mj_hold"]) for r in records])) if all("mj_hold" in r for r in records)
                else float("nan"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num", type=int, default=10)
    ap.add_argument("--steps", type=int, default=7000)
    ap.add_argument("--candidates", type=int, default=None, help="synthesis candidates per grasp (default: graspd's)")
    ap.add_argument("--object-points", type=int, default=None,
                    help="object surface points kept out of the links (default: graspd's; 0: none)")
    ap.add_argument("--seed", type=int, default=0, help="grasp k of an object starts from seed SEED + k")
    ap.add_argument("--variants", default="all", help="comma-separated names from " + ", ".join(VARIANTS))
    ap.add_argument("--objects", default="mug,box,cylinder,sphere")
    ap.add_argument("--out", default="docs/results.md")
    ap.add_argument("--raw", default="out/results")
    ap.add_argument("--from-raw", action="store_true",
                    help="rebuild the table from the records a previous run left in --raw (no synthesis)")
    args = ap.parse_args()
    names = list(VARIANTS) if args.variants == "all" else args.variants.split(",")
    table = {}
    t_all = time.perf_counter()
    if args.from_raw:
        for vname in names:
            with open(os.path.join(args.raw, raw_name(vname))) as f:
                recs_v = json.load(f)
            for oname in args.objects.split(","):
                recs = [r for r in recs_v if r["object"] == oname]
                table[(vname, oname)] = dict(judge(recs), synth_s=float(recs[0]["synth_s_per_grasp"]))
        names = []
    else:
        hand = graspd.Hand.from_urdf(assets.allegro_right_hand_urdf(), n_points=3000)
        spec = assets.allegro_right_hand_spec()
        meshes = {k: v for k, v in objects(args.raw).items() if k in args.objects.split(",")}
    for vname in names:
        recs_v = []
        for oname, mesh in meshes.items():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                obj = graspd.Object.from_mesh(mesh)
            t0 = time.perf_counter()
            extra = {k: v for k, v in (("candidates", args.candidates), ("object_points", args.object_points))
                     if v is not None}
            gs = graspd.synthesize(hand, obj, num=args.num, steps=args.steps, seed=args.seed, hand_spec=spec,
                                   progress=False, **VARIANTS[vname], **extra)
            ts = time.perf_counter() - t0
            os.makedirs(os.path.join(args.raw, "grasps"), exist_ok=True)
            graspd.save_grasps(os.path.join(args.raw, "grasps", raw_name(vname)[:-5] + f"_{oname}.json"),
                               {"urdf": assets.allegro_right_hand_urdf(), "base_link": None, "geometry": "collision"},
                               {"mesh": os.path.abspath(mesh), "scale": 1.0}, gs)
            recs = graspd.evaluate(gs, hand, mesh, workers=0, object_name=oname, metrics=METRICS)
            for r in recs:
                r["synth_s_per_grasp"] = ts / len(gs)
            recs_v += recs
            table[(vname, oname)] = dict(judge(recs), synth_s=ts / len(gs))
            print(f"{vname:20s} {oname:9s} " + " ".join(f"{k}={v:.3g}" for k, v in table[(vname, oname)].items()),
                  flush=True)
        os.makedirs(args.raw, exist_ok=True)
        with open(os.path.join(args.raw, raw_name(vname)), "w") as f:
            json.dump(recs_v, f, indent=1, default=str)
    lines = ["# Results", "",
             f"Generated by `python examples/results_table.py --num {args.num} --steps {args.steps}` "
             f"({time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores). "
             "Allegro right hand (example-robot-data), 3,000 contact points, hand-spec "
             "`python/graspd/hands/allegro_right_hand.xml`, seeds 0..N-1, every metric of docs/evaluation.md.",
             "", "Targets (issue): top-2 by SD mean SD <= 1.0 cm and hold >= 60%; epsilon > 0 for >= 80% of top-5; "
             "mean IV <= 5 cm^3.", "",
             "| variant | object | top-2 SD [cm] | top-2 hold | top-5 eps>0 | mean IV [cm^3] | mean CA [cm^2] | "
             "mean SD [cm] | hold (all) | MuJoCo hold (all) | synth [s/grasp] |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (vname, oname), t in table.items():
        lines.append(f"| {vname} | {oname} | {t['sd_top2']:.3f} | {t['hold_top2']:.2f} | {t['eps_top5']:.2f} | "
                     f"{t['iv']:.3f} | {t['ca']:.2f} | {t['sd']:.3f} | {t['hold']:.2f} | {t['mj_hold']:.2f} | "
                     f"{t['synth_s']:.2f} |")
    lines += ["", "Over the four objects (mean of the per-object figures):", "",
              "| variant | top-2 SD [cm] | top-2 hold | top-5 eps>0 | mean IV [cm^3] | mean CA [cm^2] | mean SD [cm] | "
              "hold (all) | MuJoCo hold (all) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for vname in dict.fromkeys(v for v, _ in table):
        rows = [t for (v, _), t in table.items() if v == vname]
        m = {k: float(np.mean([t[k] for t in rows])) for k in rows[0]}
        lines.append(f"| {vname} | {m['sd_top2']:.3f} | {m['hold_top2']:.2f} | {m['eps_top5']:.2f} | {m['iv']:.3f} | "
                     f"{m['ca']:.2f} | {m['sd']:.3f} | {m['hold']:.2f} | {m['mj_hold']:.2f} |")
    lines += ["", "top-2 / top-5: the grasps of each object with the lowest SD; hold: the share holding in all six "
              "hold-test directions (the hand as one body per URDF geometry element with separating-axis contacts, "
              "docs/evaluation.md); synth: wall seconds per grasp of a 10-grasp batch on 2 threads (clean timings: "
              "docs/benchmarks.md)."]
    text = "\n".join(lines) + "\n"
    if os.path.exists(args.out):  # keep the section examples/depth_grasps.py writes
        old = open(args.out).read()
        if "<!-- depth -->" in old:
            text += "\n<!-- depth -->" + old.split("<!-- depth -->", 1)[1]
    with open(args.out, "w") as f:
        f.write(text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
