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


@pytest.fixture
def plates_urdf(tmp_path):
    """tmp_path/plates.urdf: two 5 mm box plates, 5 x 5 cm, on a slide along x (0..2 cm,
    6 cm apart at 0); quick to load."""
    urdf = tmp_path / "plates.urdf"
    urdf.write_text(
        "<robot name='plates'>"
        "<link name='a'><collision><geometry><box size='0.005 0.05 0.05'/></geometry></collision></link>"
        "<link name='b'><collision><geometry><box size='0.005 0.05 0.05'/></geometry></collision></link>"
        "<joint name='slide' type='prismatic'><parent link='a'/><child link='b'/><origin xyz='-0.06 0 0'/>"
        "<axis xyz='1 0 0'/><limit lower='0' upper='0.02'/></joint></robot>")
    return urdf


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
