"""How closely the judges' convex pieces follow each object (docs/evaluation.md, "The object's shape in
the hold test").

    python examples/object_shape_table.py [--objects rand20,mug,prims] [--probes 200000]

For every object of the sets (examples/hands_table.py's), the SD protocol's V-HACD hulls
(graspd.sim.vhacd_decomposition, the hold test's object until 2026-12-17) and the hold test's
CoACD pieces (graspd.convex.hold_object_decomposition): the number of pieces, the volume they
add outside the mesh [cm^3], and how far outside the mesh that volume reaches [mm: the largest
and the 90th percentile distance]. Measured on random points in the object's box grown by 1 cm
(exact signed distances to the mesh, graspd.mesh.ExactMesh); a point counts for a piece set when
it is outside the mesh and inside one of the pieces. The first run decomposes (CoACD: tens of
seconds an object), later runs read the caches.
"""

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parent))
from hands_table import objects  # noqa: E402

from graspd.convex import hold_object_decomposition, read_parts_obj  # noqa: E402
from graspd.mesh import ExactMesh  # noqa: E402
from graspd.sim import vhacd_decomposition  # noqa: E402


def obj_pieces(path):
    """The half-spaces (normals (k, 3), offsets (k)) of each convex piece of an OBJ file (one `o` each)."""
    out = []
    for v in read_parts_obj(path):
        h = trimesh.convex.convex_hull(v)
        out.append((h.face_normals, np.einsum("ij,ij->i", h.face_normals, h.triangles[:, 0])))
    return out


def excess(pieces, pts, sd, box_volume):
    """Volume [cm^3] outside the mesh and inside a piece, and its largest / 90th-percentile distance [mm]."""
    inside = np.zeros(len(pts), dtype=bool)
    for n, off in pieces:
        inside |= np.all(pts @ n.T <= off[None], axis=1)
    out = inside & (sd > 0)
    vol = 1e6 * box_volume * out.mean()
    if not out.any():
        return vol, 0.0, 0.0
    return vol, 1e3 * float(sd[out].max()), 1e3 * float(np.percentile(sd[out], 90))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--objects", default="rand20,mug,prims")
    ap.add_argument("--probes", type=int, default=200000)
    args = ap.parse_args(argv)
    print("| object | V-HACD pieces | outside [cm^3] | max / p90 [mm] | CoACD pieces | outside [cm^3] | max / p90 [mm] |")
    print("|---|---|---|---|---|---|---|")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, (path, scale) in objects(args.objects.split(","), tmp).items():
            mesh = ExactMesh.from_file(path, scale)
            lo, hi = mesh.bounds
            lo, hi = lo - 0.01, hi + 0.01
            pts = np.random.default_rng(0).uniform(lo, hi, size=(args.probes, 3))
            sd = mesh.signed_distance(pts)
            box = float(np.prod(hi - lo))
            row = [name]
            for decompose in (vhacd_decomposition, hold_object_decomposition):
                pieces = obj_pieces(decompose(mesh.vertices, mesh.faces))
                row.append((len(pieces), *excess(pieces, pts, sd, box)))
            rows.append(row)
            (nv, vv, mv, pv), (nc, vc, mc, pc) = row[1], row[2]
            print(f"| {name} | {nv} | {vv:.2f} | {mv:.1f} / {pv:.1f} | {nc} | {vc:.2f} | {mc:.1f} / {pc:.1f} |", flush=True)
    med = lambda k, j: np.median([r[k][j] for r in rows])
    print(f"| median | {med(1, 0):.0f} | {med(1, 1):.2f} | {med(1, 2):.1f} / {med(1, 3):.1f} | {med(2, 0):.0f} "
          f"| {med(2, 1):.2f} | {med(2, 2):.1f} / {med(2, 3):.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
