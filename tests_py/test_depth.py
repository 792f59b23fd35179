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


_RENDERS = {}  # the clean images of a scene, rendered once per module (the renderer is the slow part)


def _key(mesh, *more):
    return (np.asarray(mesh.vertices, dtype=float).tobytes(), np.asarray(mesh.faces).tobytes(), *more)


def _frozen(arrays):
    """The cached arrays read-only, so that no test can change what the next one reads."""
    for a in (arrays if isinstance(arrays, tuple) else (arrays,)):
        a.flags.writeable = False
    return arrays


def _views(mesh, center, noise=False, table_z=0.0):
    K = D.intrinsics(W, H, 45)
    poses = D.turntable_poses(center, 0.45)  # the paper's 3 elevations x 5 azimuths
    key = _key(mesh, tuple(np.asarray(center, dtype=float)), float(table_z))
    if key not in _RENDERS:
        scene = _on_table(mesh, table_z)
        _RENDERS[key] = [_frozen(D.render_depth(scene, K, T, W, H, normals=True)) for T in poses]
    imgs = [D.add_sensor_noise(d, n, K, seed=i) if noise else d.copy() for i, (d, n) in enumerate(_RENDERS[key])]
    return np.stack(imgs), K, poses


def _masks(mesh, K, poses):
    """The object's own pixels in each view (segmentation masks), rendered once per module."""
    key = _key(mesh, np.asarray(K, dtype=float).tobytes(), np.asarray(poses, dtype=float).tobytes())
    if key not in _RENDERS:
        _RENDERS[key] = _frozen(np.stack([D.render_depth(mesh, K, T, W, H) > 0 for T in poses]))
    return _RENDERS[key]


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


@pytest.mark.parametrize("how", ["masks", "unknown"])
def test_fused_box_with_sensor_noise(box_views, how):
    # The noise model drops pixels on the object (grazing angles), so a 0 is no longer
    # background: fuse with segmentation masks (the object's own pixels) or missing="unknown".
    m, _ = box_views
    imgs, K, poses = _views(m, (0, 0, 0.06), noise=True)
    assert (imgs == 0).sum() > 0 and not np.array_equal(imgs, box_views[1][0])
    kw = dict(masks=_masks(m, K, poses)) if how == "masks" else \
        dict(missing="unknown")
    obj = graspd.Object.from_depth(imgs, K, poses, resolution=128, bounds=_bounds(m), plane=(0, 0, 1, 0), **kw)
    voxel = (obj.bbox_max - obj.bbox_min).max() / 127
    d = _surface_distances(obj.mesh, m)
    assert np.percentile(d, 99) < 2 * voxel, (np.percentile(d, 99), voxel)  # measured 0.97 (masks), 0.92 voxels
    agree, _ = _sign_agreement(obj, m, voxel)
    assert agree >= 0.99
    assert abs(obj.mesh.volume / m.volume - 1) < 0.02  # measured -0.8% (masks), -1.1%


@pytest.mark.parametrize("noise", [False, True])
def test_fused_mug(mug, noise):
    true = mug.mesh
    lo, hi = mug.bbox_min, mug.bbox_max
    imgs, K, poses = _views(true, 0.5 * (lo + hi), noise=noise, table_z=lo[2])
    # With noise, pixels dropped on the mug are not background: give its segmentation masks.
    kw = dict(masks=_masks(true, K, poses)) if noise else {}
    obj = graspd.Object.from_depth(imgs, K, poses, resolution=128, bounds=_bounds(true), plane=(0, 0, 1, -lo[2]),
                                   **kw)
    voxel = (obj.bbox_max - obj.bbox_min).max() / 127
    assert obj.mesh.is_watertight
    d = _surface_distances(obj.mesh, true)
    # The observed surface is within a voxel (two with noise); the mug's inside, which no
    # camera sees down to the bottom, is carved only as deep as the views reach: judge 90%.
    assert np.percentile(d, 90) < (2 if noise else 1) * voxel, (np.percentile(d, 90), voxel)
    # Measured 99.2% (exact), 99.0% (noise, masks): the rest is the mug's unseen inside bottom,
    # filled; where some view sees (or the mug is solid) 99.98%.
    agree, n = _sign_agreement(obj, true, voxel)
    assert n > 1000 and agree >= 0.985
    g = np.stack(np.meshgrid(*[np.linspace(obj.bbox_min[k], obj.bbox_max[k], 40) for k in range(3)], indexing="ij"),
                 -1).reshape(-1, 3)
    s_true = graspd.ExactMesh(true.vertices, true.faces).signed_distance(g)
    seen = _seen_through(g, np.where(kw["masks"], imgs, 0) if noise else imgs, K, poses, 2 * voxel)
    judged = (np.abs(s_true) > 2 * voxel) & ((s_true < 0) | seen)
    assert np.mean(np.sign(obj.sdf(g)[0][judged]) == np.sign(s_true[judged])) >= 0.995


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


# ---- visual-hull carving (issue 16) -------------------------------------------------------

SW, SH = 160, 120  # small images: these tests only need the rule, not accuracy


def _seen_through(p, imgs, K, poses, margin, band=2):
    """Probe points (n, 3) some view sees through: in its image, on a background pixel (0 with no
    valid depth within `band` pixels; the fusion protects the 1-pixel band next to valid depth,
    one pixel more keeps a probe's nearest node out of it too) or more than margin in front of
    the measured depth (nearest pixel, as the fusion projects)."""
    from scipy.ndimage import maximum_filter

    out = np.zeros(len(p), bool)
    for d, T in zip(imgs, poses):
        bg = maximum_filter(d, size=2 * band + 1, mode="constant") == 0
        pc = (p - T[:3, 3]) @ T[:3, :3]
        z = pc[:, 2]
        u = np.floor(K[0] * pc[:, 0] / z + K[2] + 0.5).astype(int)
        v = np.floor(K[1] * pc[:, 1] / z + K[3] + 0.5).astype(int)
        ok = (z > 0) & (u >= 0) & (u < d.shape[1]) & (v >= 0) & (v < d.shape[0])
        D_ = np.where(ok, d[np.clip(v, 0, d.shape[0] - 1), np.clip(u, 0, d.shape[1] - 1)], 0)
        B = bg[np.clip(v, 0, d.shape[0] - 1), np.clip(u, 0, d.shape[1] - 1)]
        out |= ok & (B | ((D_ > 0) & (D_ - z > margin)))
    return out


def test_floating_box_from_above_has_no_solid_below(tmp_path):
    # A floating box (no table, no plane) seen only from above (15-65 degrees): the old vote
    # kept nodes solid that the two low views see background through (a slab below the bottom).
    # Pixels (1.55 mm) finer than the nodes (2.2 mm), so the 1-pixel band next to valid depth
    # that carves nothing stays within the 2 node spacings the probes keep from the surface.
    m = trimesh.creation.box((0.06, 0.06, 0.12))
    K = D.intrinsics(W, H, 45)
    poses = D.turntable_poses((0, 0, 0), 0.45, elevations_deg=(15, 40, 65), azimuths=5)
    imgs = np.stack([D.render_depth(m, K, T, W, H) for T in poses])
    lo, hi = _bounds(m)
    vals, origin, h = D.fuse_field(imgs, K, poses, resolution=64, bounds=(lo, hi))
    p = np.random.default_rng(0).uniform(lo, hi, (20000, 3))
    s_true = graspd.ExactMesh(m.vertices, m.faces).signed_distance(p)
    g = np.clip(np.round((p - origin) / h).astype(int), 0, np.array(vals.shape[::-1]) - 1)
    s_fused = vals[g[:, 2], g[:, 1], g[:, 0]]  # nearest node
    far = np.abs(s_true) > 2 * h
    judged = far & ((s_true < 0) | _seen_through(p, imgs, K, poses, 2 * h))  # inside, or seen by some view
    agree = np.mean(np.sign(s_fused[judged]) == np.sign(s_true[judged]))
    below = judged & (p[:, 2] < -0.06 - 2 * h)
    assert judged.sum() > 10000 and below.sum() > 500
    assert agree >= 0.995, agree
    assert np.mean(s_fused[below] > 0) >= 0.995, np.mean(s_fused[below] > 0)  # the slab below the bottom is gone
    obj = graspd.Object.from_depth(imgs, K, poses, resolution=64, bounds=(lo, hi), sdf_resolution=64)
    assert obj.mesh.is_watertight and abs(obj.mesh.volume / m.volume - 1) < 0.1


def _box_on_table_small():
    m = _box()
    K = D.intrinsics(SW, SH, 45)
    poses = D.turntable_poses((0, 0, 0.06), 0.45)
    scene = _on_table(m, 0.0)
    imgs = np.stack([D.render_depth(scene, K, T, SW, SH) for T in poses])
    masks = np.stack([D.render_depth(m, K, T, SW, SH) > 0 for T in poses])  # the object's own pixels
    return m, imgs, masks, K, poses


def test_dropout_protection(box_views):
    # A patch of 0 depth on the box in one view: with missing="unknown" it tells nothing; with
    # "free" (0 = background) it carves the box along those rays; a 2-pixel line of dropout
    # stays protected either way (every pixel of it is next to valid depth).
    m = _box()
    K = D.intrinsics(SW, SH, 45)
    poses = D.turntable_poses((0, 0, 0.06), 0.45)
    imgs = np.stack([D.render_depth(m, K, T, SW, SH) for T in poses])
    hole = imgs.copy()
    v = 7  # 35 degrees elevation
    hole[v, SH // 2 - 8:SH // 2 + 8, SW // 2 - 8:SW // 2 + 8] = 0
    line = imgs.copy()
    line[v, :, SW // 2:SW // 2 + 2] = 0
    kw = dict(resolution=64, bounds=_bounds(m), plane=(0, 0, 1, 0))
    T = poses[v]
    ray = T[:3, 3] + np.outer(np.linspace(0.38, 0.5, 200), T[:3, :3] @ np.array([0.0, 0.0, 1.0]))
    inside_box = graspd.ExactMesh(m.vertices, m.faces).signed_distance(ray) < -0.005
    for d, missing, carved in [(hole, "unknown", False), (hole, "free", True), (line, "free", False),
                               (line, "unknown", False)]:
        vals, origin, h = D.fuse_field(d, K, poses, missing=missing, **kw)
        g = np.round((ray[inside_box] - origin) / h).astype(int)
        outside = vals[g[:, 2], g[:, 1], g[:, 0]] > 0
        assert outside.all() if carved else not outside.any(), (missing, outside.mean())


def test_masks_carve_background_and_keep_dropout():
    m, imgs, masks, K, poses = _box_on_table_small()
    assert (imgs[~masks] > 0).mean() > 0.5  # the table is in the depth images
    # No bounds: with masks they come from the object's pixels alone, not the table's.
    obj = graspd.Object.from_depth(imgs, K, poses, resolution=64, masks=masks, sdf_resolution=64)
    assert np.all(obj.bbox_max - obj.bbox_min < 0.2)
    assert obj.mesh.is_watertight and abs(obj.mesh.volume / m.volume - 1) < 0.08
    assert obj.sdf(np.array([[0, 0, 0.06]]))[0][0] < -0.02
    # Dropout inside the mask tells nothing, even with missing="free"; outside it is background.
    hole = imgs.copy()
    hole[7, SH // 2 - 8:SH // 2 + 8, SW // 2 - 8:SW // 2 + 8] = 0
    kw = dict(resolution=64, bounds=_bounds(m), plane=(0, 0, 1, 0))
    a, _, _ = D.fuse_field(hole, K, poses, masks=masks, **kw)
    b, _, _ = D.fuse_field(imgs, K, poses, masks=masks, **kw)
    c, _, _ = D.fuse_field(hole, K, poses, **kw)  # no masks: the patch is background and carves
    assert ((a < 0) != (b < 0)).sum() <= 0.002 * a.size
    assert (c < 0).sum() < (b < 0).sum() - 50
    # A mask pixel 0 is background whatever its depth: mask out the box in one view and it carves.
    cut = masks.copy()
    cut[7] = False
    e, _, _ = D.fuse_field(imgs, K, poses, masks=cut, **kw)
    assert (e < 0).sum() < 0.2 * (b < 0).sum()


def test_mask_errors():
    m, imgs, masks, K, poses = _box_on_table_small()
    with pytest.raises(graspd.GraspdError, match="masks must match the depth images"):
        graspd.Object.from_depth(imgs, K, poses, masks=masks[:, :-1])
    with pytest.raises(graspd.GraspdError, match="give a mask for every image or for none"):
        graspd.Object.from_depth(imgs[:2], K, poses[:2], masks=[masks[0], None])
    f = masks.astype(float)
    f[0, 0, 0] = np.nan
    with pytest.raises(graspd.GraspdError, match="non-finite"):
        graspd.Object.from_depth(imgs, K, poses, masks=f)


# ---- sensor files: 16-bit PNG depth with a depth scale, segmentation masks -----------------

def _write_png(path, img, bits=8, ctype=0, palette=None):
    """A PNG of 1/8-bit greyscale, 8-bit palette or 8-bit RGB(A) samples (filter 0, then Paeth),
    written here so the reader is checked against files it did not write."""
    import struct
    import zlib

    img = np.asarray(img)
    H_, W_ = img.shape[:2]
    if bits == 1:
        rows = np.packbits(img.astype(np.uint8), axis=1, bitorder="big")
    else:
        rows = img.reshape(H_, -1).astype(np.uint8)
    raw = b"".join(b"\x00" + r.tobytes() for r in rows)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    body = chunk(b"IHDR", struct.pack(">IIBBBBB", W_, H_, bits, ctype, 0, 0, 0))
    if palette is not None:
        body += chunk(b"PLTE", bytes(np.asarray(palette, np.uint8).ravel()))
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + body + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def test_png_reader_bit_depths_and_colour(tmp_path):
    from graspd._png import read_png

    rng = np.random.default_rng(1)
    img16 = rng.integers(0, 65536, size=(13, 11)).astype(np.uint16)
    img16[0, :3] = (0, 255, 65535)
    _write_png16(tmp_path / "d.png", img16)  # every filter type
    out = read_png(tmp_path / "d.png")
    assert out.dtype == np.uint16 and np.array_equal(out, img16)  # exact, no 8-bit conversion
    bits = rng.integers(0, 2, size=(9, 13)).astype(bool)  # a width that is no multiple of 8
    _write_png(tmp_path / "b.png", bits, bits=1)
    assert np.array_equal(read_png(tmp_path / "b.png"), bits.astype(np.uint8))
    idx = rng.integers(0, 3, size=(5, 6))
    _write_png(tmp_path / "p.png", idx, ctype=3, palette=[[0, 0, 0], [255, 0, 0], [0, 255, 0]])
    assert np.array_equal(read_png(tmp_path / "p.png"), idx)
    rgba = rng.integers(0, 256, size=(4, 5, 4))
    _write_png(tmp_path / "c.png", rgba, ctype=6)
    assert np.array_equal(read_png(tmp_path / "c.png"), rgba)
    PIL = pytest.importorskip("PIL.Image")  # a file libpng-style encoders write (adaptive filters)
    PIL.fromarray(img16).save(tmp_path / "pil.png")
    assert np.array_equal(read_png(tmp_path / "pil.png"), img16)


def _sensor_capture(tmp_path, masks=True, mask_kind="png8"):
    """The box on a table as a depth camera writes it: 16-bit PNGs in millimetres (0 = invalid),
    8-bit mask PNGs (255 = the object), a cameras JSON without bounds."""
    import json

    m, imgs, msk, K, poses = _box_on_table_small()
    cams = {"intrinsics": K.tolist(), "plane": [0, 0, 1, 0], "images": []}
    for i, (d, mk, T) in enumerate(zip(imgs, msk, poses)):
        _write_png16(tmp_path / f"{i:04d}.png", np.round(d * 1000).astype(np.uint16), filters=(0, 1, 2, 3, 4))
        im = {"file": f"{i:04d}.png", "pose": T.tolist()}
        if masks:
            if mask_kind == "png1" and i % 2:
                _write_png(tmp_path / f"{i:04d}_mask.png", mk, bits=1)
            else:
                _write_png(tmp_path / f"{i:04d}_mask.png", mk.astype(np.uint8) * 255)
            im["mask"] = f"{i:04d}_mask.png"
        cams["images"].append(im)
    (tmp_path / "cams.json").write_text(json.dumps(cams))
    return m, cams


def _fuse(tmp_path, *extra):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "graspd", "fuse", str(tmp_path / "cams.json"), "-o",
                           str(tmp_path / "out.sdf"), "--mesh", str(tmp_path / "out.stl"), "--resolution", "64",
                           "--sdf-resolution", "64", *extra], capture_output=True, text=True)


def test_cli_fuse_sensor_files(tmp_path):
    m, cams = _sensor_capture(tmp_path, mask_kind="png1")
    r = _fuse(tmp_path, "--depth-scale", "1000")
    assert r.returncode == 0, r.stderr
    assert "masked" in r.stdout and "0.001 m per unit" in r.stdout
    fused = trimesh.load(tmp_path / "out.stl")
    assert fused.is_watertight and abs(fused.volume / m.volume - 1) < 0.08
    assert np.all(fused.extents < 0.2)  # bounds from the masked pixels: the table is not fused
    obj = graspd.Object.load(tmp_path / "out.sdf")
    assert obj.sdf(np.array([[0, 0, 0.06]]))[0][0] < -0.02
    # The same scale as metres per unit (the RealSense SDK's convention) gives the same file.
    r = _fuse(tmp_path, "--depth-scale", "0.001")
    assert r.returncode == 0, r.stderr
    assert np.array_equal(graspd.Object.load(tmp_path / "out.sdf").values, obj.values)


def test_cli_fuse_sensor_file_errors(tmp_path):
    import json

    _sensor_capture(tmp_path)
    for bad in ("0", "-1000", "nan", "mm"):
        r = _fuse(tmp_path, "--depth-scale", bad)
        assert r.returncode == 1 and "depth scale must be a positive number" in r.stderr, (bad, r.stderr)
    cams = json.loads((tmp_path / "cams.json").read_text())
    del cams["images"][3]["mask"]
    (tmp_path / "cams.json").write_text(json.dumps(cams))
    r = _fuse(tmp_path)
    assert r.returncode == 1 and "images 3 do not: give a mask for every image or for none" in r.stderr, r.stderr
    cams["images"][3]["mask"] = "small.png"
    _write_png(tmp_path / "small.png", np.ones((SH, SW - 1), np.uint8))
    (tmp_path / "cams.json").write_text(json.dumps(cams))
    r = _fuse(tmp_path)
    assert r.returncode == 1 and f"mask 'small.png' is {SW - 1} x {SH}, its depth image '0003.png' {SW} x {SH}" \
        in r.stderr, r.stderr
    _write_png(tmp_path / "0003.png", np.zeros((SH, SW, 3), np.uint8), ctype=2)  # a colour "depth" image
    r = _fuse(tmp_path)
    assert r.returncode == 1 and "a depth PNG must be greyscale" in r.stderr, r.stderr


def test_integer_depth_needs_a_scale(tmp_path):
    m, imgs, masks, K, poses = _box_on_table_small()
    mm = np.round(imgs * 1000).astype(np.uint16)  # what a RealSense or Azure Kinect frame holds
    with pytest.raises(graspd.GraspdError, match="give depth_scale"):
        D.fuse_field(mm, K, poses, resolution=32, masks=masks)
    a = D.fuse_field(mm, K, poses, resolution=32, masks=masks, depth_scale=1000)
    b = D.fuse_field(mm * 0.001, K, poses, resolution=32, masks=masks)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    with pytest.raises(graspd.GraspdError, match="depth scale must be a positive number"):
        D.fuse_field(mm, K, poses, resolution=32, masks=masks, depth_scale=-1)
    # The file readers: a 16-bit PNG in millimetres, an .npy of floats (metres), a mask PNG.
    _write_png16(tmp_path / "d.png", mm[0])
    assert np.array_equal(D.read_depth(tmp_path / "d.png", 1000), (mm[0] * 1e-3).astype(np.float32))
    assert np.array_equal(D.read_depth(tmp_path / "d.png", 0.001), D.read_depth(tmp_path / "d.png", 1000))
    np.save(tmp_path / "d.npy", imgs[0])
    assert np.array_equal(D.read_depth(tmp_path / "d.npy"), imgs[0])
    _write_png(tmp_path / "m.png", masks[0].astype(np.uint8) * 255)
    assert np.array_equal(D.read_mask(tmp_path / "m.png"), masks[0])
