"""What the number of finalists buys (docs/method.md#candidates): every candidate of every grasp
run to the end on its own and judged, so that the grasp any setting of `candidates` (up to the
pool's), `candidate_fraction` and `finalists` would return can be read off exactly.

    python examples/finalists_table.py run HAND OUT [--objects rand20] [--seeds 0,1] [--steps 7000] [--first 0]
        [--set OPTION=VALUE ...]
    python examples/finalists_table.py table NAME=OUT[:MJ_RECORDS] ...

`run` synthesises, for each object of the set (examples/hands_table.py's sets, or `results`: the
mug, box, cylinder and sphere of examples/results_table.py with the Allegro hand's hand-spec when
HAND is allegro_r_spec) and each seed s, the candidates c = 0..3 alone (`candidates=1`, seed
`graspd.synth.candidate_seed(s, c)`; with --first F the candidates F..F+3, the second part of a
larger pool kept in another OUT), which is bit for bit the run candidate c makes inside a pool
(tests_py/test_candidates.py), and judges them with the PyBullet hold test (--set OPTION=VALUE:
another SynthOptions value for every run, e.g. lr_multiplier=0.04). OUT/<object>.json
holds one row per candidate: its task term after the screening steps (5% of the steps), its final
loss terms and its verdict; OUT/<object>.grasps.json the grasps (judge them with
examples/judge_table.py to add MuJoCo's verdicts: `python examples/judge_table.py NAME=OUT
--metrics mj_hold --out MJ`, then pass its records folder MJ/<setting>/NAME as MJ_RECORDS).

    python examples/finalists_table.py metrics OUT

`metrics` adds each candidate's SD (the largest of the six gravity directions), contact area and
Ferrari-Canny epsilon (docs/evaluation.md) to OUT/<object>.metrics.json.

    python examples/finalists_table.py screen OUT
    python examples/finalists_table.py pools NAME=OUT,OUT2 ...
    python examples/finalists_table.py fractions NAME=OUT[:MJ_RECORDS] ... [--finalists 1]

`fractions` prints, per set, how many grasps hold when the finalists are chosen by the task term
after another share of the steps (`candidate_fraction`; read off each candidate's history, whose
terms at step k are the ones synthesis would rank on with screen = k: the runs are the same),
with what each costs in steps, and how often the task term at that step ranks a holding
candidate of a grasp before a failing one of the same grasp; with MJ_RECORDS (as `table`'s) the
verdicts are the MuJoCo judge's.

`screen` adds each candidate's Ferrari-Canny epsilon and contact area at 5% of the steps (the
run's first history row: the hand after that step) to OUT/<object>.screen.json.

`pools` prints, per set, what pools of 4, 6 and 8 candidates return with one finalist at the
same cost in steps (OUT holds candidates 0-3, OUT2 candidates 4-7 of the same grasps, `run
--first 4`), and a second draw of the default (candidates 4-7 alone).

`table` prints, per set, how many grasps hold when each grasp is the one synthesis returns with 4
candidates and 1, 2, 3 or 4 finalists, with a single candidate, and with the best of the 4 (the
oracle: a grasp for which any candidate holds); where `metrics` ran, also the best of the four
by the largest epsilon and by the smallest SD (all four run to the end); where `screen` ran, the
grasp returned when the finalists are chosen by the largest epsilon at 5% instead of the smallest
task term (ties: the task term). Its finalist columns screen at 5% (FRACTION), the default of
before 2026-12-25; `fractions` gives the other shares.
"""

import argparse
import dataclasses
import glob
import json
import math
import os
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import graspd  # noqa: E402
from graspd.synth import candidate_seed  # noqa: E402

CANDIDATES = 4
FRACTION = 0.05


def synth_options(pairs):
    """{field: value} of `--set OPTION=VALUE` pairs, each a SynthOptions field with a number (not
    steps, candidates or history_every, which `run` sets itself: --steps)."""
    fields = {f.name for f in dataclasses.fields(graspd.SynthOptions)} - {"steps", "candidates", "history_every"}
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or key not in fields:
            sys.exit(f"--set {pair!r}: expected OPTION=VALUE with OPTION one of {', '.join(sorted(fields))}")
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            sys.exit(f"--set {pair!r}: the value must be a number")
    return out


def run(args):
    import hands_table as ht

    urdf, base, spec = ht.hands()[args.hand]
    spec = args.hand_spec or spec
    hand = graspd.Hand.from_urdf(urdf, base_link=base, n_points=3000)
    if args.objects == "results":
        import results_table as rt

        objs = {k: (v, None) for k, v in rt.objects(os.path.join(args.out, "meshes")).items()}
    else:
        objs = ht.objects(args.objects.split(","), os.path.join(args.out, "meshes"))
    seeds = [int(s) for s in args.seeds.split(",")]
    screen = int(round(FRACTION * args.steps))
    os.makedirs(args.out, exist_ok=True)
    for oname, (opath, scale) in objs.items():
        out = os.path.join(args.out, f"{oname}.json")
        if os.path.exists(out):
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            obj = (graspd.Object.from_mesh(opath) if scale is None
                   else graspd.Object.from_mesh(opath, scale=scale, resolution=128))
            t0 = time.time()
            cands = range(args.first, args.first + CANDIDATES)
            gs = graspd.synthesize(hand, obj, seeds=[candidate_seed(s, c) for s in seeds for c in cands],
                                   steps=args.steps, candidates=1, history_every=screen, hand_spec=spec,
                                   **synth_options(args.set),
                                   progress=False)
            ts = time.time() - t0
            recs = graspd.evaluate(gs, hand, opath, scale=scale or 1.0, metrics=("iv", "hold"), workers=2)
        rows = []
        for k, (g, r) in enumerate(zip(gs, recs)):
            h = g.extra["history"]
            rows.append(dict(object=oname, seed=seeds[k // CANDIDATES], cand=args.first + k % CANDIDATES,
                             task_screen=h["values"][0][h["terms"].index("task")], losses=g.extra["losses"],
                             hold=bool(r["hold"]), hold_passed=r["hold_passed"], iv=r["iv_cm3"]))
        graspd.save_grasps(os.path.join(args.out, f"{oname}.grasps.json"),
                           dict(urdf=urdf, base_link=base, geometry="collision"),
                           dict(mesh=os.path.abspath(opath), scale=scale or 1.0), gs)
        Path(out).write_text(json.dumps(rows, indent=1))
        print(f"{oname}: {len(gs)} candidates, {ts:.1f} s, hold {sum(r['hold'] for r in rows)}/{len(rows)}",
              flush=True)


def _evaluate_files(folder, suffix, metrics, keys, poses=lambda hand, grasps: grasps, prefix=""):
    """For each grasp file of folder without its OUT/<object><suffix>: evaluate the grasps poses()
    makes of its grasps with metrics, and write each record's keys (named prefix + key) there."""
    for gp in sorted(glob.glob(os.path.join(folder, "*.grasps.json"))):
        out = gp[: -len(".grasps.json")] + suffix
        if os.path.exists(out):
            continue
        gf = graspd.load_grasps(gp)
        hand = graspd.Hand.from_urdf(gf.hand["urdf"], base_link=gf.hand.get("base_link"))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            recs = graspd.evaluate(poses(hand, gf.grasps), hand, gf.object["mesh"], scale=gf.object["scale"],
                                   metrics=metrics, workers=2)
        Path(out).write_text(json.dumps([{prefix + k: r.get(k) for k in keys} for r in recs]))
        print(out, flush=True)


def metrics(args):
    _evaluate_files(args.out, ".metrics.json", ("sd", "ca", "epsilon"), ("sd_max_cm", "ca_cm2", "epsilon"))


def screen(args):
    def at_five_percent(hand, grasps):  # the hand after the run's first history row's step
        return [graspd.Grasp.from_config(hand, g.extra["history"]["base_pose"][0],
                                         g.extra["history"]["joint_positions"][0], id=g.id) for g in grasps]

    _evaluate_files(args.out, ".screen.json", ("ca", "epsilon"), ("ca_cm2", "epsilon"), at_five_percent, "screen_")


def pick_screen(cands, finalists, candidates=CANDIDATES):
    """As pick, the finalists chosen by the largest epsilon at 5% of the steps (`screen`; ties:
    the smaller screened task term, then the lower index)."""
    pool = sorted(cands[:candidates], key=lambda r: (-(r["screen_epsilon"] or 0.0), _score(r["task_screen"]), r["cand"]))
    return min(pool[:finalists], key=lambda r: r["losses"]["task"])


def _score(v):
    """A screening score as synthesis ranks it: NaN ranks last (synthesize.cpp)."""
    return math.inf if math.isnan(v) else v


def with_history(folder, mj=None):
    """load(folder, mj), each row with the history of the term synthesis ranks on (score_hist: the
    task term, or the grasp metric for an unrelaxed run; NaN as infinity) and its steps
    (score_steps) from the grasp files."""
    by = load(folder, mj)
    for gp in sorted(glob.glob(os.path.join(folder, "*.grasps.json"))):
        obj = Path(gp).name[: -len(".grasps.json")]
        rows = json.loads(Path(gp[: -len(".grasps.json")] + ".json").read_text())
        grasps = graspd.load_grasps(gp).grasps
        if len(rows) != len(grasps):
            raise SystemExit(f"{gp}: {len(grasps)} grasps for {len(rows)} candidates")
        for row, g in zip(rows, grasps):
            if g.extra["seed"] != candidate_seed(row["seed"], row["cand"]):
                raise SystemExit(f"{gp}: grasp {g.id} is not candidate {row['cand']} of seed {row['seed']}")
            h = g.extra["history"]
            ti = h["terms"].index("task" if g.extra["synthesis"]["relaxed"] else "grasp")
            if (obj, row["seed"]) in by:  # load keeps whole pools, in candidate order
                r = next(x for x in by[(obj, row["seed"])] if x["cand"] == row["cand"])
                r["score_hist"] = [_score(v[ti]) for v in h["values"]]
                r["score_steps"] = [int(v[0]) for v in h["values"]]
                r["steps"] = g.extra["synthesis"]["steps"]
    return by


def _set_spec(spec):
    """(name, folder, MuJoCo records folder or None) of a NAME=OUT[:MJ_RECORDS] argument."""
    name, _, rest = spec.partition("=")
    folder, _, mj = rest.partition(":")
    return name, folder, mj or None


def _screen_row(first, share, where):
    """Index of the history row whose terms synthesis ranks on with candidate_fraction = share
    (after llround(share x steps) steps, as synthesize.cpp rounds)."""
    screen = int(round(share * first["steps"]))
    if screen not in first["score_steps"]:
        raise SystemExit(f"{where}: no history row at step {screen} (share {share:g})")
    return first["score_steps"].index(screen)


def _screened(cands, i, finalists):
    """The `finalists` candidates with the lowest score at history row i (ties: the lower index)."""
    return sorted(cands, key=lambda r: (r["score_hist"][i], r["cand"]))[:finalists]


def fractions(args):
    shares = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0)
    F = args.finalists
    print("| set | grasps | " + " | ".join(f"{f:g} ({CANDIDATES * f + F * (1 - f):.2f}x)" for f in shares) + " |")
    print("|---|---|" + "---|" * len(shares))
    for spec in args.sets:
        name, folder, mj = _set_spec(spec)
        by = with_history(folder, mj)
        first = next(iter(by.values()))[0]
        cells, ranks = [], []
        for f in shares:
            i = _screen_row(first, f, folder)
            n = good = pairs = 0
            for c in by.values():
                n += min(_screened(c, i, F), key=lambda r: r["losses"]["task"])["hold"]
                for a in c:  # a holding candidate against a failing one of the same grasp
                    for b in c:
                        if a["hold"] and not b["hold"]:
                            pairs += 1
                            good += (a["score_hist"][i] < b["score_hist"][i]) + 0.5 * (a["score_hist"][i] == b["score_hist"][i])
            cells.append(str(n))
            ranks.append(f"{good / pairs:.2f}" if pairs else "-")
        print(f"| {name} | {len(by)} | " + " | ".join(cells) + " |")
        print(f"| {name}: P(holding < failing) | | " + " | ".join(ranks) + " |")


POOLS = ((4, 0.25, 0), (4, 0.25, 4), (6, 0.15, 0), (8, 0.1, 0), (8, 0.15, 0), (8, 0.25, 0), (8, 1.0, 0))


def pools(args):
    """Larger pools, one finalist: each set is NAME=OUT,OUT2 (candidates 0-3 and 4-7 of the
    same grasps: `run ... --first 4` into OUT2); a column (K, share, first) returns the lowest
    task term after the share's steps among candidates first..first+K-1 (ties: the lower index),
    so (4, 0.25, 4) is a second draw of the default."""
    print("| set | grasps | " + " | ".join(f"{k} from {o} at {f:g} ({k * f + 1 - f:.2f}x)" for k, f, o in POOLS)
          + " | oracle of 4 / of 8 |")
    print("|---|---|" + "---|" * (len(POOLS) + 1))
    for spec in args.sets:
        name, _, folders = spec.partition("=")
        by = {}
        for folder in folders.split(","):
            for key, rows in with_history(folder).items():
                by.setdefault(key, []).extend(rows)
        by = {k: sorted(v, key=lambda r: r["cand"]) for k, v in by.items()}
        if not by or any([r["cand"] for r in v] != list(range(2 * CANDIDATES)) for v in by.values()):
            raise SystemExit(f"{name}: every grasp needs candidates 0..{2 * CANDIDATES - 1} (run --first {CANDIDATES})")
        first = next(iter(by.values()))[0]
        cells = []
        for k, f, o in POOLS:
            i = _screen_row(first, f, name)
            cells.append(sum(_screened(c[o:o + k], i, 1)[0]["hold"] for c in by.values()))
        o4 = sum(any(r["hold"] for r in c[:CANDIDATES]) for c in by.values())
        o8 = sum(any(r["hold"] for r in c) for c in by.values())
        print(f"| {name} | {len(by)} | " + " | ".join(map(str, cells)) + f" | {o4} / {o8} |")


def pick(cands, finalists, candidates=CANDIDATES):
    """The candidate synthesis returns: the `finalists` lowest after screening (ties: the lower
    index) run to the end, the lowest final task term wins (ties: the better screened)."""
    pool = sorted(cands[:candidates], key=lambda r: (_score(r["task_screen"]), r["cand"]))[:finalists]
    return min(pool, key=lambda r: r["losses"]["task"])


def load(folder, mj=None):
    """{(object, seed): [row of candidate 0..3]}; with mj (judge_table records of the grasp
    files in folder), each row's verdict is MuJoCo's instead."""
    by = {}
    for f in sorted(glob.glob(os.path.join(folder, "*.json"))):
        if f.endswith((".grasps.json", ".metrics.json", ".screen.json")):
            continue
        rows = json.loads(Path(f).read_text())
        for suffix in (".metrics.json", ".screen.json"):
            mf = f[: -len(".json")] + suffix
            if os.path.exists(mf):
                for r, m in zip(rows, json.loads(Path(mf).read_text())):
                    r.update(m)
        if mj:
            recs = json.loads(Path(mj, Path(f).name).read_text())
            if len(recs) != len(rows):
                raise SystemExit(f"{mj}/{Path(f).name}: {len(recs)} records for {len(rows)} candidates")
            for r, m in zip(rows, recs):
                r["hold"] = bool(m["mj_hold"])
        for r in rows:
            by.setdefault((r["object"], r["seed"]), []).append(r)
    return {k: sorted(v, key=lambda r: r["cand"]) for k, v in by.items() if len(v) == CANDIDATES}


def table(sets):
    cols = [("1 candidate", lambda c: c[0])] + [
        (f"4, {f} finalist{'s' if f > 1 else ''}", lambda c, f=f: pick(c, f)) for f in range(1, CANDIDATES + 1)] + [
        ("any of the 4 (oracle)", lambda c: max(c, key=lambda r: r["hold"])),
        ("4 to the end, largest epsilon", lambda c: max(c, key=lambda r: r["epsilon"]) if "epsilon" in c[0] else None),
        ("4 to the end, smallest SD", lambda c: min(c, key=lambda r: r["sd_max_cm"]) if "epsilon" in c[0] else None)] + [
        (f"4, {f} by screening epsilon", lambda c, f=f: pick_screen(c, f) if "screen_epsilon" in c[0] else None)
        for f in (1, 2)]
    print("| set | judge | grasps | " + " | ".join(n for n, _ in cols) + " |")
    print("|---|---|---|" + "---|" * len(cols))
    for spec in sets:
        name, folder, mj = _set_spec(spec)
        for judge, m in (("PyBullet hold", None), ("MuJoCo hold", mj)):
            if judge.startswith("MuJoCo") and not m:
                continue
            by = load(folder, m)
            cells = [sum(f(c)["hold"] for c in by.values()) if f(next(iter(by.values()))) is not None else "-"
                     for _, f in cols]
            print(f"| {name} | {judge} | {len(by)} | " + " | ".join(str(x) for x in cells) + " |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("hand")
    r.add_argument("out")
    r.add_argument("--objects", default="rand20")
    r.add_argument("--seeds", default="0,1")
    r.add_argument("--steps", type=int, default=graspd.SynthOptions.steps)
    r.add_argument("--first", type=int, default=0, help="run candidates FIRST..FIRST+3 (a larger pool in parts)")
    r.add_argument("--hand-spec", default=None, help="a hand-spec XML file for every candidate (default: the hand's, if any)")
    r.add_argument("--set", action="append", default=[], metavar="OPTION=VALUE",
                   help="a SynthOptions field for the runs, e.g. lr_multiplier=0.04 (repeatable)")
    m = sub.add_parser("metrics")
    m.add_argument("out")
    s = sub.add_parser("screen")
    s.add_argument("out")
    fr = sub.add_parser("fractions")
    fr.add_argument("sets", nargs="+")
    fr.add_argument("--finalists", type=int, default=1)
    po = sub.add_parser("pools")
    po.add_argument("sets", nargs="+")
    t = sub.add_parser("table")
    t.add_argument("sets", nargs="+")
    args = ap.parse_args()
    if args.cmd == "run":
        run(args)
    elif args.cmd == "metrics":
        metrics(args)
    elif args.cmd == "fractions":
        fractions(args)
    elif args.cmd == "screen":
        screen(args)
    elif args.cmd == "pools":
        pools(args)
    else:
        table(args.sets)


if __name__ == "__main__":
    main()
