"""Damaged input files: every reader either reads a file or refuses it with a GraspdError; none
raises anything else, crashes or aborts the process (README.md, "Python": nothing crashes the
interpreter; the C ABI never aborts its host).

Deterministic mutations (seeded) of real files: meshes (OBJ, STL, PLY through assimp), URDFs
(tinyxml2 and our parser) and grasp files (Python). The C readers run in a child process
(this file run as a script), so a crash is a failed test that names the case instead of the
end of pytest. Found this way (2026-12-25): binary PLY files with a face index past the
vertices or a face of no index crashed (SIGSEGV) or aborted (an assimp assertion) the process
inside assimp's post-processing; cpp/src/mesh/mesh.cpp now validates before it.
"""

import copy
import json
import os
import random
import re
import struct
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspd

DATA = os.path.join(os.path.dirname(__file__), "data")


def _mutate_bytes(b, rng):
    k = rng.randrange(5)
    if k == 0:  # cut a span
        i = rng.randrange(len(b))
        return b[:i] + b[min(len(b), i + rng.randrange(1, 2000)):]
    if k == 1:  # truncate
        return b[:rng.randrange(len(b))]
    if k == 2:  # random bytes
        b = bytearray(b)
        for _ in range(rng.randrange(1, 40)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        return bytes(b)
    if k == 3:  # repeat a span
        i = rng.randrange(len(b))
        j = min(len(b), i + rng.randrange(1, 2000))
        return b[:j] + b[i:j] + b[j:]
    # numbers (of a text file) to extreme or non-numbers
    s = b.decode("latin1")
    nums = list(re.finditer(r"-?\d+(\.\d+)?", s))
    for _ in range(rng.randrange(1, 10) if nums else 0):
        m = rng.choice(nums)
        s = s[:m.start()] + rng.choice(["nan", "inf", "1e308", "-1", "0", "4294967295", "x"]) + s[m.end():]
        nums = list(re.finditer(r"-?\d+(\.\d+)?", s))
    return s.encode("latin1")


def _damaged_ply(faces):
    """A binary PLY of a tetrahedron's 4 vertices and the given faces (index lists)."""
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            f"property float z\nelement face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    body = b"".join(struct.pack("<3f", *v) for v in [(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.1)])
    for f in faces:
        body += struct.pack("<B", len(f)) + b"".join(struct.pack("<i", i) for i in f)
    return head.encode() + body


# ---- run as a script (in a child process): the C readers on damaged files ---------------

def _load_mesh_cases(paths):
    out = []
    for p in paths:
        for reader in ("object", "exact"):
            try:
                if reader == "object":
                    graspd.Object.from_mesh(p, resolution=16)
                else:
                    graspd.ExactMesh.from_file(p)
                out.append("ok")
            except graspd.GraspdError:
                out.append("refused")
            except Exception as e:  # noqa: BLE001 - what this test looks for
                out.append(f"{os.path.basename(p)} ({reader}): {type(e).__name__}: {e}")
    return out


def _load_urdf_cases(paths):
    out = []
    for p in paths:
        try:
            h = graspd.Hand.from_urdf(p, n_points=200, link_sdf_resolution=8)
            pts = h.points_world(np.array([0, 0, 0, 0, 0, 0, 1.0]), h.neutral())
            out.append("ok" if np.isfinite(pts).all() else f"{os.path.basename(p)}: non-finite points")
        except graspd.GraspdError:
            out.append("refused")
        except Exception as e:  # noqa: BLE001
            out.append(f"{os.path.basename(p)}: {type(e).__name__}: {e}")
    return out


def _child(kind, paths):
    """Run the readers of `kind` on paths in a child process; returns its outcomes."""
    r = subprocess.run([sys.executable, __file__, kind, *map(str, paths)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, (f"the {kind} reader died (exit status {r.returncode}) on one of "
                               f"{len(paths)} files: {r.stderr[-2000:]}\n{r.stdout[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def _mutants(src, n, seed, tmp_path, ext):
    rng = random.Random(seed)
    b0 = Path(src).read_bytes()
    paths = []
    for t in range(n):
        b = b0
        for _ in range(rng.randrange(1, 3)):
            b = _mutate_bytes(b, rng)
        p = tmp_path / f"m{t}{ext}"
        p.write_bytes(b)
        paths.append(p)
    return paths


def test_damaged_ply_refused(tmp_path):
    """The files that crashed assimp's post-processing: face indices out of range (negative,
    huge, in a polygon) and a face of no index."""
    cases = {"no_index": [[0, 1, 2], []], "negative": [[0, 1, 2], [0, 1, -5]], "huge": [[0, 1, 2], [0, 1, 2**31 - 1]],
             "polygon": [[0, 1, 2, 3, -1]]}
    paths = []
    for name, faces in cases.items():
        paths.append(tmp_path / f"{name}.ply")
        paths[-1].write_bytes(_damaged_ply(faces))
    assert _child("mesh", paths) == ["refused"] * (2 * len(cases))
    good = tmp_path / "good.ply"
    good.write_bytes(_damaged_ply([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]))
    assert _child("mesh", [good]) == ["ok", "ok"]


@pytest.mark.parametrize("ext", [".obj", ".stl", ".ply"])
def test_mutated_meshes(tmp_path, ext):
    src = tmp_path / f"src{ext}"
    trimesh.creation.icosphere(subdivisions=2, radius=0.04).export(src)
    out = _child("mesh", _mutants(src, 40, 7, tmp_path, ext))
    assert [o for o in out if o not in ("ok", "refused")] == []
    assert "refused" in out  # the mutations do damage


def test_mutated_urdfs(tmp_path):
    src = os.path.join(DATA, "three_finger_hand.urdf")
    out = _child("urdf", _mutants(src, 60, 11, tmp_path, ".urdf"))
    assert [o for o in out if o not in ("ok", "refused")] == []
    assert out.count("refused") > 10 and "ok" in out


_JUNK = [None, "x", -1, 0, 1e308, [], {}, [1, 2], True, "nan", [None] * 3, {"a": 1}]


def _paths(o, pre=()):
    if pre:
        yield pre
    if isinstance(o, dict):
        for k, v in o.items():
            yield from _paths(v, pre + (k,))
    elif isinstance(o, list):
        for i, v in enumerate(o[:2]):
            yield from _paths(v, pre + (i,))


def test_mutated_grasp_files(tmp_path, plates_urdf):
    box = tmp_path / "box.stl"
    trimesh.creation.box((0.05, 0.05, 0.05)).export(box)
    g = graspd.Grasp([0, 0, 0.1], [0, 0, 0, 1], {"slide": 0.01}, pregrasp_joint_positions={"slide": 0.0},
                     squeeze_joint_positions={"slide": 0.015}, extra={"losses": {"task": 0.1}})
    src = tmp_path / "g.json"
    graspd.save_grasps(src, {"urdf": str(plates_urdf), "package_dirs": [str(tmp_path)]},
                       {"mesh": str(box), "scale": 1.0}, [g, g])
    d0 = json.loads(src.read_text())
    where = list(_paths(d0))
    rng = random.Random(3)
    outcomes, bad = [], []
    for t in range(400):
        d = copy.deepcopy(d0)
        for _ in range(rng.randrange(1, 3)):
            p = rng.choice(where)
            o = d
            try:
                for k in p[:-1]:
                    o = o[k]
                if rng.random() < 0.15:
                    del o[p[-1]]
                else:
                    o[p[-1]] = copy.deepcopy(rng.choice(_JUNK))
            except (KeyError, IndexError, TypeError):
                pass
        text = json.dumps(d)
        if rng.random() < 0.1:
            text = text[:rng.randrange(len(text))]
        f = tmp_path / "m.json"
        f.write_text(text)
        try:
            graspd.load_grasps(f)
            outcomes.append("ok")
        except graspd.GraspdError:
            outcomes.append("refused")
        except Exception as e:  # noqa: BLE001
            bad.append(f"trial {t}: {type(e).__name__}: {e}")
    assert bad == []
    assert outcomes.count("refused") > 100 and outcomes.count("ok") > 50


def test_grasp_file_field_types(tmp_path, plates_urdf):
    """The fields the fuzzing above found unchecked: each gets a GraspdError naming it."""
    base = {"format": "graspd-grasps", "version": 2, "hand": {"urdf": str(plates_urdf)},
            "object": {"mesh": "box.stl", "scale": 1.0}, "grasps": []}
    for patch, words in [({"hand": 5}, "hand must be an object"), ({"hand": {"urdf": 3}}, "hand.urdf"),
                         ({"hand": {"urdf": "a.urdf", "base_link": 1}}, "hand.base_link"),
                         ({"hand": {"urdf": "a.urdf", "package_dirs": "x"}}, "hand.package_dirs"),
                         ({"object": {"mesh": None}}, "object.mesh"), ({"object": {"mesh": "a.stl", "scale": [1]}}, "scale"),
                         ({"object": {"mesh": "a.stl", "scale": True}}, "scale")]:
        d = dict(base, **patch)
        f = tmp_path / "t.json"
        f.write_text(json.dumps(d))
        with pytest.raises(graspd.GraspdError, match=re.escape(words)):
            graspd.load_grasps(f)


if __name__ == "__main__":
    warnings.simplefilter("ignore")
    kind, files = sys.argv[1], sys.argv[2:]
    print(json.dumps(_load_mesh_cases(files) if kind == "mesh" else _load_urdf_cases(files)))
