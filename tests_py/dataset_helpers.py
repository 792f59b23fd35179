"""Shared pieces of the dataset tests: a tiny spec (the three-finger hand, 24-cell grids, 20
steps, 2 grasps, cheap metrics) and one uninterrupted reference run per test session."""

import os
import sys
from pathlib import Path

HAND = os.path.join(os.path.dirname(__file__), "data", "three_finger_hand.urdf")
#: a closed cube of side 2 (scale it), as an OBJ file's text
CUBE_OBJ = ("v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
            "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n")
REPO = Path(__file__).resolve().parent.parent


def tiny_spec(folder, objects='glob = "pybullet_data:random_urdfs/00[0-2]/*.urdf"', scales="[1.0, 1.5]",
              accept="iv_cm3 < 1 and ca_cm2 > 0", name="spec.toml", extra=""):
    """Write the tiny spec into folder; returns its path."""
    p = Path(folder) / name
    p.write_text(f"""seed = 7
grasps = 2
[hand]
urdf = "{HAND}"
n_points = 200
[objects]
{objects}
scales = {scales}
[prepare]
resolution = 24
[synthesis]
steps = 20
[evaluation]
metrics = ["ca", "iv", "epsilon"]
accept = "{accept}"
[evaluation.params]
voxel_size = 0.003
grid_resolution = 24
{extra}""")
    return p


_REFERENCE = {}


def reference(tmp_path_factory):
    """(spec path, out dir) of the tiny spec run once, uninterrupted, in this process."""
    if "ref" not in _REFERENCE:
        import graspd.dataset

        d = tmp_path_factory.mktemp("dataset_ref")
        spec = tiny_spec(d)
        graspd.dataset.run(spec, d / "out", executor=graspd.dataset.Inline(), quiet=True)
        _REFERENCE["ref"] = (spec, d / "out")
    return _REFERENCE["ref"]


def files_of(out):
    """{relative path: bytes} of the shards and the table of a dataset folder."""
    out = Path(out)
    got = {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted((out / "shards").iterdir())}
    got["grasps.parquet"] = (out / "grasps.parquet").read_bytes()
    return got


def cli_env():
    """The environment of a subprocess that imports the very graspd this process imported (the
    installed package under `make test`, a source tree with its library on PYTHONPATH otherwise)."""
    import graspd

    here = str(Path(graspd.__file__).resolve().parent.parent)
    return dict(os.environ, PYTHONPATH=here + os.pathsep + os.environ.get("PYTHONPATH", ""))


def dataset_cmd(*args):
    return [sys.executable, "-m", "graspd._commands", "dataset", *map(str, args)]
