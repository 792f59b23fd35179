"""Judge stored grasps with every simulated test and compare the judges (docs/evaluation.md,
"Cross-judge agreement"), or measure how the MuJoCo judge's verdicts depend on the pre-grasp and
squeeze rule (docs/method.md#pre-grasp-and-squeeze).

    python examples/judge_table.py SETS... [--metrics sd,hold,mj_hold] [--out out/judges] [-j 2]
    python examples/judge_table.py SETS... --metrics mj_hold --approach compute \\
        --pregrasp-open 0,0.05,0.1,0.2 --squeeze 0,0.05,0.1,0.2,0.4      # the sensitivity grid

A set is NAME=FOLDER: every grasp file (*.grasps.json, or any *.json grasp file) in FOLDER, judged
as they are (each file names its hand and object). Records go to OUT/<setting>/<NAME>/<file>.json
and a rerun reuses them (--fresh redoes). With --collect only (no judging) the tables are printed
from what OUT holds.
"""

import argparse
import itertools
import json
import sys
import time
import warnings
from pathlib import Path

import graspd

KEEP = ("id", "object", "pybullet", "sd_cm", "hold", "hold_passed", "hold_by_direction", "mj_hold", "mj_hold_passed",
        "mj_hold_first_failed", "mj_hold_moved_cm", "mj_hold_turned_deg", "mj_penetration_mm", "mj_contacts",
        "mj_hold_rejected", "mj_approach", "mj_seconds", "seconds")


def grasp_files(folder):
    fs = sorted(Path(folder).glob("*.grasps.json")) or sorted(Path(folder).glob("*.json"))
    return [f for f in fs if json.loads(f.read_text()).get("format") == "graspd-grasps"]


def setting_tag(args, po, sq):
    """The output folder of a setting; a least travel of 0 (the rule before 2026-12-17) keeps the
    name folders of before have, so their records are read as what they are."""
    t = travel_param(args)
    return "file" if args.approach == "file" else f"open{po:g}_squeeze{sq:g}" + (f"_travel{t:g}" if t else "")


def travel_param(args):
    """The rule's squeeze_travel [m] of these runs: --squeeze-travel, else graspd's default."""
    return graspd.ApproachOptions().squeeze_travel if args.squeeze_travel is None else args.squeeze_travel


def judge(sets, args, po, sq):
    tag = setting_tag(args, po, sq)
    metrics = tuple(args.metrics.split(","))
    params = (dict(approach=args.approach, pregrasp_open=po, squeeze=sq, squeeze_travel=travel_param(args))
              if "mj_hold" in metrics else {})
    for name, folder in sets:
        for f in grasp_files(folder):
            out = Path(args.out) / tag / name / (f.name.replace(".grasps", ""))
            if out.exists() and not args.fresh:
                continue
            t0 = time.time()
            stored = f.with_name(f.name.replace(".grasps", "")) if name in args.stored_pybullet else None
            m = tuple(k for k in metrics if not (stored and k in ("sd", "hold")))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                recs = graspd.evaluate_file(str(f), metrics=m, workers=args.workers, **params)
            recs = [{k: r[k] for k in KEEP if k in r} for r in recs]
            if stored:  # the PyBullet verdicts of the records stored beside the grasp file
                old = {r["id"]: r for r in json.loads(stored.read_text())}
                for r in recs:
                    r.update({k: old[r["id"]][k] for k in ("sd_cm", "hold", "hold_passed") if k in old[r["id"]]},
                             pybullet="stored")
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(json.dumps(recs, indent=1))
            print(f"{tag} {name} {f.name}: {len(recs)} grasps, {time.time() - t0:.1f} s", flush=True)


def sensitivity(sets, args, grid):
    """mj_hold of every grasp under every (pre-grasp open, squeeze) of the grid: one evaluation
    context (hand, object grid, MuJoCo scene) per grasp file, the rule applied per setting."""
    from graspd.evaluate import _as_hand, _as_mesh, _hand_kwargs
    from graspd.metrics import DEFAULTS, _make_context
    from graspd.mj import mj_hold

    todo = [(po, sq) for po, sq in grid]
    for name, folder in sets:
        for f in grasp_files(folder):
            outs = {t: Path(args.out) / setting_tag(args, *t) / name / f.name.replace(".grasps", "") for t in todo}
            if all(o.exists() for o in outs.values()) and not args.fresh:
                continue
            t0 = time.time()
            gf = graspd.load_grasps(f)
            hand = _as_hand(graspd.Hand.from_urdf(**_hand_kwargs(gf.hand)))
            mesh, _ = _as_mesh(gf.object["mesh"], gf.object["scale"])
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ctx = _make_context(hand, mesh, gf.object["name"], dict(DEFAULTS, approach="compute"))
                for (po, sq), out in outs.items():
                    ctx.params.update(pregrasp_open=po, squeeze=sq, squeeze_travel=travel_param(args))
                    recs = []
                    for g in gf.grasps:
                        r = mj_hold(ctx, g, hand.q_from_dict(g.joint_positions), g.base_pose())
                        recs.append(dict({k: r[k] for k in KEEP if k in r}, id=g.id, object=gf.object["name"]))
                    out.parent.mkdir(parents=True, exist_ok=True)
                    out.write_text(json.dumps(recs, indent=1))
            print(f"{name} {f.name}: {len(gf.grasps)} grasps x {len(outs)} settings, {time.time() - t0:.1f} s",
                  flush=True)


def load(out, tag, name):
    recs = []
    for f in sorted((Path(out) / tag / name).glob("*.json")):
        recs += json.loads(f.read_text())
    return recs


def join_pybullet(recs, folder, tag, name):
    """Records with sd_cm / hold / hold_passed from a run of --metrics sd,hold in another OUT."""
    pb = {(r["object"], r["id"]): r for r in load(folder, tag, name)}
    for r in recs:
        o = pb.get((r["object"], r["id"]))
        if o is not None:
            r.update({k: o[k] for k in ("sd_cm", "hold", "hold_passed", "pybullet") if k in o})
    return recs


def mj_failure(r):
    """Why the MuJoCo judge failed a grasp: rejected (pre-grasp deeper than 1 cm), no contact (the
    hand touches nothing after the squeeze), turn (the worst direction turned past 15 degrees),
    slip (it moved 5 cm first)."""
    if r.get("mj_hold_rejected"):
        return "rejected"
    if r.get("mj_contacts", 0) == 0:
        return "no contact"
    return "turn" if (r.get("mj_hold_turned_deg") or 0) >= 15.0 else "slip"


def agreement_table(out, tag, names, pybullet_from=None):
    rows = ["| hand | grasps | PyBullet hold | MuJoCo hold | SD < 1 cm | both hold | both fail | PyBullet only | "
            "MuJoCo only | agree | why MuJoCo failed the PyBullet-only ones | MuJoCo s/grasp |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    tot = dict(n=0, pb=0, mj=0, sd=0, bb=0, ff=0, po=0, mo=0, rej=0)
    tot_why = {}
    for name in names:
        recs = load(out, tag, name)
        if pybullet_from:
            recs = join_pybullet(recs, pybullet_from, tag, name)
        recs = [r for r in recs if "hold" in r and "mj_hold" in r]
        if not recs:
            continue
        c = dict(n=len(recs), pb=sum(r["hold"] for r in recs), mj=sum(r["mj_hold"] for r in recs),
                 sd=sum(r.get("sd_cm", 99) < 1 for r in recs),
                 bb=sum(r["hold"] and r["mj_hold"] for r in recs), ff=sum(not r["hold"] and not r["mj_hold"] for r in recs),
                 po=sum(r["hold"] and not r["mj_hold"] for r in recs), mo=sum(not r["hold"] and r["mj_hold"] for r in recs),
                 rej=sum(bool(r.get("mj_hold_rejected")) for r in recs))
        s = sum(r.get("mj_seconds", 0) for r in recs) / len(recs)
        why = {}
        for r in recs:
            if r["hold"] and not r["mj_hold"]:
                why[mj_failure(r)] = why.get(mj_failure(r), 0) + 1
                tot_why[mj_failure(r)] = tot_why.get(mj_failure(r), 0) + 1
        why_s = ", ".join(f"{k} {v}" for k, v in sorted(why.items())) or "-"
        rows.append(f"| {name} | {c['n']} | {c['pb']} | {c['mj']} | {c['sd']} | {c['bb']} | {c['ff']} | {c['po']} | "
                    f"{c['mo']} | {(c['bb'] + c['ff']) / c['n']:.2f} | {why_s} | {s:.3f} |")
        for k in tot:
            tot[k] += c[k]
    if tot["n"]:
        rows.append(f"| all | {tot['n']} | {tot['pb']} | {tot['mj']} | {tot['sd']} | {tot['bb']} | {tot['ff']} | "
                    f"{tot['po']} | {tot['mo']} | {(tot['bb'] + tot['ff']) / tot['n']:.2f} | "
                    f"{', '.join(f'{k} {v}' for k, v in sorted(tot_why.items()))} | |")
    return "\n".join(rows)


def sensitivity_table(out, args, names, opens, squeezes):
    head = "| pre-grasp open \\ squeeze | " + " | ".join(f"{s:g}" for s in squeezes) + " |"
    rows = [f"MuJoCo hold (all six directions), grasps holding of {{n}} ({', '.join(names)})", "", head,
            "|---|" + "---|" * len(squeezes)]
    n = None
    for po in opens:
        cells = []
        for sq in squeezes:
            recs = [r for name in names for r in load(out, setting_tag(args, po, sq), name) if "mj_hold" in r]
            n = len(recs)
            per = {name: sum(r["mj_hold"] for r in load(out, setting_tag(args, po, sq), name)) for name in names}
            cells.append(f"{sum(per.values())} ({' / '.join(str(per[k]) for k in names)})")
        rows.append(f"| {po:g} | " + " | ".join(cells) + " |")
    rows[0] = rows[0].format(n=n)
    return "\n".join(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sets", nargs="+", help="NAME=FOLDER of grasp files")
    ap.add_argument("--metrics", default="sd,hold,mj_hold")
    ap.add_argument("--approach", choices=("file", "compute"), default="file")
    ap.add_argument("--pregrasp-open", default=None, help="comma-separated shares (with --approach compute)")
    ap.add_argument("--squeeze", default=None, help="comma-separated shares (with --approach compute)")
    ap.add_argument("--squeeze-travel", type=float, default=None, metavar="M",
                    help="the rule's least fingertip travel of the squeeze [m], where poses are computed "
                         "(default graspd's; 0: off, the rule before 2026-12-17)")
    ap.add_argument("--out", default="out/judges")
    ap.add_argument("-j", "--workers", type=int, default=1)
    ap.add_argument("--fresh", action="store_true")
    ap.add_argument("--pybullet-from", default=None, metavar="OUT2",
                    help="take SD and PyBullet hold from the records of a --metrics sd,hold run in OUT2")
    ap.add_argument("--stored-pybullet", default="", help="comma-separated sets whose SD and PyBullet hold are "
                    "taken from the records stored beside their grasp files (FILE.json for FILE.grasps.json: "
                    "examples/hands_table.py writes them) instead of judged again")
    ap.add_argument("--collect", action="store_true", help="only print the tables from OUT")
    args = ap.parse_args()
    sets = [tuple(s.split("=", 1)) for s in args.sets]
    args.stored_pybullet = set(filter(None, args.stored_pybullet.split(",")))
    if any(len(s) != 2 for s in sets):
        sys.exit("a set is NAME=FOLDER")
    d = graspd.ApproachOptions()
    opens = [float(x) for x in args.pregrasp_open.split(",")] if args.pregrasp_open else [d.open_min]
    squeezes = [float(x) for x in args.squeeze.split(",")] if args.squeeze else [d.squeeze]
    grid = list(itertools.product(opens, squeezes)) if args.approach == "compute" else [(d.open_min, d.squeeze)]
    if not args.collect:
        if len(grid) > 1:
            if args.metrics != "mj_hold":
                sys.exit("a grid of pre-grasp / squeeze settings is judged with --metrics mj_hold only")
            sensitivity(sets, args, grid)
        else:
            judge(sets, args, *grid[0])
    names = [n for n, _ in sets]
    if len(grid) > 1:
        print(sensitivity_table(args.out, args, names, opens, squeezes))
    else:
        print(agreement_table(args.out, setting_tag(args, *grid[0]), names, args.pybullet_from))


if __name__ == "__main__":
    main()
