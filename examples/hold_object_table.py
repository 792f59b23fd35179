"""The PyBullet hold test with the object as its CoACD pieces against V-HACD's hulls, grasp by grasp
(docs/evaluation.md, "The object's shape in the hold test").

    python examples/hold_object_table.py HAND=GRASPS[:RECORDS] ... --out DIR

GRASPS: a folder of grasp files (`*.grasps.json` as examples/hands_table.py writes them, else
`*.json`), one grasp file or a glob pattern of them; RECORDS: the folder of their hold records with the default object shape (V-HACD),
`<name>.json` per grasp file (default: next to the grasps). Every grasp file is judged again
with `hold_object="coacd"` into DIR/HAND/<name>.json (files already there are read, not run
again), and the table compares the two grasp by grasp: holding in all six directions under
each, and how many verdicts changed either way.
"""

import argparse
import glob
import json
import os
import sys
import time

import graspd


def _name(path):
    base = os.path.basename(path)
    return base[: -len(".grasps.json")] if base.endswith(".grasps.json") else base[: -len(".json")]


def run(hand, grasps, records, out, quiet=False):
    if os.path.isfile(grasps) or any(c in grasps for c in "*?["):
        files = sorted(glob.glob(grasps))
    else:
        files = sorted(glob.glob(os.path.join(grasps, "*.grasps.json"))) or sorted(glob.glob(os.path.join(grasps, "*.json")))
    os.makedirs(os.path.join(out, hand), exist_ok=True)
    rows = []  # (held with V-HACD, held with CoACD)
    for path in files:
        name = _name(path)
        dst = os.path.join(out, hand, f"{name}.json")
        if not os.path.exists(dst):
            t = time.perf_counter()
            recs = graspd.evaluate_file(path, metrics=("hold",), hold_object="coacd")
            with open(dst, "w") as f:
                json.dump(recs, f, default=float)
            if not quiet:
                print(f"{hand} {name}: {[r['hold_passed'] for r in recs]} ({time.perf_counter() - t:.1f} s)",
                      file=sys.stderr, flush=True)
        new = json.load(open(dst))
        old = {r["id"]: r for r in json.load(open(os.path.join(records, f"{name}.json")))}
        rows += [(bool(old[r["id"]]["hold"]), bool(r["hold"])) for r in new if r["id"] in old]
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("hands", nargs="+", metavar="HAND=GRASPS[:RECORDS]")
    ap.add_argument("--out", required=True)
    ap.add_argument("-q", "--quiet", action="store_true")
    args = ap.parse_args(argv)
    print("| hand | grasps | hold, V-HACD hulls | hold, CoACD pieces | fail -> hold | hold -> fail |")
    print("|---|---|---|---|---|---|")
    total = [0, 0, 0, 0, 0]
    for spec in args.hands:
        hand, folders = spec.split("=", 1)
        grasps, _, records = folders.partition(":")
        records = records or (grasps if os.path.isdir(grasps) else os.path.dirname(grasps))  # (pattern: its folder)
        rows = run(hand, grasps, records, args.out, args.quiet)
        n, o, c = len(rows), sum(a for a, _ in rows), sum(b for _, b in rows)
        up, down = sum(b and not a for a, b in rows), sum(a and not b for a, b in rows)
        total = [x + y for x, y in zip(total, (n, o, c, up, down))]
        print(f"| {hand} | {n} | {o} ({100 * o / max(n, 1):.0f}%) | {c} ({100 * c / max(n, 1):.0f}%) | {up} | {down} |",
              flush=True)
    n, o, c, up, down = total
    print(f"| all | {n} | {o} ({100 * o / max(n, 1):.0f}%) | {c} ({100 * c / max(n, 1):.0f}%) | {up} | {down} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
