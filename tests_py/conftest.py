import numpy as np
import pytest
import trimesh

import graspd


@pytest.fixture(scope="session")
def allegro():
    return graspd.Hand.from_urdf(graspd.assets.allegro_right_hand_urdf(), n_points=3000)


@pytest.fixture(scope="session")
def sphere_obj():
    return graspd.Object.from_mesh(trimesh.creation.icosphere(subdivisions=4, radius=0.05), resolution=64)


@pytest.fixture(scope="session")
def mug():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return graspd.Object.from_mesh(graspd.assets.pybullet_data_path("objects/mug.obj"), resolution=128)


def random_base(rng):
    return np.concatenate([rng.uniform(-0.2, 0.2, 3), rng.normal(size=4)])


def central_fd(f, x, eps):
    x = np.array(x, dtype=np.float64)
    g = np.zeros_like(x)
    for i in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp.flat[i] += eps
        xm.flat[i] -= eps
        g.flat[i] = (f(xp) - f(xm)) / (2 * eps)
    return g


def rel_err(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-12))
