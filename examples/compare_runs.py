"""Compare two runs of examples/hands_table.py grasp by grasp (docs/results.md#reading-the-tables).

    python examples/compare_runs.py A B [--hands so100,sake]

A and B are hands_table output folders (``--out``; each holds HAND/OBJECT.json records), or
comma-separated lists of them (draws with other seeds: ``out/base,out/base_s2``). Grasps are
paired by hand, object and grasp id (the seed), so both runs must share hands, objects and
seeds. Per hand: the grasps paired, each run's hold count with its 95% Wilson interval, the
grasps only B holds (gained) and only A holds (lost), and the exact McNemar p-value of that
split (below 0.05: unlikely to be seed-to-seed chance).
"""

import argparse
import json
import sys
from pathlib import Path

from graspd import stats


def verdicts(folders, hands=None):
    """{hand: {(object, grasp id): held}} from hands_table records in the folders."""
    out = {}
    for folder in folders.split(","):
        root = Path(folder)
        if not root.is_dir():
            raise SystemExit(f"{folder}: no such folder")
        for f in sorted(root.glob("*/*.json")):
            if f.name.endswith(".grasps.json"):
                continue
            hand = f.parent.name
            if hands and hand not in hands:
                continue
            recs = json.loads(f.read_text())
            if not isinstance(recs, list):
                continue
            for r in recs:
                if isinstance(r, dict) and "hold" in r and "id" in r:
                    out.setdefault(hand, {})[(r.get("object", f.stem), r["id"])] = bool(r["hold"])
    return out


def table(a, b, hands=None):
    """Markdown rows comparing runs a and b (folder lists), one per hand both hold grasps of."""
    va, vb = verdicts(a, hands), verdicts(b, hands)
    rows = ["| hand | grasps paired | hold A [95% CI] | hold B [95% CI] | gained | lost | McNemar p |",
            "|---|---|---|---|---|---|---|"]
    for hand in sorted(set(va) & set(vb)):
        c = stats.paired(va[hand], vb[hand])
        if c.n == 0:
            continue
        ci = lambda k, iv: f"{k} ({100 * k / c.n:.0f}%) [{100 * iv[0]:.0f}-{100 * iv[1]:.0f}%]"
        rows.append(f"| {hand} | {c.n} | {ci(c.holds_a, c.interval_a)} | {ci(c.holds_b, c.interval_b)} | "
                    f"{c.gained} | {c.lost} | {c.p:.2f} |")
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--hands", default=None, help="comma-separated hand names (default: all in both)")
    args = ap.parse_args(argv)
    rows = table(args.a, args.b, set(args.hands.split(",")) if args.hands else None)
    if len(rows) == 2:
        print("no grasps in common (same hands, objects and seeds?)", file=sys.stderr)
        return 1
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
