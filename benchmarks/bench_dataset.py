"""Dataset throughput (docs/dataset.md, issue 15): the same dataset run twice in one process, on
the local process pool (-j 2) and on a 2-worker Dask LocalCluster, each into a fresh folder with a
fresh grid cache: accepted grasps per minute of each, the overhead of Dask, and where the time of
the units goes (prepare / synthesize / evaluate, the wall seconds the workers record).

    python benchmarks/bench_dataset.py [--objects 20] [--scales 0.9,1.1] [--grasps 8] [--steps 2000]
                                       [--jobs 2] [--keep DIR]

Default size (the issue's): 20 objects of pybullet_data/random_urdfs 500-999 (the first that
exist) x 2 scales x 8 grasps, the Allegro right hand, 2,000 steps, 64-cell grids, judged by CA,
IV, epsilon and SD with examples/dataset_small.toml's rule. Shrink it with the options for a
quick check; a figure to compare belongs to a quiet machine. Both runs must give the same shards,
byte for byte (checked)."""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import graspd
import graspd.dataset as ds
from graspd import assets
from graspd.dataset_io import read_manifest
from graspd.dataset_summary import STEPS


from _machine import cpu_model  # noqa: E402


def objects(n):
    root = Path(assets.pybullet_data_path("random_urdfs"))
    found = [f"pybullet_data:random_urdfs/{k:03d}/{k:03d}.urdf" for k in range(500, 1000)
             if (root / f"{k:03d}" / f"{k:03d}.urdf").exists()]
    if len(found) < n:
        sys.exit(f"only {len(found)} objects in random_urdfs 500-999")
    return found[:n]


def write_spec(path, objs, scales, grasps, steps, resolution):
    paths = ", ".join(f'"{o}"' for o in objs)
    path.write_text(f"""seed = 0
grasps = {grasps}
[hand]
urdf = "asset:allegro_right_hand"
n_points = 3000
[objects]
paths = [{paths}]
scales = [{", ".join(repr(s) for s in scales)}]
[prepare]
resolution = {resolution}
[synthesis]
steps = {steps}
[evaluation]
metrics = ["ca", "iv", "epsilon", "sd"]
accept = "sd_cm < 1 and iv_cm3 < 3 and epsilon > 0"
""")
    return path


def run_one(name, spec, tmp, **kw):
    out, cache = tmp / f"out_{name}", tmp / f"cache_{name}"
    os.environ["GRASPD_CACHE"] = str(cache)  # a fresh grid cache: both runs build their grids
    t0 = time.perf_counter()
    s = ds.run(spec, out, quiet=True, **kw)
    wall = time.perf_counter() - t0
    m = read_manifest(out)
    steps = {k: sum(d["timings_s"].get(k, 0.0) for d in m["completed"].values()) for k in STEPS}
    cpu = sum(d.get("cpu_s") or 0.0 for d in m["completed"].values())
    shards = {p.name: p.read_bytes() for p in sorted((out / "shards").iterdir())}
    return dict(name=name, wall=wall, units=s["completed"], failed=s["failed"], grasps=s["grasps"],
                accepted=s["accepted"], steps=steps, cpu=cpu, shards=shards)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--objects", type=int, default=20)
    ap.add_argument("--scales", default="0.9,1.1", help="comma-separated unit scales (default 0.9,1.1)")
    ap.add_argument("--grasps", type=int, default=8)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--resolution", type=int, default=64)
    ap.add_argument("--jobs", type=int, default=2, help="workers of each executor (default 2)")
    ap.add_argument("--keep", default=None, metavar="DIR", help="write the datasets here (default: a temporary folder)")
    a = ap.parse_args()
    scales = [float(x) for x in a.scales.split(",")]
    tmp = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="bench_dataset_"))
    tmp.mkdir(parents=True, exist_ok=True)
    spec = write_spec(tmp / "spec.toml", objects(a.objects), scales, a.grasps, a.steps, a.resolution)
    load0 = os.getloadavg()
    print(f"{cpu_model()}, {os.cpu_count()} cores; graspd {graspd.__version__}; load average {load0[0]:.1f} "
          f"(1 min) at the start")
    print(f"{a.objects} objects x {len(scales)} scales x {a.grasps} grasps, Allegro, {a.steps} steps, "
          f"{a.resolution}-cell grids, {a.jobs} workers\n")
    runs = [run_one("pool", spec, tmp, workers=a.jobs),
            run_one("dask", spec, tmp, cluster=f"local:{a.jobs}")]
    load1 = os.getloadavg()
    same = runs[0]["shards"] == runs[1]["shards"]
    print("| executor | wall [s] | units (failed) | grasps | accepted | accepted/min | grasps/min |")
    print("|---|---|---|---|---|---|---|")
    for r in runs:
        label = f"local pool -j {a.jobs}" if r["name"] == "pool" else f"Dask LocalCluster, {a.jobs} workers"
        print(f"| {label} | {r['wall']:.1f} | {r['units']} ({r['failed']}) | {r['grasps']} | {r['accepted']} | "
              f"{60 * r['accepted'] / r['wall']:.2f} | {60 * r['grasps'] / r['wall']:.2f} |")
    over = 100.0 * (runs[1]["wall"] - runs[0]["wall"]) / runs[0]["wall"]
    print(f"\nDask overhead: {over:+.1f}% of the pool's wall time (target <= 5%); shards identical: {same}")
    print("\nwhere the time goes (wall seconds in the workers, summed over units; CPU seconds of the workers):\n")
    print("| step | " + " | ".join(f"{r['name']} [s] | share" for r in runs) + " |")
    print("|---|" + "---|---|" * len(runs))
    for k in STEPS:
        cells = [f"{r['steps'][k]:.1f} | {100 * r['steps'][k] / max(sum(r['steps'].values()), 1e-9):.0f}%" for r in runs]
        print(f"| {k} | " + " | ".join(cells) + " |")
    print("| all steps | " + " | ".join(f"{sum(r['steps'].values()):.1f} | 100%" for r in runs) + " |")
    print("| worker CPU | " + " | ".join(f"{r['cpu']:.1f} | " for r in runs) + " |")
    print(f"\nload average {load1[0]:.1f} (1 min) at the end; datasets in {tmp}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
