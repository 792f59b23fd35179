"""graspd.Object: SDF accuracy (analytic and an independent exact reference), queries,
the sdf_adj adjoint against finite differences, save/load, bad input."""

import numpy as np
import pytest
import trimesh

import graspd
from conftest import central_fd, rel_err


def test_box_grid_matches_analytic():
    size = np.array([0.08, 0.05, 0.03])
    obj = graspd.Object.from_mesh(trimesh.creation.box(extents=size), resolution=64, padding=0.01)
    v = obj.values
    k, j, i = np.meshgrid(*(np.arange(n) for n in obj.dims[::-1]), indexing="ij")
    p = obj.origin + obj.spacing * np.stack([i, j, k], -1)
    q = np.abs(p) - size / 2
    exact = np.linalg.norm(np.maximum(q, 0), axis=-1) + np.minimum(q.max(-1), 0)
    band = np.abs(exact) <= 2 * obj.spacing
    assert np.max(np.abs(v[band] - exact[band])) < 1e-7
    assert np.max(np.abs(v - exact)) <= np.sqrt(3) * obj.spacing
    assert np.all(np.sign(v[np.abs(exact) > 1e-9]) == np.sign(exact[np.abs(exact) > 1e-9]))


def test_a_shell_written_twice_is_one_shell():
    """A box whose every triangle appears twice, with vertices of its own and the second copy
    wound the other way and rotated (as an exporter writing per-face attributes can leave it;
    pybullet_data's toys/cube.obj is one): every line crosses it an even number of times and
    nothing would be inside, so the sign is voted again with each distinct triangle once, and
    the grid is the box's: the same signs, distances to 1e-12 m (the copy's corners come in
    another order, so the closest-point arithmetic rounds differently). Before, the mesh was
    refused as enclosing no volume."""
    box = trimesh.creation.box(extents=[0.06, 0.04, 0.03])
    n = len(box.vertices)
    faces = np.vstack([box.faces, box.faces[:, [1, 0, 2]][:, [1, 2, 0]] + n])
    twice = trimesh.Trimesh(np.vstack([box.vertices, box.vertices]), faces, process=False)
    a = graspd.Object.from_mesh(box, resolution=32)
    b = graspd.Object.from_mesh(twice, resolution=32)
    np.testing.assert_allclose(b.values, a.values, rtol=0, atol=1e-12)
    nonzero = np.abs(a.values) > 1e-9
    assert np.array_equal(np.sign(a.values[nonzero]), np.sign(b.values[nonzero]))
    assert a.values.min() < -0.01


def test_two_closed_parts_sharing_a_face_stay_right():
    """Two closed boxes that touch along a face, each written whole (the shared wall's triangles
    twice, the same corners):
    every line crosses an even number of times, so the repeats are kept (removing them would
    make a third of the lines odd); both boxes are inside, the world around them outside."""
    a = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    bv = a.vertices * [-1, 1, 1] + [0.04, 0, 0]  # a mirrored about x = 0.02: the shared wall's triangles coincide
    both = trimesh.Trimesh(np.vstack([a.vertices, bv]), np.vstack([a.faces, a.faces[:, ::-1] + len(a.vertices)]),
                           process=False)
    obj = graspd.Object.from_mesh(both, resolution=48)
    assert obj.unreliable_line_fraction == 0
    d = obj.sdf([[0, 0, 0], [0.04, 0, 0], [0.014, 0.01, 0.005], [0.02, 0.03, 0], [-0.03, 0, 0]])[0]
    assert np.all(d[:3] < -0.004) and np.all(d[3:] > 0.005), d


def brute_force_distance(mesh, points, chunk=200):
    """Exact unsigned distance: trimesh's closest point on every triangle, for every point."""
    from trimesh.triangles import closest_point

    tri = mesh.triangles
    out = np.empty(len(points))
    for s in range(0, len(points), chunk):
        p = points[s:s + chunk]
        t = np.tile(tri, (len(p), 1, 1))
        q = np.repeat(p, len(tri), axis=0)
        d = np.linalg.norm(closest_point(t, q) - q, axis=1).reshape(len(p), len(tri))
        out[s:s + chunk] = d.min(axis=1)
    return out


def test_real_mesh_against_exact_reference(mug):
    """Band nodes of the pybullet_data mug against a brute-force exact distance (trimesh's
    point-triangle routine over all triangles; its rtree-based closest_point can miss)."""
    v = mug.values
    k, j, i = np.nonzero(np.abs(v) < 1.5 * mug.spacing)
    rng = np.random.default_rng(0)
    pick = rng.choice(len(i), 1500, replace=False)
    p = mug.origin + mug.spacing * np.stack([i[pick], j[pick], k[pick]], -1)
    mesh = mug.mesh
    dist = brute_force_distance(mesh, p)
    err = np.abs(np.abs(v[k[pick], j[pick], i[pick]]) - dist)
    assert err.max() < 1e-6, err.max()
    # Far from the surface the distance is never below the truth, and within sqrt(3) h.
    far = rng.choice(np.flatnonzero(np.abs(v.ravel()) > 3 * mug.spacing), 300, replace=False)
    kk, jj, ii = np.unravel_index(far, v.shape)
    pf = mug.origin + mug.spacing * np.stack([ii, jj, kk], -1)
    df = brute_force_distance(mesh, pf)
    diff = np.abs(v[kk, jj, ii]) - df
    assert diff.min() > -1e-6 and diff.max() <= np.sqrt(3) * mug.spacing


def test_sign_on_watertight_real_mesh():
    """Signs of a watertight pybullet_data mesh agree with trimesh's containment test."""
    path = graspd.assets.pybullet_data_path("duck.obj")
    obj = graspd.Object.from_mesh(path, resolution=64, scale=0.05)
    mesh = obj.mesh
    assert mesh.is_watertight
    rng = np.random.default_rng(1)
    p = rng.uniform(obj.bbox_min, obj.bbox_max, size=(4000, 3))
    phi, _ = obj.sdf(p)
    keep = np.abs(phi) > 2 * obj.spacing
    agree = (phi[keep] < 0) == mesh.contains(p[keep])
    assert agree.mean() > 0.995, agree.mean()


def test_query_outside_grid_adds_distance(sphere_obj):
    p = np.array([[0.5, 0.0, 0.0], [0.0, -0.3, 0.4]])
    phi, grad = sphere_obj.sdf(p)
    np.testing.assert_allclose(phi, np.linalg.norm(p, axis=1) - 0.05, atol=2 * sphere_obj.spacing)
    np.testing.assert_allclose(np.linalg.norm(grad, axis=1), 1.0, atol=1e-2)
    phi_r, _ = sphere_obj.sdf(p, r=0.02)
    np.testing.assert_allclose(phi_r, phi - 0.02)


def test_sdf_adj_matches_finite_differences(sphere_obj):
    rng = np.random.default_rng(2)
    p = rng.uniform(-0.09, 0.09, size=(50, 3))
    a = rng.normal(size=50)
    w = rng.normal(size=(50, 3))

    def L(x):
        phi, grad = sphere_obj.sdf(x.reshape(-1, 3))
        return float(a @ phi + np.sum(w * grad))

    an = sphere_obj.sdf_adj(p, a, w)
    fd = central_fd(L, p.ravel(), 1e-7).reshape(-1, 3)
    assert rel_err(an, fd) < 1e-6


def test_save_load_roundtrip(tmp_path, sphere_obj):
    path = tmp_path / "sphere.sdf"
    sphere_obj.save(path)
    loaded = graspd.Object.load(path)
    assert loaded.dims == sphere_obj.dims
    np.testing.assert_array_equal(loaded.values, sphere_obj.values)
    p = np.random.default_rng(3).uniform(-0.1, 0.1, (20, 3))
    np.testing.assert_array_equal(loaded.sdf(p)[0], sphere_obj.sdf(p)[0])


def test_results_stay_in_the_mesh_frame():
    """No silent recentring: a shifted mesh gives a shifted field."""
    box = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    shifted = box.copy()
    shifted.apply_translation([1.0, -2.0, 0.5])
    a = graspd.Object.from_mesh(box, resolution=32)
    b = graspd.Object.from_mesh(shifted, resolution=32)
    np.testing.assert_allclose(b.bbox_min, [0.98, -2.02, 0.48])
    p = np.array([[0.01, 0.005, 0.0]])
    np.testing.assert_allclose(b.sdf(p + [1.0, -2.0, 0.5])[0], a.sdf(p)[0], atol=1e-6)
    # scale multiplies the mesh coordinates
    c = graspd.Object.from_mesh(box, scale=2.0, resolution=32)
    np.testing.assert_allclose(c.bbox_max, [0.04, 0.04, 0.04])


def test_bad_inputs_raise_clear_errors(tmp_path, sphere_obj):
    with pytest.raises(graspd.GraspdError, match="cannot open mesh file"):
        graspd.Object.from_mesh(tmp_path / "missing.obj")
    empty = tmp_path / "empty.obj"
    empty.write_text("# nothing\n")
    with pytest.raises(graspd.GraspdError):
        graspd.Object.from_mesh(empty)
    with pytest.raises(graspd.GraspdError, match="degenerate"):
        graspd.Object.from_mesh(trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]], process=False))
    with pytest.raises(graspd.GraspdError, match="encloses no volume"):
        graspd.Object.from_mesh(trimesh.Trimesh([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]], [[0, 1, 2]], process=False))
    with pytest.raises(graspd.GraspdError, match="not finite") as e:
        sphere_obj.sdf([[0.0, np.nan, 0.0]])
    assert e.value.status == "NON_FINITE"
    with pytest.raises(graspd.GraspdError, match=r"expected shape \(n, 3\)"):
        sphere_obj.sdf(np.zeros((4, 2)))
    with pytest.raises(graspd.GraspdError, match="not a graspd grid file"):
        bad = tmp_path / "bad.sdf"
        bad.write_bytes(b"hello world, not a grid")
        graspd.Object.load(bad)
    with pytest.raises(graspd.GraspdError, match="cannot open grid file"):
        graspd.Object.load(tmp_path / "nope.sdf")
