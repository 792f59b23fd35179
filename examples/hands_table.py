"""The generalisation table of docs/results.md (issue 13): graspd's defaults, no hand-spec, on
every development hand and object set, judged by every PyBullet metric; with why the grasps
that fail, fail.

    python examples/hands_table.py [--hands all] [--objects all] [--num 4] [--steps 7000]
                                   [--out out/hands] [--results docs/results.md]

Hands (``--hands``, comma separated): allegro_r_spec (the Allegro right hand with its shipped
hand-spec), allegro_r, allegro_l, romeo, panda, pr2, baxter, so100, three_finger (tests_py/data,
made of primitives), and the primitive hands three_jaw, barrett_like, linkage, palm_on_child;
checks that are not development hands (nothing is tuned on them; not in ``all``): z1 (the
Unitree Z1 arm's one-jaw gripper), tiago_pro (TIAGo Pro's right gripper), talos (TALOS's right
three-jaw gripper), sake (the SAKE gripper of example-robot-data's Alex). Objects (``--objects``): rand20 (20 pybullet_data random_urdfs between 500
and 999 at their URDF scale, 6-12 cm across), mug, prims (box, cylinder, sphere).

Each (hand, object) writes out/hands/<hand>/<object>.json (records) and .grasps.json (grasp
file); a rerun skips pairs whose records exist (``--fresh`` redoes them). A failed grasp is
classified: "no contact" (SD test: the object falls > 5 cm at once), "penetration" (IV > 3 cm^3),
"turn" (a direction failed by rotating past 15 degrees first), "slip" (by moving 5 cm first).
"""

import argparse
import json
import os
import re
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import trimesh

import graspd
from graspd import assets

ROOT = Path(__file__).resolve().parents[1]


def _erd(*parts):
    share = assets.example_robot_data_share()
    if share is None:
        raise SystemExit("example-robot-data is not installed")
    return str(share.joinpath("example-robot-data", "robots", *parts))


def hands():
    """name -> (urdf, base_link, hand_spec)."""
    return {
        "allegro_r_spec": (assets.allegro_right_hand_urdf(), None, assets.allegro_right_hand_spec()),
        "allegro_r": (assets.allegro_right_hand_urdf(), None, None),
        "allegro_l": (_erd("allegro_hand_description", "urdf", "allegro_left_hand.urdf"), None, None),
        "romeo": (_erd("romeo_description", "urdf", "romeo.urdf"), "r_wrist", None),
        "panda": (_erd("panda_description", "urdf", "panda.urdf"), "panda_hand", None),
        "pr2": (_erd("pr2_description", "urdf", "pr2.urdf"), "r_gripper_palm_link", None),
        "baxter": (_erd("baxter_description", "urdf", "baxter.urdf"), "right_gripper_base_link", None),
        "so100": (_erd("so_arm_description", "urdf", "so100.urdf"), "gripper", None),
        "three_finger": (str(ROOT / "tests_py" / "data" / "three_finger_hand.urdf"), None, None),
        "three_jaw": (str(ROOT / "tests_py" / "data" / "three_jaw_gripper.urdf"), None, None),
        "barrett_like": (str(ROOT / "tests_py" / "data" / "barrett_like_hand.urdf"), None, None),
        "linkage": (str(ROOT / "tests_py" / "data" / "linkage_gripper.urdf"), None, None),
        "palm_on_child": (str(ROOT / "tests_py" / "data" / "palm_on_child_hand.urdf"), None, None),
    }


def check_hands():
    """Hands outside the development set (name -> (urdf, base_link, hand_spec)): results on them
    check the method; nothing is tuned on them."""
    return {
        "z1": (_erd("z1_description", "urdf", "z1.urdf"), "gripperStator", None),
        "tiago_pro": (_erd("tiago_pro_description", "robots", "tiago_pro.urdf"), "gripper_right_base_link", None),
        "talos": (_erd("talos_data", "robots", "talos_full_v2.urdf"), "gripper_right_base_link", None),
        "sake": (_erd("alex_description", "urdf", "alex_sake_hands.urdf"), "RightSakePalmLink", None),
    }


def random_urdf_objects(count=20, lo=500, hi=999):
    """`count` random_urdfs numbered lo..hi whose URDF-scaled mesh is 6-12 cm across, evenly
    spread over the qualifying numbers: name -> (obj path, scale)."""
    import pybullet_data

    d = Path(pybullet_data.getDataPath()) / "random_urdfs"
    ok = []
    for i in range(lo, hi + 1):
        u = d / f"{i:03d}" / f"{i:03d}.urdf"
        if not u.is_file():
            continue
        s = float(re.search(r'scale="([0-9.eE+-]+)', u.read_text()).group(1))
        m = trimesh.load(u.with_suffix(".obj"), force="mesh")
        if 0.06 <= float(m.extents.max()) * s <= 0.12:
            ok.append((f"r{i:03d}", (str(u.with_suffix(".obj")), s)))
    pick = np.linspace(0, len(ok) - 1, count).round().astype(int)
    return dict(ok[k] for k in pick)


def objects(sets, tmp):
    out = {}
    for s in sets:
        if s == "rand20":
            out.update(random_urdf_objects())
        elif s == "mug":
            out["mug"] = (assets.pybullet_data_path("objects/mug.obj"), 1.0)
        elif s == "prims":
            os.makedirs(tmp, exist_ok=True)
            for name, m in [("box", trimesh.creation.box((0.06, 0.06, 0.12))),
                            ("cylinder", trimesh.creation.cylinder(0.035, 0.12, sections=64)),
                            ("sphere", trimesh.creation.icosphere(4, 0.04))]:
                p = os.path.join(tmp, f"{name}.stl")
                if not os.path.exists(p):
                    m.export(p)
                out[name] = (p, 1.0)
        else:
            raise SystemExit(f"unknown object set {s!r}")
    return out


def object_set(name):
    return "rand20" if name.startswith("r") and name[1:].isdigit() else ("mug" if name == "mug" else "prims")


def failure(rec):
    """Why a grasp does not hold (None when it does)."""
    if rec.get("hold"):
        return None
    if rec.get("sd_cm", 0) >= 5.0:
        return "no contact"
    if rec.get("iv_cm3", 0) > 3.0:
        return "penetration"
    turned = sum(1 for r in rec["hold_by_direction"].values() if not r["passed"] and r["turned_deg"] >= 15)
    slipped = sum(1 for r in rec["hold_by_direction"].values() if not r["passed"] and r["turned_deg"] < 15)
    return "turn" if turned >= slipped else "slip"


def run_pair(hname, spec, oname, opath, scale, args, outdir):
    rec_path = outdir / hname / f"{oname}.json"
    if rec_path.exists() and not args.fresh:
        return json.loads(rec_path.read_text())
    urdf, base_link, hand_spec = spec
    hand = graspd.Hand.from_urdf(urdf, base_link=base_link, n_points=args.points)
    obj = graspd.Object.from_mesh(opath, scale=scale, resolution=args.resolution)
    t0 = time.time()
    opts = {k: v for k, v in (("candidates", args.candidates), ("approach_distance", args.approach_distance),
                              ("disturbances", args.disturbances), ("mass", args.mass),
                              ("object_points", args.object_points)) if v is not None}
    if args.contact_r is not None:
        opts["contact"] = graspd.ContactParams(r=args.contact_r)
    grasps = graspd.synthesize(hand, obj, num=args.num, steps=args.steps, seed=args.seed, hand_spec=hand_spec,
                               threads=args.threads, progress=False, **opts)
    synth_s = time.time() - t0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        recs = graspd.evaluate(grasps, hand, opath, scale=scale, metrics=("iv", "sd", "hold"),
                               workers=args.workers)
    for r, g in zip(recs, grasps):
        r["hand"], r["object"], r["set"] = hname, oname, object_set(oname)
        r["failure"] = failure(r)
        r["losses"] = g.extra["losses"]
        r["synth_s_per_grasp"] = synth_s / len(grasps)
        for k in ("params", "sd_params", "hold_params"):
            r.pop(k, None)
    rec_path.parent.mkdir(parents=True, exist_ok=True)
    graspd.save_grasps(str(outdir / hname / f"{oname}.grasps.json"),
                       dict(urdf=urdf, base_link=base_link, geometry="collision"), dict(mesh=os.path.abspath(opath), scale=scale), grasps)
    rec_path.write_text(json.dumps(recs, indent=1))
    return recs


def summary_rows(records):
    rows = []
    by = {}
    for r in records:
        by.setdefault((r["hand"], r["set"]), []).append(r)
    for (h, s), rs in by.items():
        per_obj = {}
        for r in rs:
            per_obj.setdefault(r["object"], []).append(r)
        top2 = [np.mean([x["sd_cm"] for x in sorted(v, key=lambda x: x["sd_cm"])[:2]]) for v in per_obj.values()]
        fails = {}
        for r in rs:
            if r["failure"]:
                fails[r["failure"]] = fails.get(r["failure"], 0) + 1
        rows.append(dict(hand=h, set=s, objects=len(per_obj), grasps=len(rs),
                         hold=float(np.mean([bool(r["hold"]) for r in rs])), top2_sd=float(np.mean(top2)),
                         iv=float(np.mean([r["iv_cm3"] for r in rs])),
                         synth=float(np.mean([r["synth_s_per_grasp"] for r in rs])),
                         task_met=sum(bool(r.get("task_met")) for r in rs),
                         fails=", ".join(f"{k} {v}" for k, v in sorted(fails.items()))))
    return rows


def table(rows):
    lines = ["| hand | objects | grasps | hold (all 6 directions) | top-2 SD [cm] | mean IV [cm^3] | synth [s/grasp] "
             "| task constraint met | why the others failed |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['hand']} | {r['set']} ({r['objects']}) | {r['grasps']} | {r['hold']:.2f} | "
                     f"{r['top2_sd']:.3f} | {r['iv']:.2f} | {r['synth']:.2f} | {r['task_met']} | {r['fails'] or '-'} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hands", default="all")
    ap.add_argument("--objects", default="rand20,mug,prims")
    ap.add_argument("--only", default=None, help="comma-separated object names (e.g. r500,mug)")
    ap.add_argument("--num", type=int, default=4)
    ap.add_argument("--steps", type=int, default=graspd.SynthOptions.steps)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--points", type=int, default=3000)
    ap.add_argument("--resolution", type=int, default=128)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="out/hands")
    ap.add_argument("--fresh", action="store_true")
    ap.add_argument("--candidates", type=int, default=None, help="synthesis candidates per grasp (default: graspd's)")
    ap.add_argument("--approach-distance", type=float, default=None, help="[m] (default: graspd's, from the hand)")
    ap.add_argument("--disturbances", default=None, help="a set of graspd.DISTURBANCES (default: graspd's)")
    ap.add_argument("--mass", type=float, default=None, help="[kg] object mass of the synthesis (default: graspd's)")
    ap.add_argument("--contact-r", type=float, default=None,
                    help="[m] level-set offset of the synthesis contacts (graspd.ContactParams.r; default 0)")
    ap.add_argument("--object-points", type=int, default=None,
                    help="object surface points kept out of the links (default: graspd's; 0: none)")
    ap.add_argument("--results", default=None, help="write the table into this Markdown file")
    ap.add_argument("--collect", action="store_true",
                    help="synthesise nothing: tabulate every record under --out (after runs with different options)")
    args = ap.parse_args()
    if args.collect:
        records = []
        for f in sorted(Path(args.out).glob("*/*.json")):
            if not f.name.endswith(".grasps.json"):
                records += json.loads(f.read_text())
        order = {h: i for i, h in enumerate(hands())}
        records.sort(key=lambda r: (order.get(r["hand"], 99), ["rand20", "mug", "prims"].index(r["set"])))
        print(table(summary_rows(records)))
        if args.results:
            write_results(args, records, "--collect")
        return 0
    H = hands()
    names = list(H) if args.hands == "all" else args.hands.split(",")
    H.update(check_hands())
    objs = objects(args.objects.split(","), os.path.join(args.out, "meshes"))
    if args.only:
        objs = {k: v for k, v in objs.items() if k in args.only.split(",")}
    outdir = Path(args.out)
    records = []
    for h in names:
        for o, (p, s) in objs.items():
            t0 = time.time()
            try:
                rs = run_pair(h, H[h], o, p, s, args, outdir)
            except graspd.GraspdError as e:
                print(f"{h:14s} {o:9s} ERROR {e}", flush=True)
                continue
            records += rs
            print(f"{h:14s} {o:9s} hold {sum(bool(r['hold']) for r in rs)}/{len(rs)} "
                  f"sd {np.mean([r['sd_cm'] for r in rs]):6.2f} iv {np.mean([r['iv_cm3'] for r in rs]):5.2f} "
                  f"fail {[r['failure'] for r in rs]} ({time.time() - t0:.0f} s)", flush=True)
    print(table(summary_rows(records)))
    if args.results:
        write_results(args, records, f"--num {args.num} --steps {args.steps}")
    return 0


def write_results(args, records, how):
    """Puts the table into args.results between <!-- hands --> markers."""
    cpu = "unknown CPU"
    if os.path.exists("/proc/cpuinfo"):
        cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")),
                   cpu)
    text = Path(args.results).read_text()
    block = (f"<!-- hands -->\n## Any hand, any object (issue 13)\n\nTabulated by `python examples/hands_table.py "
             f"{how} --out {args.out} --results {args.results}` ({time.strftime('%Y-%m-%d')}, "
             f"{cpu}). graspd's defaults and no hand-spec unless the hand's name says so; seeds from 0 per "
             f"object; object grids of resolution {args.resolution}; the PyBullet hold test of "
             f"docs/evaluation.md.\n\n{table(summary_rows(records))}\n<!-- /hands -->")
    if "<!-- hands -->" in text:
        text = re.sub(r"<!-- hands -->.*<!-- /hands -->", lambda _: block, text, flags=re.S)
    else:
        text = text.rstrip() + "\n\n" + block + "\n"
    Path(args.results).write_text(text)


if __name__ == "__main__":
    sys.exit(main())
