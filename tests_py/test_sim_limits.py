"""PyBullet's per-mesh limits in the PyBullet metrics (sim._fit_mesh): meshes within them pass
unchanged, an unwelded mesh over them is merged and simulated, one still over them is refused
with a GraspdError that names it."""

import numpy as np
import pybullet as p
import pytest

import graspd
from graspd import sim


def _soup(n_tri, seed=0):
    """n_tri triangles of a grid of 400 x 400 points, three vertices per triangle (as an STL loads)."""
    rng = np.random.default_rng(seed)
    ij = rng.integers(0, 399, size=(n_tri, 2))
    corners = np.stack([ij, ij + [1, 0], ij + [0, 1]], axis=1).astype(np.float64) * 1e-3  # (n, 3, 2)
    v = np.concatenate([corners, np.zeros(corners.shape[:2] + (1,))], axis=2).reshape(-1, 3)
    return v, np.arange(len(v), dtype=np.int32).reshape(-1, 3)


def test_mesh_within_limits_passes_unchanged():
    v, f = _soup(1000)
    v2, f2 = sim._fit_mesh(v, f, "x")
    assert np.array_equal(v2, v) and np.array_equal(f2, f)


def test_unwelded_mesh_over_the_limit_is_merged_and_accepted():
    v, f = _soup(60000)  # 180,000 vertices > 131,072, about 50,000 distinct
    assert len(v) > sim.MAX_MESH_VERTICES
    v2, f2 = sim._fit_mesh(v, f, "link 'palm' (mesh)")
    assert len(v2) <= sim.MAX_MESH_VERTICES and f2.shape == f.shape
    assert np.array_equal(v2[f2], v[f])  # the same triangles, corner by corner
    c = p.connect(p.DIRECT)
    try:
        s = p.createCollisionShape(p.GEOM_MESH, vertices=v2.tolist(), indices=f2.ravel().tolist(),
                                   flags=p.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=c)
        assert s >= 0
    finally:
        p.disconnect(c)


def test_mesh_still_over_the_limit_is_refused_by_name():
    rng = np.random.default_rng(1)
    v = rng.random((sim.MAX_MESH_VERTICES + 1, 3))  # distinct, 131,073 = 3 x 43,691
    f = np.arange(len(v), dtype=np.int32).reshape(-1, 3)
    with pytest.raises(graspd.GraspdError, match=r"link 'palm' \(mesh\) has 131073 distinct vertices"):
        sim._fit_mesh(v, f, "link 'palm' (mesh)")
