"""graspd.Hand: kinematics against Pinocchio, contact points, adjoints through the
Python API against finite differences, and bad input."""

import os

import numpy as np
import pinocchio as pin
import pytest

import graspd
from conftest import central_fd, random_base, rel_err


def pose_matrix(base):
    T = np.eye(4)
    q = np.asarray(base[3:]) / np.linalg.norm(base[3:])
    T[:3, :3] = pin.Quaternion(q[3], q[0], q[1], q[2]).toRotationMatrix()
    T[:3, 3] = base[:3]
    return T


def pin_config(model, hand, q):
    """Pinocchio q vector from our dof values, mimic joints set from their drivers."""
    qp = pin.neutral(model)
    values = {}
    for j in hand.joints:
        if j["dof"] >= 0:
            values[j["name"]] = j["multiplier"] * q[j["dof"]] + j["offset"]
    for name, v in values.items():
        if not model.existJointName(name):
            continue
        jid = model.getJointId(name)
        iq, nq = model.idx_qs[jid], model.nqs[jid]
        if nq == 1:
            qp[iq] = v
        else:  # continuous: (cos, sin)
            qp[iq], qp[iq + 1] = np.cos(v), np.sin(v)
    return qp


def check_against_pinocchio(urdf, hand, n_configs=100, seed=0):
    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    rng = np.random.default_rng(seed)
    root = hand.link_names[0]
    worst = 0.0
    lo = np.where(np.isfinite(hand.lower), hand.lower, -np.pi)
    hi = np.where(np.isfinite(hand.upper), hand.upper, np.pi)
    for _ in range(n_configs):
        q = rng.uniform(lo, hi)
        base = random_base(rng)
        ours = hand.link_poses(base, q)
        pin.framesForwardKinematics(model, data, pin_config(model, hand, q))
        T_root_inv = np.linalg.inv(data.oMf[model.getFrameId(root)].homogeneous)
        T_base = pose_matrix(base)
        for name, T in ours.items():
            ref = T_base @ T_root_inv @ data.oMf[model.getFrameId(name)].homogeneous
            worst = max(worst, float(np.max(np.abs(ref - T))))
    return worst


def test_allegro_matches_pinocchio(allegro):
    assert allegro.num_dofs == 16 and len(allegro.joint_names) == 16
    worst = check_against_pinocchio(allegro.urdf, allegro, 100)
    print(f"Allegro: max |T - T_pinocchio| = {worst:.2e}")
    assert worst < 1e-10


def robot_urdf(rel):
    share = graspd.assets.example_robot_data_share()
    return os.path.join(share, "example-robot-data", "robots", rel)


def test_panda_hand_cut_from_arm_with_mimic_matches_pinocchio():
    urdf = robot_urdf("panda_description/urdf/panda.urdf")
    hand = graspd.Hand.from_urdf(urdf, base_link="panda_hand", n_points=500, geometry="visual")
    assert hand.link_names[0] == "panda_hand"
    assert hand.joint_names == ["panda_finger_joint1"]
    assert any(j["mimic"] for j in hand.joints)
    worst = check_against_pinocchio(urdf, hand, 100, seed=1)
    print(f"Panda hand (base_link, mimic): max error {worst:.2e}")
    assert worst < 1e-10
    # The whole arm too.
    arm = graspd.Hand.from_urdf(urdf, n_points=0)
    assert arm.num_dofs == 8
    assert check_against_pinocchio(urdf, arm, 20, seed=2) < 1e-10


def test_contact_points(allegro):
    pts, links = allegro.contact_points, allegro.contact_links
    assert pts.shape == (3000, 3) and links.shape == (3000,)
    assert set(np.unique(links)) == set(range(allegro.num_links)) - {i for i in range(allegro.num_links)
                                                                      if len(allegro.link_mesh(i)[1]) == 0}
    np.testing.assert_allclose(np.linalg.norm(allegro.contact_normals, axis=1), 1.0, atol=1e-12)
    again = graspd.Hand.from_urdf(allegro.urdf, n_points=3000)
    np.testing.assert_array_equal(again.contact_points, pts)
    other = graspd.Hand.from_urdf(allegro.urdf, n_points=3000, seed=1)
    assert not np.array_equal(other.contact_points, pts)
    # Even spread: nearest-neighbour spacing varies little (farthest-point selection).
    from scipy.spatial import cKDTree

    world = allegro.points_world([0, 0, 0, 0, 0, 0, 1], allegro.neutral())
    d, _ = cKDTree(world).query(world, k=2)
    assert d[:, 1].max() < 3 * np.median(d[:, 1])


def test_points_world_adj(allegro):
    rng = np.random.default_rng(4)
    base, q = random_base(rng), rng.uniform(allegro.lower, allegro.upper)
    wp, wn = rng.normal(size=(3000, 3)), rng.normal(size=(3000, 3))

    def L(x):
        p, n = allegro.points_world(x[:7], x[7:], normals=True)
        return float(np.sum(wp * p) + np.sum(wn * n))

    ab, aq = allegro.points_world_adj(base, q, wp, wn)
    fd = central_fd(L, np.concatenate([base, q]), 1e-6)
    assert rel_err(np.concatenate([ab, aq]), fd) < 1e-6


def test_link_poses_adj(allegro):
    rng = np.random.default_rng(5)
    base, q = random_base(rng), rng.uniform(allegro.lower, allegro.upper)
    G = rng.normal(size=(allegro.num_links, 4, 4))
    ab, aq = allegro.link_poses_adj(base, q, G)
    fd = central_fd(lambda x: float(np.sum(G * allegro.link_poses_batch(x[:7], x[7:]))), np.concatenate([base, q]),
                    1e-6)
    assert rel_err(np.concatenate([ab, aq]), fd) < 1e-6


def test_batched_equals_single(allegro):
    rng = np.random.default_rng(6)
    bases = np.stack([random_base(rng) for _ in range(5)])
    qs = rng.uniform(allegro.lower, allegro.upper, size=(5, 16))
    T = allegro.link_poses_batch(bases, qs)
    for b in range(5):
        np.testing.assert_array_equal(T[b], allegro.link_poses_batch(bases[b], qs[b]))


def test_self_collision_adj(allegro):
    rng = np.random.default_rng(7)
    base = random_base(rng)
    q = allegro.lower + 0.9 * (allegro.upper - allegro.lower)  # curled into the palm
    assert allegro.self_collision(base, q, k_n=1e3) > 0
    # At the rest pose only the thumb's link_13.0 overlaps the palm box (5.6 mm; kept as a pair
    # because it parts with the thumb turned out, docs/kinematics.md); without that pair, none.
    assert allegro.self_collision(base, allegro.neutral(), k_n=1e3) > 0
    assert ("palm_link", "link_13.0") in allegro.self_collision_pairs
    rest = graspd.Hand.from_urdf(graspd.assets.allegro_right_hand_urdf(), n_points=3000,
                                 remove_collision_pairs=[("link_13.0", "palm_link")])
    assert len(rest.self_collision_pairs) == len(allegro.self_collision_pairs) - 1
    assert rest.self_collision(base, allegro.neutral(), k_n=1e3) == 0
    ab, aq = allegro.self_collision_adj(base, q, k_n=1e3)
    fd = central_fd(lambda x: allegro.self_collision(x[:7], x[7:], k_n=1e3), np.concatenate([base, q]), 1e-8)
    assert rel_err(np.concatenate([ab, aq]), fd) < 1e-5


def test_mesh_export(allegro, tmp_path):
    m = allegro.mesh([0, 0, 0, 0, 0, 0, 1], allegro.neutral())
    assert len(m.faces) > 0
    m.export(tmp_path / "hand.obj")
    assert (tmp_path / "hand.obj").stat().st_size > 0


def test_bad_inputs(allegro, tmp_path):
    with pytest.raises(graspd.GraspdError, match="cannot open URDF file"):
        graspd.Hand.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(graspd.GraspdError, match="malformed XML") as e:
        graspd.Hand.from_urdf(bad)
    assert e.value.status == "PARSE"
    with pytest.raises(graspd.GraspdError, match="base_link 'nope' is not a link"):
        graspd.Hand.from_urdf(allegro.urdf, base_link="nope")
    with pytest.raises(graspd.GraspdError, match="which does not exist"):
        graspd.Hand.from_urdf_string("<robot name='x'><link name='a'/><joint name='j' type='fixed'>"
                                     "<parent link='a'/><child link='b'/></joint></robot>")
    with pytest.raises(graspd.GraspdError, match="cycle"):
        graspd.Hand.from_urdf_string("<robot name='x'><link name='a'/><link name='b'/>"
                                     "<joint name='j1' type='fixed'><parent link='a'/><child link='b'/></joint>"
                                     "<joint name='j2' type='fixed'><parent link='b'/><child link='a'/></joint></robot>")
    with pytest.raises(graspd.GraspdError, match="not finite"):
        allegro.link_poses([0, 0, np.nan, 0, 0, 0, 1], allegro.neutral())
    with pytest.raises(graspd.GraspdError, match=r"q: expected shape"):
        allegro.link_poses([0, 0, 0, 0, 0, 0, 1], np.zeros(15))
    with pytest.raises(graspd.GraspdError, match=r"base_pose: expected shape"):
        allegro.link_poses([0, 0, 0, 1], allegro.neutral())
    with pytest.raises(graspd.GraspdError, match="quaternion .* is zero"):
        allegro.link_poses([0, 0, 0, 0, 0, 0, 0], allegro.neutral())
    with pytest.raises(graspd.GraspdError, match=r"adj_points: expected shape \(1, 3000, 3\)"):
        allegro.points_world_adj([0, 0, 0, 0, 0, 0, 1], allegro.neutral(), np.zeros((10, 3)))
    with pytest.raises(graspd.GraspdError, match="unknown joint 'thumb'"):
        allegro.q_from_dict({"thumb": 0.3})
    with pytest.raises(graspd.GraspdError, match="geometry must be"):
        graspd.Hand.from_urdf(allegro.urdf, geometry="shiny")


def test_link_shapes_name_the_urdf_geometry_behind_each_link_mesh(allegro):
    import xml.etree.ElementTree as ET

    # Independent reading of the Allegro URDF: every link's collision elements, in order.
    root = ET.parse(allegro.urdf).getroot()
    expected = {}
    for link in root.findall("link"):
        expected[link.get("name")] = [next(iter(c.find("geometry"))) for c in link.findall("collision")]
    kinds = {"box": 0, "sphere": 0}
    for i, name in enumerate(allegro.link_names):
        v, f = allegro.link_mesh(i)
        shapes = allegro.link_shapes(i)
        assert [s["type"] for s in shapes] == [g.tag for g in expected[name]]
        if shapes:  # the elements tile the link's mesh, in order
            assert shapes[0]["faces"].start == 0 and shapes[-1]["faces"].stop == len(f)
            assert shapes[-1]["vertices"].stop == len(v)
        for s, g in zip(shapes, expected[name]):
            kinds[s["type"]] += 1
            local = v[s["vertices"]] - s["pose"][:3, 3]
            local = local @ s["pose"][:3, :3]  # in the geometry frame
            if s["type"] == "box":
                size = np.array([float(x) for x in g.get("size").split()])
                np.testing.assert_allclose(s["size"], size, rtol=0, atol=1e-15)
                np.testing.assert_allclose(np.abs(local).max(axis=0), size / 2, rtol=0, atol=1e-12)
            elif s["type"] == "sphere":
                assert s["radius"] == float(g.get("radius"))
                np.testing.assert_allclose(np.linalg.norm(local, axis=1), s["radius"], rtol=1e-12)
            sub = f[s["faces"]]
            assert sub.min() >= s["vertices"].start and sub.max() < s["vertices"].stop
    assert kinds["box"] > 0 and kinds["sphere"] == 4  # 4 fingertips


def test_link_shapes_of_a_link_with_several_elements():
    xml = """<robot name='r'><link name='a'>
      <collision><origin xyz='0.1 0 0' rpy='0 0 1.5707963267948966'/><geometry><box size='0.01 0.02 0.03'/></geometry></collision>
      <collision><origin xyz='0 0.2 0'/><geometry><sphere radius='0.05'/></geometry></collision>
      <collision><geometry><cylinder radius='0.02' length='0.1'/></geometry></collision>
    </link></robot>"""
    h = graspd.Hand.from_urdf_string(xml, n_points=10)
    v, f = h.link_mesh(0)
    s = h.link_shapes(0)
    assert [x["type"] for x in s] == ["box", "sphere", "cylinder"]
    assert s[0]["faces"] == slice(0, 12) and s[1]["faces"].start == 12 and s[2]["faces"].stop == len(f)
    np.testing.assert_allclose(s[0]["pose"][:3, 3], [0.1, 0, 0])
    np.testing.assert_allclose(s[0]["pose"][:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(v[s[1]["vertices"]] - [0, 0.2, 0], axis=1), 0.05, rtol=1e-12)
    assert s[2]["radius"] == 0.02 and s[2]["length"] == 0.1
    with pytest.raises(graspd.GraspdError, match="out of range"):
        h.link_shapes(5)
    # Through the C ABI: an output array shorter than the count is refused, not overrun.
    import ctypes

    from graspd import _capi

    n = ctypes.c_int64(2)
    two = (_capi.LinkShapeC * 2)()
    with pytest.raises(graspd.GraspdError, match="shapes holds 2 entries, link 0 has 3"):
        _capi.call(_capi.lib.graspd_hand_link_shapes, h._handle, 0, two, ctypes.byref(n))
    assert n.value == 2


def test_a_link_without_collision_geometry_uses_its_visual_geometry():
    xml = """<robot name='r'>
      <link name='both'>
        <visual><geometry><sphere radius='0.05'/></geometry></visual>
        <collision><geometry><box size='0.02 0.03 0.04'/></geometry></collision>
      </link>
      <link name='visual_only'>
        <visual><origin xyz='0 0 0.01'/><geometry><cylinder radius='0.01' length='0.06'/></geometry></visual>
        <visual><geometry><box size='0.01 0.01 0.01'/></geometry></visual>
      </link>
      <link name='bare'/>
      <joint name='j' type='revolute'><parent link='both'/><child link='visual_only'/><origin xyz='0 0 0.1'/>
        <axis xyz='1 0 0'/><limit lower='-1' upper='1'/></joint>
      <joint name='k' type='fixed'><parent link='both'/><child link='bare'/></joint>
    </robot>"""
    h = graspd.Hand.from_urdf_string(xml, n_points=400)
    both, vis, bare = (h.link_names.index(n) for n in ("both", "visual_only", "bare"))
    assert [s["type"] for s in h.link_shapes(both)] == ["box"]  # collision wins where there is one
    assert [s["type"] for s in h.link_shapes(vis)] == ["cylinder", "box"]  # else the visual elements
    np.testing.assert_allclose(h.link_shapes(vis)[0]["pose"][:3, 3], [0, 0, 0.01])
    assert h.link_shapes(bare) == [] and len(h.link_mesh(bare)[1]) == 0
    np.testing.assert_allclose(np.abs(h.link_mesh(both)[0]).max(axis=0), [0.01, 0.015, 0.02], rtol=1e-12)
    # Contact points land on both links' geometry.
    assert set(np.unique(h.contact_links)) == {both, vis}
    # geometry="visual" uses the visual elements of every link.
    hv = graspd.Hand.from_urdf_string(xml, geometry="visual", n_points=0)
    assert [s["type"] for s in hv.link_shapes(both)] == ["sphere"]
    assert [s["type"] for s in hv.link_shapes(vis)] == ["cylinder", "box"]
