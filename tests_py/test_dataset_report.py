"""`graspd.dataset.summary` and `graspd.dataset.export` (docs/dataset.md#summary, #export) on a tiny
dataset (two pybullet_data objects, one bad mesh, 2 grasps, 24-cell grids, 20 steps): the report's
counts are the table's, its plots and renders are real pictures, and both export formats give
back the table's values (DexGraspNet's euler angles checked against rotations built here)."""

import json
import subprocess
import zlib

import numpy as np
import pytest

import graspd
import graspd.dataset as ds
from graspd.dataset_export import matrix_to_euler_sxyz
from graspd.dataset_io import read_manifest

from dataset_helpers import cli_env, dataset_cmd, tiny_spec

pa = pytest.importorskip("pyarrow")
pytest.importorskip("matplotlib")
import pyarrow.parquet as pq  # noqa: E402

OBJECTS = 'paths = ["pybullet_data:random_urdfs/000/000.urdf", "pybullet_data:random_urdfs/001/001.urdf", "bad.obj"]'


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    d = tmp_path_factory.mktemp("dataset_report")
    (d / "bad.obj").write_text("this is not a mesh\n")
    spec = tiny_spec(d, objects=OBJECTS, scales="[1.0]")
    # The screen of before 2026-12-25 (1 of the 20 steps): an accepted grasp of each object and a
    # rejected one, which the report's tests need (the default's screen, 5 steps, accepts one).
    text = spec.read_text()
    assert "steps = 20\n" in text
    spec.write_text(text.replace("steps = 20\n", "steps = 20\ncandidate_fraction = 0.05\n"))
    s = ds.run(spec, d / "out", executor=ds.Inline(), quiet=True)
    assert s["completed"] == 2 and s["failed"] == 1
    rows = pq.read_table(d / "out" / "grasps.parquet").to_pylist()
    assert 0 < sum(r["accepted"] for r in rows) < len(rows) == 4  # both verdicts occur: the filters can fail
    return d / "out", rows


def _png_pixels(path):
    """(h, w, channels) uint8 of a PNG written by matplotlib or graspd.render (8-bit, no interlace)."""
    import matplotlib.image

    b = path.read_bytes()
    assert b[:8] == b"\x89PNG\r\n\x1a\n", path
    assert zlib.crc32(b[-8:-4]) == int.from_bytes(b[-4:], "big")  # a complete file: IEND's CRC
    img = matplotlib.image.imread(str(path))
    return np.asarray(img)


def test_summary_counts_plots_and_gallery(dataset, tmp_path):
    out, rows = dataset
    m = read_manifest(out)
    r = ds.summary(out, tmp_path / "rep", gallery=2, render_size=(120, 100), views=1)
    text = (tmp_path / "rep" / "report.md").read_text()
    assert r["report"] == tmp_path / "rep" / "report.md"
    # Yield per object: the table's counts, the failed unit in its own row.
    for o in ("pybullet_data:random_urdfs/000/000.urdf", "pybullet_data:random_urdfs/001/001.urdf"):
        g = [x for x in rows if x["object"] == o]
        a = sum(x["accepted"] for x in g)
        assert m["completed"][f"{o}@1.0"]["accepted"] == a
        assert f"| `{o}` | 1 | 1 | 0 | {len(g)} | {a} | {100.0 * a / len(g):.1f}% |" in text
    assert "| `bad.obj` | 1 | 0 | 1 | 0 | 0 | - |" in text
    acc = sum(x["accepted"] for x in rows)
    assert f"| all | 3 | 2 | 1 | 4 | {acc} | {100.0 * acc / 4:.1f}% |" in text
    assert f"- grasps: {acc} accepted of 4" in text and r["accepted"] == acc and r["grasps"] == 4
    # Failures with their error; throughput with the steps the manifest recorded.
    assert "- `bad.obj@1.0` (1 attempt" in text and "GraspdError" in text
    wall = {s: sum(d["timings_s"][s] for d in m["completed"].values()) for s in ("prepare", "synthesize", "evaluate")}
    for s, v in wall.items():
        assert f"| {s} | {v:.2f} |" in text
    assert r["throughput"]["accepted_per_worker_min"] == pytest.approx(60 * acc / sum(wall.values()))
    # One plot per metric, each a real picture (not one flat colour), linked from the report.
    assert [p.stem for p in r["plots"]] == m["metric_names"]
    for p in r["plots"]:
        px = _png_pixels(p)
        assert px.shape[0] > 100 and px[..., :3].std() > 0.05, p
        assert f"](plots/{p.name})" in text
    # The gallery: two accepted grasps, one of each object first; the hand (grey) and object (orange) drawn.
    assert len(r["gallery"]) == 2 and r["gallery_errors"] == []
    assert [p.name.split("-", 1)[1] for p in r["gallery"]] == ["000.png", "001.png"]
    for p in r["gallery"]:
        px = _png_pixels(p)[..., :3].astype(float)
        if px.max() > 1.5:
            px /= 255.0
        orange = ((px[..., 0] > 0.5) & (px[..., 2] < 0.35 * px[..., 0])).sum()
        grey = ((abs(px[..., 0] - px[..., 2]) < 0.08) & (px[..., 0] < 0.8) & (px[..., 0] > 0.15)).sum()
        assert orange > 20 and grey > 20, p
        assert f"](gallery/{p.name})" in text


def test_export_npz_round_trips(dataset, tmp_path):
    out, rows = dataset
    m = read_manifest(out)
    for accepted_only in (True, False):
        f = tmp_path / f"g{accepted_only}.npz"
        r = ds.export(out, f, format="npz", accepted_only=accepted_only)
        want = [x for x in rows if x["accepted"] or not accepted_only]
        assert r["grasps"] == len(want) and len(want) in (sum(x["accepted"] for x in rows), 4)
        z = np.load(f, allow_pickle=False)  # plain arrays: no pickle needed
        n, nj = len(want), len(m["hand"]["joint_names"])
        assert z["base_pose"].shape == (n, 7) and z["joints"].shape == (n, nj)
        assert list(z["joint_names"]) == m["hand"]["joint_names"] and list(z["metric_names"]) == m["metric_names"]
        for k, x in enumerate(want):
            assert np.allclose(z["base_pose"][k], x["base_position"] + x["base_quaternion_xyzw"], rtol=0, atol=1e-12)
            assert np.allclose(z["joints"][k], x["joints"], rtol=0, atol=1e-12)
            assert np.allclose(z["pregrasp_joints"][k], x["pregrasp_joints"], rtol=0, atol=1e-12)
            assert z["objects"][z["object_index"][k]] == x["object"] and z["unit"][k] == x["unit"]
            assert z["seed"][k] == x["seed"] and z["grasp"][k] == x["grasp"] and z["grasp_id"][k] == x["id"]
            assert z["scale"][k] == x["scale"] and z["mesh_scale"][k] == x["mesh_scale"]
            assert bool(z["accepted"][k]) == x["accepted"]
            for j, name in enumerate(m["metric_names"]):
                v = x[name]
                if v is None:
                    assert np.isnan(z["metrics"][k, j]), name
                else:
                    assert abs(z["metrics"][k, j] - float(v)) <= 1e-12, name
        assert z["object_meshes"][z["object_index"][0]] == want[0]["mesh"]
        assert set(z["metric_kinds"]) <= {"bool", "number"} and bool(z["accepted_only"]) == accepted_only


def _rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def _euler_sxyz(ax, ay, az):
    """transforms3d.euler.euler2mat(ax, ay, az, 'sxyz'): about static x, then y, then z."""
    return _rot(2, az) @ _rot(1, ay) @ _rot(0, ax)


def _quat_matrix(q):
    """Rotation of a quaternion (x, y, z, w) through Rodrigues' formula (axis-angle)."""
    q = np.asarray(q, float) / np.linalg.norm(q)
    angle = 2 * np.arctan2(np.linalg.norm(q[:3]), q[3])
    if np.linalg.norm(q[:3]) < 1e-300:
        return np.eye(3)
    k = q[:3] / np.linalg.norm(q[:3])
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_euler_convention_is_transforms3d_sxyz():
    rng = np.random.default_rng(3)
    # The rotation built here agrees with scipy's extrinsic "xyz" (= transforms3d "sxyz").
    from scipy.spatial.transform import Rotation

    for _ in range(50):
        a = rng.uniform(-np.pi, np.pi, 3) * np.array([1, 0.5, 1])
        assert np.allclose(_euler_sxyz(*a), Rotation.from_euler("xyz", a).as_matrix(), atol=1e-13)
        assert np.allclose(matrix_to_euler_sxyz(_euler_sxyz(*a)), a, atol=1e-12)
        q = rng.normal(size=4)
        R = _quat_matrix(q)
        assert np.allclose(_euler_sxyz(*matrix_to_euler_sxyz(R)), R, atol=1e-12)
    for ay in (np.pi / 2, -np.pi / 2):  # gimbal lock: az is 0 and ax takes the whole turn
        R = _euler_sxyz(0.3, ay, 0.0)
        e = matrix_to_euler_sxyz(R)
        assert e[2] == 0.0 and np.allclose(_euler_sxyz(*e), R, atol=1e-12)


def test_export_dexgraspnet_round_trips(dataset, tmp_path):
    out, rows = dataset
    m = read_manifest(out)
    r = ds.export(out, tmp_path / "dgn", format="dexgraspnet", accepted_only=False)
    index = json.loads((tmp_path / "dgn" / "index.json").read_text())
    assert [o["object"] for o in index["objects"]] == ["pybullet_data:random_urdfs/000/000.urdf",
                                                       "pybullet_data:random_urdfs/001/001.urdf"]
    assert r["grasps"] == 4 and index["hand"]["joint_names"] == m["hand"]["joint_names"]
    by_id = {(x["unit"], x["id"]): x for x in rows}
    seen = 0
    for o in index["objects"]:
        data = np.load(tmp_path / "dgn" / o["file"], allow_pickle=True)  # as DexGraspNet reads it
        assert len(data) == len(o["grasps"]) == 2
        for d, meta in zip(data, o["grasps"]):
            x = by_id[(meta["unit"], meta["id"])]
            assert set(d) == {"scale", "qpos"} and d["scale"] == x["mesh_scale"] and o["mesh"] == x["mesh"]
            q = d["qpos"]
            assert [q[n] for n in ("WRJTx", "WRJTy", "WRJTz")] == x["base_position"]
            assert [q[n] for n in m["hand"]["joint_names"]] == x["joints"]
            R = _euler_sxyz(q["WRJRx"], q["WRJRy"], q["WRJRz"])
            assert np.abs(R - _quat_matrix(x["base_quaternion_xyzw"])).max() <= 1e-12
            seen += 1
    assert seen == 4
    # Accepted only (the default): just the accepted grasps.
    r = ds.export(out, tmp_path / "dgn_acc")
    got = sum(len(np.load(p, allow_pickle=True)) for p in r["files"] if p.suffix == ".npy")
    assert got == r["grasps"] == sum(x["accepted"] for x in rows)


def test_cli_and_clear_errors(dataset, tmp_path):
    out, rows = dataset
    env = cli_env()
    p = subprocess.run(dataset_cmd("summary", out, "-o", tmp_path / "rep", "--gallery", "0"), env=env,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "report.md" in p.stdout and (tmp_path / "rep" / "report.md").exists()
    assert not (tmp_path / "rep" / "gallery").exists()
    p = subprocess.run(dataset_cmd("export", out, "--format", "npz", "-o", tmp_path / "a.npz", "--all"), env=env,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and "4 grasps (all)" in p.stdout, p.stderr
    p = subprocess.run(dataset_cmd("export", out, "--format", "mat", "-o", tmp_path / "x"), env=env,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "invalid choice: 'mat'" in p.stderr
    from graspd._dataset_report_cli import FORMATS

    assert FORMATS == ds.EXPORT_FORMATS  # the CLI's --format choices are the function's
    with pytest.raises(graspd.GraspdError, match="unknown export format 'mat'; the formats are dexgraspnet, npz"):
        ds.export(out, tmp_path / "x", format="mat")
    # Not a dataset folder, a missing folder, and a table that does not match the manifest.
    with pytest.raises(graspd.GraspdError, match="no dataset here"):
        ds.summary(tmp_path)
    with pytest.raises(graspd.GraspdError, match="no such folder"):
        ds.export(tmp_path / "nowhere", tmp_path / "y.npz", format="npz")
    with pytest.raises(graspd.GraspdError, match="is a folder"):
        ds.export(out, tmp_path, format="npz")
    bad = tmp_path / "bad"
    bad.mkdir()
    for f in ("manifest.json", "grasps.parquet"):
        (bad / f).write_bytes((out / f).read_bytes())
    b = bytearray((bad / "grasps.parquet").read_bytes())
    b[len(b) // 2] ^= 1
    (bad / "grasps.parquet").write_bytes(bytes(b))
    with pytest.raises(graspd.GraspdError, match="does not match the manifest's checksum"):
        ds.export(bad, tmp_path / "z.npz", format="npz")
