"""Contact forces through the Python API: laws, adjoints (contact_forces_adj,
wrench_adj, the fused Hand.contact_adj) against finite differences."""

import numpy as np
import pytest

import graspd
from conftest import central_fd, rel_err


def test_forces_and_leak(sphere_obj):
    p = np.array([[0.0, 0.0, 0.049], [0.0, 0.0, 0.07]])
    f, phi = graspd.contact_forces(sphere_obj, p)
    assert phi[0] < 0 < phi[1]
    np.testing.assert_allclose(np.linalg.norm(f[0]), -1e6 * phi[0], rtol=1e-9)
    assert np.all(f[1] == 0)
    # The leak: zero force outside, yet a gradient alpha * k_n * grad phi.
    params = graspd.ContactParams(alpha=0.1)
    ap, _ = graspd.contact_forces_adj(sphere_obj, p[1:], np.array([[0.0, 0.0, -1.0]]), params=params)
    assert ap[0, 2] < 0 and abs(ap[0, 2]) == pytest.approx(0.1 * 1e6, rel=2e-2)


def test_contact_forces_adj_exact(sphere_obj):
    rng = np.random.default_rng(8)
    n = 40
    dirs = rng.normal(size=(n, 3))
    p = dirs / np.linalg.norm(dirs, axis=1, keepdims=True) * rng.uniform(0.046, 0.0495, (n, 1))
    v = rng.normal(size=(n, 3)) * np.where(np.arange(n) % 2 == 0, 1e-6, 0.3)[:, None]
    w = rng.normal(size=(n, 3))
    params = graspd.ContactParams(alpha=0.0)
    ap, av = graspd.contact_forces_adj(sphere_obj, p, w, velocities=v, params=params)

    def L(x):
        f, _ = graspd.contact_forces(sphere_obj, x[: 3 * n].reshape(n, 3), x[3 * n:].reshape(n, 3), params)
        return float(np.sum(w * f))

    fd = central_fd(L, np.concatenate([p.ravel(), v.ravel()]), 1e-9)
    assert rel_err(np.concatenate([ap.ravel(), av.ravel()]), fd) < 1e-6


def test_wrench_adj():
    rng = np.random.default_rng(9)
    p, f, c, w = rng.normal(size=(20, 3)), rng.normal(size=(20, 3)), rng.normal(size=3), rng.normal(size=6)
    ap, af = graspd.wrench_adj(p, f, w, center=c)
    fd = central_fd(lambda x: float(w @ graspd.wrench(x[:60].reshape(20, 3), x[60:].reshape(20, 3), c)),
                    np.concatenate([p.ravel(), f.ravel()]), 1e-6)
    assert rel_err(np.concatenate([ap.ravel(), af.ravel()]), fd) < 1e-8
    np.testing.assert_allclose(graspd.wrench(p, f, c)[:3], f.sum(0))


def test_hand_contact_adj_composition(allegro, mug):
    """points -> forces -> wrench through FK, against finite differences (alpha = 0)."""
    rng = np.random.default_rng(10)
    params = graspd.ContactParams(alpha=0.0, r=0.01)
    base0 = np.array([0.0, 0.02, 0.27, 0.0, 1.0, 0.0, 0.0])
    q = allegro.lower + 0.45 * (allegro.upper - allegro.lower)
    phi, _ = mug.sdf(allegro.points_world(base0, q))
    base0[2] -= phi.min() - params.r + 0.003  # about 3 mm into the r level set
    twist = np.array([0.01, -0.02, -0.1, 0.3, -0.1, 0.2])
    tested = 0
    for trial in range(6):
        base = base0 + np.concatenate([rng.uniform(-1e-3, 1e-3, 3), rng.uniform(-0.02, 0.02, 4)])
        res = allegro.contact(mug, base, q, twist=twist, params=params)
        if (res["phi"] < 0).sum() < 5 or np.min(np.abs(res["phi"])) < 1e-7:
            continue
        wf, ww = rng.normal(size=(allegro.num_points, 3)), rng.normal(size=6)
        ab, aq, f = allegro.contact_adj(mug, base, q, adj_forces=wf, adj_wrench=ww, twist=twist, params=params)
        np.testing.assert_array_equal(f, res["forces"])

        def L(x):
            r = allegro.contact(mug, x[:7], x[7:], twist=twist, params=params)
            return float(np.sum(wf * r["forces"]) + ww @ r["wrench"])

        fd = central_fd(L, np.concatenate([base, q]), 1e-9)
        err = rel_err(np.concatenate([ab, aq]), fd)
        assert err < 1e-6, err
        tested += 1
    assert tested >= 3


def test_batched_contact_matches_single(allegro, mug):
    rng = np.random.default_rng(11)
    bases = np.tile([0.0, 0.02, 0.2, 0.0, 1.0, 0.0, 0.0], (4, 1)) + rng.uniform(-0.01, 0.01, (4, 7))
    qs = rng.uniform(allegro.lower, allegro.upper, (4, 16))
    params = graspd.ContactParams(r=0.05)
    batch = allegro.contact(mug, bases, qs, params=params)
    ab, aq, _ = allegro.contact_adj(mug, bases, qs, adj_wrench=np.ones((4, 6)), params=params)
    for b in range(4):
        single = allegro.contact(mug, bases[b], qs[b], params=params)
        np.testing.assert_array_equal(single["forces"], batch["forces"][b])
        sb, sq, _ = allegro.contact_adj(mug, bases[b], qs[b], adj_wrench=np.ones(6), params=params)
        np.testing.assert_array_equal(sq, aq[b])


def test_contact_errors(allegro, mug):
    with pytest.raises(graspd.GraspdError, match="alpha must be in"):
        allegro.contact(mug, [0, 0, 0, 0, 0, 0, 1], allegro.neutral(), params=graspd.ContactParams(alpha=3))
    with pytest.raises(graspd.GraspdError, match="expected a graspd.Object"):
        allegro.contact("mug", [0, 0, 0, 0, 0, 0, 1], allegro.neutral())
    with pytest.raises(graspd.GraspdError, match="twist"):
        allegro.contact(mug, [0, 0, 0, 0, 0, 0, 1], allegro.neutral(), twist=[0, 0, np.inf, 0, 0, 0])


def test_mass_properties_and_grasp_metric_adj(allegro, mug):
    import trimesh

    box = graspd.Object.from_mesh(trimesh.creation.box(extents=[0.06, 0.06, 0.12]), resolution=48)
    mp = box.mass_properties(500.0)
    assert mp["mass"] == pytest.approx(500 * 0.06 * 0.06 * 0.12, rel=1e-12)
    np.testing.assert_allclose(np.diag(mp["inertia"]), mp["mass"] / 12 * np.array([0.06**2 + 0.12**2] * 2 + [2 * 0.06**2]),
                               rtol=1e-10)
    inward = trimesh.creation.box(extents=[0.06, 0.06, 0.12])
    inward.faces = inward.faces[:, ::-1]
    flipped = graspd.Object.from_mesh(inward, resolution=32)  # the grid does not care about winding
    with pytest.raises(graspd.GraspdError, match="no positive volume"):
        flipped.mass_properties()
    sim = graspd.SimParams.from_object(box, mass=0.1, gravity=(0, 0, -9.8))
    assert sim.mass == pytest.approx(0.1)
    params = graspd.ContactParams(alpha=0.0, r=0.004)
    q = allegro.lower + 0.45 * (allegro.upper - allegro.lower)
    base0 = np.array([0.0, 0.0, 0.2, 0.0, 1.0, 0.0, 0.0])
    phi, _ = box.sdf(allegro.points_world(base0, q))
    base0[2] -= phi.min() - params.r + 0.002
    L, per = allegro.grasp_metric(box, base0, q, sim, params=params, per_sim=True)
    assert per.shape == (3,) and L == pytest.approx(per.mean())
    ab, aq = allegro.grasp_metric_adj(box, base0, q, sim, params=params)
    fd = central_fd(lambda x: allegro.grasp_metric(box, x[:7], x[7:], sim, params=params), np.concatenate([base0, q]),
                    1e-9)
    assert rel_err(np.concatenate([ab, aq]), fd) < 1e-6
    # Without contact the object keeps its initial speed (plus gravity over one step).
    far = base0 + np.array([0, 0, 0.5, 0, 0, 0, 0])
    L_far, per_far = allegro.grasp_metric(box, far, q, sim, per_sim=True)
    v = np.array([0.01, 0.01, 0.01 - 9.8e-5])
    assert per_far[1] == pytest.approx(np.linalg.norm(v), rel=1e-9)
