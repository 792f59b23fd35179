"""graspd.render: the numpy rasteriser (coverage, depth order), crease-aware normals, shading that
varies, shadows and ambient occlusion on the floor, translucency, several views, contact dots,
the PNG writer, and bad input."""

import zlib
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspd
from graspd import render
from graspd._raster import rasterize

DATA = Path(__file__).parent / "data"
FAST = dict(quality=0.4)


def read_png(path):
    """The (h, w, 3) pixels of an 8-bit RGB PNG with filter 0 rows (what write_png writes)."""
    b = Path(path).read_bytes()
    assert b[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = int.from_bytes(b[16:20], "big"), int.from_bytes(b[20:24], "big")
    i, idat = 8, b""
    while i < len(b):
        n, tag = int.from_bytes(b[i:i + 4], "big"), b[i + 4:i + 8]
        if tag == b"IDAT":
            idat += b[i + 8:i + 8 + n]
        i += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + 3 * w)
    assert np.all(raw[:, 0] == 0)
    return raw[:, 1:].reshape(h, w, 3)


def box(extents, at=(0, 0, 0)):
    m = trimesh.creation.box(extents=extents)
    return np.asarray(m.vertices) + np.asarray(at), np.asarray(m.faces)


def test_rasteriser_covers_a_triangle_and_interpolates_depth():
    xy = np.array([[[0.0, 0.0], [40.0, 0.0], [0.0, 40.0]]])
    fr = rasterize(xy, np.array([[1.0, 1.0, 3.0]]), 64, 64, perspective=False)
    assert abs(len(fr) - 41 * 42 / 2) <= 41  # the pixel centres of the half square, edges included
    assert np.allclose(fr.bary.sum(1), 1)
    row = fr.pix // 64
    assert np.allclose(fr.z, 1 + 2 * row / 40)  # z linear in y on this triangle
    fr2 = rasterize(xy + 100, np.ones((1, 3)), 64, 64)  # off screen: nothing
    assert len(fr2) == 0


def test_crease_aware_normals():
    v, f = box([1, 1, 1])
    n = render.corner_normals(v, f)
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    assert np.allclose(n, fn[:, None, :])  # a cube keeps its faces flat
    s = trimesh.creation.icosphere(3, 1.0)
    n = render.corner_normals(np.asarray(s.vertices), np.asarray(s.faces))
    radial = np.asarray(s.vertices)[np.asarray(s.faces)]
    assert np.min(np.einsum("ijk,ijk->ij", n, radial)) > 0.999  # a sphere is smooth


def test_shading_varies_and_the_floor_catches_shadows():
    v, f = box([0.04, 0.04, 0.04], at=(0, 0, 0.02))
    frame = ((0, 0, 0.02), 0.07)
    img = graspd.render_meshes([(v, f, (0.2, 0.4, 0.9, 1.0))], None, size=(120, 100), frame=frame, **FAST)
    img = img.astype(float)
    blue = (img[..., 2] > img[..., 0] + 40)
    assert 500 < blue.sum() < 120 * 100 / 2
    lum = img[blue].mean(1)
    assert lum.std() > 10  # the faces are lit differently
    # The floor catches the box's shadow and its ambient occlusion: without them it is lighter.
    unlit = graspd.render_meshes([(v, f, (0.2, 0.4, 0.9, 1.0))], None, size=(120, 100), frame=frame, shadows=False,
                                 ambient_occlusion=False).astype(float)
    floor = ~blue & (np.abs(img[..., 0] - img[..., 2]) < 12)
    darker = (unlit - img).mean(2)[floor]
    assert (darker > 25).sum() > 150 and np.median(darker) < 12  # a shadow, not a darker floor
    assert np.array_equal(unlit[:3, :3], img[:3, :3])  # the sky: the same
    bare = graspd.render_meshes([(v, f, (0.2, 0.4, 0.9, 1.0))], None, size=(120, 100), frame=frame, floor=False,
                                shadows=False, ambient_occlusion=False)
    assert abs(bare[-5:, :5].mean() - unlit[-5:, :5].mean()) > 6  # no floor: the grey below the horizon


def test_translucent_surfaces_show_what_is_behind():
    front = box([0.05, 0.05, 0.05], at=(0, 0, 0.025))
    d = np.array([1, -1.2, 0.8]) / np.linalg.norm([1, -1.2, 0.8])  # render_meshes' view_dir
    back = box([0.02, 0.02, 0.02], at=np.array([0, 0, 0.025]) - 0.06 * d)  # behind the big box
    size = (90, 80)

    def centre(alpha):
        img = graspd.render_meshes([(*front, (0.9, 0.2, 0.1, alpha)), (*back, (0.1, 0.3, 1.0, 1.0))], None, size,
                                   frame=((0, 0, 0.025), 0.06), floor=False, **FAST)
        return img[35:45, 40:50].astype(float).mean((0, 1))

    opaque, glass = centre(1.0), centre(0.35)
    assert opaque[0] > opaque[2] + 60  # red: the small blue box is hidden
    assert glass[2] > opaque[2] + 30 and glass[0] < opaque[0]  # blue shows through


def test_views_side_by_side_and_png(tmp_path):
    v, f = box([0.03, 0.05, 0.02])
    img = graspd.render_meshes([(v, f, (0.9, 0.5, 0.2, 1.0))], tmp_path / "sub" / "v.png", size=(60, 50), views=3,
                               **FAST)
    assert img.shape == (50, 180, 3)
    a, b = img[:, :60].astype(int), img[:, 60:120].astype(int)
    assert np.abs(a - b).mean() > 3  # a different side of a box that is not a cube
    assert np.array_equal(read_png(tmp_path / "sub" / "v.png"), img)
    two = graspd.render_meshes([(v, f, (0.9, 0.5, 0.2, 1.0))], None, size=(60, 50), views=[(1, 0, 0), (0, 0, 1)],
                               **FAST)
    assert two.shape == (50, 120, 3)


def test_bad_input_is_refused():
    v, f = box([0.03, 0.03, 0.03])
    with pytest.raises(graspd.GraspdError, match="nothing to render"):
        graspd.render_meshes([(v, f[:0], (1, 0, 0, 1))], None)
    with pytest.raises(graspd.GraspdError, match=r"meshes\[0\] needs"):
        graspd.render_meshes([(v[:, :2], f, (1, 0, 0, 1))], None)
    with pytest.raises(graspd.GraspdError, match="face index"):
        graspd.render_meshes([(v, f + 100, (1, 0, 0, 1))], None)
    with pytest.raises(graspd.GraspdError, match="views"):
        graspd.render_meshes([(v, f, (1, 0, 0, 1))], None, views=0)
    with pytest.raises(graspd.GraspdError, match="not \\(vertices, faces, rgba\\)"):
        graspd.render_meshes([v], None)


def test_contact_dots_mark_touching_and_penetrating_points():
    m = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    pts = np.array([[0.02, 0, 0], [0.0205, 0.01, 0], [0, 0, 0], [0.1, 0, 0]])  # on, near, deep inside, far
    dots = render._contact_dots(pts, m, 2e-3, 1e-3)
    assert [d[2] for d in dots] == [render.CONTACT_RGBA, render.PENETRATION_RGBA]
    ball = trimesh.creation.icosphere(subdivisions=1)  # any radius: the count
    assert len(dots[0][0]) == 2 * len(ball.vertices) and len(dots[1][0]) == len(ball.vertices)


def test_render_grasp_shows_hand_object_and_contacts(tmp_path):
    hand = graspd.Hand.from_urdf(str(DATA / "three_finger_hand.urdf"), n_points=400)
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    # The palm (faces +x, 2 cm thick) pressed 1 mm into the box's -x face.
    g = graspd.Grasp([-0.029, 0, -0.02], [0, 0, 0, 1], {}, id="touch")
    view = dict(size=(140, 120), views=2, view_dir=(1, -0.3, 0.4), contact_radius=0.0025)  # through the box; the back
    img = graspd.render_grasp(hand, obj, g, tmp_path / "g.png", **view, **FAST)
    assert img.shape == (120, 280, 3) and (tmp_path / "g.png").stat().st_size > 1000
    f = img.astype(int)
    orange = (f[..., 0] > f[..., 2] + 60)
    grey = (np.abs(f[..., 0] - f[..., 2]) < 25) & (f[..., 0] < 200)
    assert orange.sum() > 100 and grey.sum() > 300
    plain = graspd.render_grasp(hand, obj, g, None, contacts=False, **view, **FAST).astype(int)
    bluer = (f[..., 2] - f[..., 0]) - (plain[..., 2] - plain[..., 0]) > 40
    assert bluer[:, :140].sum() > 15  # the dots, seen through the box
    assert bluer[:, 140:].sum() < bluer[:, :140].sum() / 4  # from behind the palm hides them
