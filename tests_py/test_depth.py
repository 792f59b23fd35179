"""Objects from depth images and point clouds: surface accuracy against the true mesh,
closed undersides, inside/outside agreement, the sensor noise model, the renderer, the
fused grid's queries and adjoints, and bad input."""

import numpy as np
import pytest
import trimesh

import graspd
from graspd import depth as D

W, H = 320, 240


def _bounds(mesh, grow=0.01):
    return mesh.bounds[0] - grow, mesh.bounds[1] + grow


def _box():
    m = trimesh.creation.box((0.06, 0.06, 0.12))
    m.apply_translation((0, 0, 0.06))  # standing on the table z = 0
    return m


def _on_table(mesh, z):
    """The scene the cameras see: the object on a 60 x 60 cm table whose top is z."""
    table = trimesh.creation.box((0.6, 0.6, 0.02))
    table.apply_translation((0, 0, z - 0.01))
    return graspd.ExactMesh(np.concatenate([mesh.vertices, table.vertices]),
                            np.concatenate([mesh.faces, table.faces + len(mesh.vertices)]))


def _views(mesh, center, noise=False, table_z=0.0):
    K = D.intrinsics(W, H, 45)
    poses = D.turntable_poses(center, 0.45)  # the paper's 3 elevations x 5 azimuths
    scene = _on_table(mesh, table_z)
    imgs = []
    for i, T in enumerate(poses):
        d, n = D.render_depth(scene, K, T, W, H, normals=True)
        imgs.append(D.add_sensor_noise(d, n, K, seed=i) if noise else d)
    return np.stack(imgs), K, poses


def _surface_distances(fused, true, n=20000):
    a = graspd.ExactMesh(true.vertices, true.faces)
    b = graspd.ExactMesh(fused.vertices, fused.faces)
    d1 = np.abs(a.signed_distance(fused.sample(n, seed=1)))
    d2 = np.abs(b.signed_distance(true.sample(n, seed=2)))
    return np.concatenate([d1, d2])


def _sign_agreement(obj, true, voxel):
    g = np.stack(np.meshgrid(*[np.linspace(obj.bbox_min[k], obj.bbox_max[k], 40) for k in range(3)], indexing="ij"),
                 -1).reshape(-1, 3)
    s_true = graspd.ExactMesh(true.vertices, true.faces).signed_distance(g)
    far = np.abs(s_true) > 2 * voxel
    s_fused = obj.sdf(g)[0]
    return np.mean(np.sign(s_fused[far]) == np.sign(s_true[far])), far.sum()


@pytest.fixture(scope="module")
def box_views():
    m = _box()
    return m, _views(m, (0, 0, 0.06))


def test_renderer_matches_the_box(box_views):
    m, (imgs, K, poses) = box_views
    # The centre pixel of the first camera hits the box: its depth back-projects onto the surface.
    d = imgs[0]
    r, c = H // 2, W // 2
    assert d[r, c] > 0
    x = poses[0][:3, :3] @ np.array([(c - K[2]) / K[0] * d[r, c], (r - K[3]) / K[1] * d[r, c], d[r, c]]) + poses[0][:3, 3]
    assert abs(graspd.ExactMesh(m.vertices, m.faces).signed_distance(x[None])[0]) < 1e-6
    far = D.render_depth(m, K, poses[0], W, H)  # the box alone: background stays 0
    assert (far == 0).mean() > 0.5 and (far > 0).sum() == ((far > 0) & (d > 0)).sum()


def test_fused_box_matches_the_true_mesh(box_views):
    m, (imgs, K, poses) = box_views
    obj = graspd.Object.from_depth(imgs, K, poses, resolution=128, bounds=_bounds(m), plane=(0, 0, 1, 0))
    fused = obj.mesh
    assert fused.is_watertight  # the underside, seen by no camera, is closed
    voxel = (obj.bbox_max - obj.bbox_min).max() / 127
    d = _surface_distances(fused, m)
    assert np.percentile(d, 99) < voxel, (np.percentile(d, 99), voxel)
    assert abs(fused.volume - m.volume) / m.volume < 0.02
    agree, n = _sign_agreement(obj, m, voxel)
    assert n > 1000 and agree >= 0.99
    # The fused grid answers queries and adjoints as a mesh grid does.
    rng = np.random.default_rng(0)
    p = rng.uniform(obj.bbox_min, obj.bbox_max, (20, 3))
    phi, grad = obj.sdf(p, r=0.002)
    w = rng.normal(size=20)
    adj = obj.sdf_adj(p, w, r=0.002)
    eps = 1e-7
    for k in range(3):
        dp = np.zeros(3)
        dp[k] = eps
        fd = (obj.sdf(p + dp, r=0.002)[0] - obj.sdf(p - dp, r=0.002)[0]) / (2 * eps)
        assert np.allclose(adj[:, k], w * fd, rtol=1e-5, atol=1e-6)


def test_fused_box_with_sensor_noise(box_views):
    m, _ = box_views
    imgs, K, poses = _views(m, (0, 0, 0.06), noise=True)
    assert (imgs == 0).sum() > 0 and not np.array_equal(imgs, box_views[1][0])
    obj = graspd.Object.from_depth(imgs, K, poses, resolution=128, bounds=_bounds(m), plane=(0, 0, 1, 0))
    voxel = (obj.bbox_max - obj.bbox_min).max() / 127
    d = _surface_distances(obj.mesh, m)
    assert np.percentile(d, 99) < 2 * voxel, (np.percentile(d, 99), voxel)
    agree, _ = _sign_agreement(obj, m, voxel)
    assert agree >= 0.99


@pytest.mark.parametrize("noise", [False, True])
def test_fused_mug(mug, noise):
    true = mug.mesh
    lo, hi = mug.bbox_min, mug.bbox_max
    imgs, K, poses = _views(true, 0.5 * (lo + hi), noise=noise, table_z=lo[2])
    obj = graspd.Object.from_depth(imgs, K, poses, resolution=128, bounds=_bounds(true), plane=(0, 0, 1, -lo[2]))
    voxel = (obj.bbox_max - obj.bbox_min).max() / 127
    assert obj.mesh.is_watertight
    d = _surface_distances(obj.mesh, true)
    # The observed surface is within a voxel (two with noise); the mug's inside, which no
    # camera sees down to the bottom, is carved only as deep as the views reach: judge 90%.
    assert np.percentile(d, 90) < (2 if noise else 1) * voxel, (np.percentile(d, 90), voxel)
    agree, n = _sign_agreement(obj, true, voxel)  # measured 99.2%; 100% with elevations up to 80 deg
    assert n > 1000 and agree >= 0.99


def test_from_points(box_views):
    m, _ = box_views
    pts, fi = trimesh.sample.sample_surface_even(m, 20000, seed=3)
    obj = graspd.Object.from_points(pts, m.face_normals[fi], resolution=96)
    voxel = (obj.bbox_max - obj.bbox_min).max() / 95
    assert obj.mesh.is_watertight
    assert np.percentile(_surface_distances(obj.mesh, m), 99) < voxel
    est = graspd.Object.from_points(pts, None, resolution=96)  # normals estimated
    assert abs(est.mesh.volume - m.volume) / m.volume < 0.03


def test_bad_input(box_views):
    m, (imgs, K, poses) = box_views
    with pytest.raises(graspd.GraspdError, match="need 2 poses"):
        graspd.Object.from_depth(imgs[:2], K, poses[:3])
    bad = poses[:2].copy()
    bad[0, 0, 3] = np.nan
    with pytest.raises(graspd.GraspdError) as e:
        graspd.Object.from_depth(imgs[:2], K, bad, bounds=((-0.1,) * 3, (0.1,) * 3))
    assert e.value.status == "NON_FINITE"
    with pytest.raises(graspd.GraspdError, match="no valid depth"):
        graspd.Object.from_depth(np.zeros((1, H, W)), K, poses[:1])  # nothing to find bounds from
    with pytest.raises(graspd.GraspdError, match="no valid depth"):
        graspd.Object.from_depth(np.zeros((1, H, W)), K, poses[:1], bounds=((-0.1,) * 3, (0.1,) * 3))
    K0 = K.copy()
    K0[0] = 0
    with pytest.raises(graspd.GraspdError, match="focal"):
        graspd.Object.from_depth(imgs[:1], K0, poses[:1], bounds=((-0.1,) * 3, (0.1,) * 3))
    with pytest.raises(graspd.GraspdError, match="no surface was fused"):
        graspd.Object.from_depth(imgs[:1], K, poses[:1], bounds=((1.0,) * 3, (1.1,) * 3))


def _write_png16(path, img, filters=(0, 1, 2, 3, 4)):
    """A 16-bit greyscale PNG, cycling the row filters so the reader meets each one."""
    import struct
    import zlib

    H_, W_ = img.shape
    raw = img.astype(">u2").tobytes()
    stride, bpp = 2 * W_, 2
    rows, prev = [], bytearray(stride)
    for r in range(H_):
        line = bytearray(raw[r * stride:(r + 1) * stride])
        f = filters[r % len(filters)]
        out = bytearray(stride)
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            pred = [0, a, b, (a + b) // 2, None][f]
            if f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            out[i] = (line[i] - pred) & 255
        rows.append(bytes([f]) + bytes(out))
        prev = line

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W_, H_, 16, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"".join(rows))) + chunk(b"IEND", b""))
    path.write_bytes(data)


def test_png_reader_roundtrip(tmp_path):
    from graspd._fuse_cli import read_png

    img = np.random.default_rng(0).integers(0, 65535, size=(9, 7)).astype(np.uint16)
    _write_png16(tmp_path / "a.png", img)
    assert np.array_equal(read_png(tmp_path / "a.png"), img)


def test_cli_fuse(box_views, tmp_path):
    import json
    import subprocess
    import sys

    m, (imgs, K, poses) = box_views
    cams = {"intrinsics": K.tolist(), "depth_scale": 0.0001, "plane": [0, 0, 1, 0],
            "bounds": [list(_bounds(m)[0]), list(_bounds(m)[1])], "images": []}
    for i, (d, T) in enumerate(zip(imgs, poses)):
        _write_png16(tmp_path / f"{i:04d}.png", np.round(d / 0.0001).astype(np.uint16), filters=(0, 1, 2))
        cams["images"].append({"file": f"{i:04d}.png", "pose": T.tolist()})
    (tmp_path / "cams.json").write_text(json.dumps(cams))
    r = subprocess.run([sys.executable, "-m", "graspd", "fuse", str(tmp_path / "cams.json"), "-o",
                        str(tmp_path / "box.sdf"), "--mesh", str(tmp_path / "box.stl"), "--resolution", "96"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    obj = graspd.Object.load(tmp_path / "box.sdf")
    assert obj.sdf(np.array([[0, 0, 0.06]]))[0][0] < -0.025  # the box centre is 3 cm deep
    fused = trimesh.load(tmp_path / "box.stl")
    assert fused.is_watertight and abs(fused.volume - m.volume) / m.volume < 0.03
    r = subprocess.run([sys.executable, "-m", "graspd", "fuse", str(tmp_path / "nope.json"), "-o", "x.sdf"],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "cannot read cameras file" in r.stderr


def test_fuse_field(box_views):
    m, (imgs, K, poses) = box_views
    vals, origin, h = D.fuse_field(imgs, K, poses, resolution=64, bounds=_bounds(m), plane=(0, 0, 1, 0))
    assert vals.dtype == np.float32 and vals.ndim == 3 and h > 0
    # The box centre is inside (carved), a corner of the region outside; |values| <= trunc.
    c = np.round((np.array([0, 0, 0.06]) - origin) / h).astype(int)
    assert vals[c[2], c[1], c[0]] < 0 and vals[0, 0, 0] > 0
    assert np.abs(vals).max() <= 3 * h + 1e-6
