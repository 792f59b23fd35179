"""Pre-grasp and squeeze poses (graspd_grasp_approach, docs/method.md#pre-grasp-and-squeeze) and
grasp files of version 2 that carry them."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import graspd

DATA = Path(__file__).parent / "data"


#: Two plates on a slide (the second mimics the first), 6 cm of travel each.
GRIPPER = ("<robot name='g'><link name='palm'><collision><geometry><box size='0.02 0.12 0.02'/></geometry>"
           "</collision></link>"
           "<link name='l'><collision><geometry><box size='0.04 0.005 0.04'/></geometry></collision></link>"
           "<link name='r'><collision><geometry><box size='0.04 0.005 0.04'/></geometry></collision></link>"
           "<joint name='jl' type='prismatic'><parent link='palm'/><child link='l'/><origin xyz='0.03 0 0'/>"
           "<axis xyz='0 1 0'/><limit lower='0' upper='0.06'/></joint>"
           "<joint name='jr' type='prismatic'><parent link='palm'/><child link='r'/><origin xyz='0.03 0 0'/>"
           "<axis xyz='0 -1 0'/><limit lower='0' upper='0.06'/><mimic joint='jl'/></joint></robot>")


@pytest.fixture(scope="module")
def three_finger():
    return graspd.Hand.from_urdf(str(DATA / "three_finger_hand.urdf"), n_points=600)


def _way(hand, close_sign, q):
    """The opening way of each closing dof, as the rule defines it (revolute joints here: an
    unbounded side gives a quarter turn)."""
    limit = np.where(close_sign > 0, hand.lower, hand.upper)
    way = np.where(close_sign != 0, np.where(np.isfinite(limit), limit - q, -close_sign * np.pi / 2), 0.0)
    return np.where(way * close_sign < 0, way, 0.0)


def _moved_points(hand, base, q, q2):
    """Contact points (object frame at q2) of the links whose pose differs between q and q2."""
    T1, T2 = hand.link_poses_batch(base, q), hand.link_poses_batch(base, q2)
    moved = np.array([not np.allclose(a, b, atol=1e-12) for a, b in zip(T1, T2)])
    return hand.points_world(base, q2)[moved[hand.contact_links]]


def _grasps(hand, obj, num, steps):
    with pytest.warns(graspd.GraspdWarning):  # few steps: the task constraint is missed
        return graspd.synthesize(hand, obj, num=num, steps=steps, seed=3, progress=False, threads=1)


@pytest.mark.parametrize("which", ["allegro", "three_finger"])
def test_pregrasp_clears_the_object_and_squeeze_mirrors_it(which, allegro, three_finger, sphere_obj):
    hand = allegro if which == "allegro" else three_finger
    inf = graspd.InferredHand.of(hand)
    gs = _grasps(hand, sphere_obj, 4, 300)
    opts = graspd.ApproachOptions()
    cleared = 0
    for g in gs:
        base, q = g.base_pose(), hand.q_from_dict(g.joint_positions)
        pre, sq = hand.q_from_dict(g.pregrasp_joint_positions), hand.q_from_dict(g.squeeze_joint_positions)
        way = _way(hand, inf.close_sign, q)
        # Only closing dofs move, toward opening, by a share in [open_min, 1] of their way.
        assert np.all(pre[way == 0] == q[way == 0])
        share = (pre - q)[way != 0] / way[way != 0]
        assert np.all(share >= opts.open_min - 1e-12) and np.all(share <= 1 + 1e-12), (share, way, q, hand.lower, hand.upper)
        # The squeeze without the travel rule: squeeze x the way the other way, clamped into the
        # limits; synthesis writes the rule's squeeze with it.
        by_share = graspd.approach_poses(hand, sphere_obj, base, q, graspd.ApproachOptions(squeeze_travel=0.0))
        np.testing.assert_array_equal(by_share.squeeze[0], np.clip(q - opts.squeeze * way, hand.lower, hand.upper))
        np.testing.assert_array_equal(sq, graspd.approach_poses(hand, sphere_obj, base, q).squeeze[0])
        a = g.extra["approach"]
        assert a["depth_grasp_m"] >= 0 and a["open_min"] == opts.open_min and a["squeeze"] == opts.squeeze
        assert a["squeeze_travel"] == opts.squeeze_travel
        if a["open_fraction"] < 1:  # every finger cleared: no moved contact point inside the object
            cleared += 1
            assert a["depth_pregrasp_m"] == 0
            phi, _ = sphere_obj.sdf(_moved_points(hand, base, q, pre))
            assert phi.min() >= opts.clearance
            # The smallest share that clears: a finger one step less open goes inside.
            for s in np.unique(np.round(share, 9)):
                if s <= opts.open_min + 1e-9:
                    continue
                back = pre.copy()
                idx = np.flatnonzero(way != 0)[np.abs(share - s) < 1e-9]
                back[idx] = q[idx] + (s - opts.open_step) * way[idx]
                phi, _ = sphere_obj.sdf(_moved_points(hand, base, pre, back))
                assert phi.min() < opts.clearance
    assert cleared >= 2  # the check above ran


def test_approach_poses_matches_synthesis_and_takes_options(allegro, sphere_obj):
    gs = _grasps(allegro, sphere_obj, 2, 100)
    base = np.array([g.base_pose() for g in gs])
    q = np.array([allegro.q_from_dict(g.joint_positions) for g in gs])
    a = graspd.approach_poses(allegro, sphere_obj, base, q)
    for k, g in enumerate(gs):
        np.testing.assert_array_equal(a.pregrasp[k], allegro.q_from_dict(g.pregrasp_joint_positions))
        assert a.open_fraction[k] == g.extra["approach"]["open_fraction"]
    # No squeeze, and a pre-grasp opened all the way.
    b = graspd.approach_poses(allegro, sphere_obj, base, q, graspd.ApproachOptions(open_min=1.0, squeeze=0.0))
    np.testing.assert_array_equal(b.squeeze, q)
    inf = graspd.InferredHand.of(allegro)
    for k in range(2):
        way = _way(allegro, inf.close_sign, q[k])
        np.testing.assert_allclose(b.pregrasp[k], np.clip(q[k] + way, allegro.lower, allegro.upper), atol=1e-15)
    assert np.all(b.open_fraction == 1.0)
    # One grasp as 1-d arrays.
    c = graspd.approach_poses(allegro, sphere_obj, base[0], q[0])
    np.testing.assert_array_equal(c.pregrasp[0], a.pregrasp[0])


def test_approach_refuses_bad_input(allegro, sphere_obj):
    base, q = np.array([0.1, 0, 0, 0, 0, 0, 1.0]), allegro.neutral()
    bad = q.copy()
    bad[3] = math.nan
    with pytest.raises(graspd.GraspdError, match="q.*not finite") as e:
        graspd.approach_poses(allegro, sphere_obj, base, bad)
    assert e.value.status == "NON_FINITE"
    for opts, msg in ((graspd.ApproachOptions(open_min=1.5), "open_min"), (graspd.ApproachOptions(open_step=0), "open_step"),
                      (graspd.ApproachOptions(squeeze=-1), "squeeze"), (graspd.ApproachOptions(clearance=math.inf), "clearance")):
        with pytest.raises(graspd.GraspdError, match=msg):
            graspd.approach_poses(allegro, sphere_obj, base, q, opts)
    with pytest.raises(graspd.GraspdError, match="shape"):
        graspd.approach_poses(allegro, sphere_obj, base, q[:5])


def test_gripper_jaws_open_and_squeeze(sphere_obj):
    """A two-plate gripper (GRIPPER): the jaw opens toward its limit, the squeeze closes."""
    hand = graspd.Hand.from_urdf_string(GRIPPER, n_points=400)
    inf = graspd.InferredHand.of(hand)
    assert inf.close_sign[0] != 0
    # Jaws 4.9 cm from the centre (radius 5 cm): both plates just inside the sphere.
    q_grasp = np.array([0.049 if inf.close_sign[0] < 0 else 0.049])
    base = np.array([-0.03, 0, 0, 0, 0, 0, 1.0])
    a = graspd.approach_poses(hand, sphere_obj, base, q_grasp)
    way = _way(hand, inf.close_sign, q_grasp)
    assert way[0] != 0 and np.sign(a.pregrasp[0, 0] - q_grasp[0]) == np.sign(way[0])
    assert np.sign(a.squeeze[0, 0] - q_grasp[0]) == -np.sign(way[0])
    assert a.depth[0, 1] > 0  # inside at the grasp
    if a.open_fraction[0] < 1:
        assert a.depth[0, 0] == 0


def test_squeeze_travels_at_least_squeeze_travel(allegro, sphere_obj):
    """A gripper grasping wide: 40% of its way to the opening limit is 2 mm, so the squeeze
    closes the jaw by squeeze_travel instead (or to its closing limit); 0 keeps the share. On
    the Allegro hand every finger's contact points travel at least squeeze_travel from the
    grasp, or its closing dofs reach their limits, and only toward closing."""
    hand = graspd.Hand.from_urdf_string(GRIPPER, n_points=400)
    assert graspd.InferredHand.of(hand).close_sign[0] == -1  # the jaws open as q grows
    base = np.array([-0.03, 0, 0, 0, 0, 0, 1.0])

    def squeeze(q, **kw):
        return graspd.approach_poses(hand, sphere_obj, base, np.array([q]), graspd.ApproachOptions(**kw)).squeeze[0, 0]

    assert squeeze(0.055) == pytest.approx(0.055 - 0.02, abs=1e-9)  # the default travel, 2 cm
    assert squeeze(0.055, squeeze_travel=0.0) == pytest.approx(0.055 - 0.4 * 0.005, abs=1e-15)
    assert squeeze(0.055, squeeze_travel=0.1) == 0.0  # to the closing limit
    assert squeeze(0.04) == pytest.approx(0.04 - 0.4 * 0.02 - 0.012, abs=1e-9)  # 8 mm of share, then 2 cm
    assert squeeze(0.05, squeeze=1.0) == pytest.approx(0.05 - 0.02, abs=1e-9)  # 1 cm of share: the travel
    assert squeeze(0.03, squeeze=1.0) == pytest.approx(0.0, abs=1e-15)  # 3 cm of share (to the limit) is enough
    assert squeeze(0.015) == 0.0  # 1.5 cm to the closing limit: closed, exactly
    # The Allegro hand: its fingers are the palm's child chains.
    gs = _grasps(allegro, sphere_obj, 2, 100)
    inf = graspd.InferredHand.of(allegro)
    travel = 0.03
    for g in gs:
        base, q = g.base_pose(), allegro.q_from_dict(g.joint_positions)
        sq = graspd.approach_poses(allegro, sphere_obj, base, q, graspd.ApproachOptions(squeeze_travel=travel)).squeeze[0]
        moved = sq != q
        assert np.all(np.sign(sq - q)[moved] == inf.close_sign[moved])
        p0, p1 = allegro.points_world(base, q), allegro.points_world(base, sq)
        for top in np.flatnonzero(allegro.link_parents == 0):
            links = {int(top)}
            for i in range(allegro.num_links):  # links are numbered parents first
                if allegro.link_parents[i] in links:
                    links.add(i)
            dofs = [j["dof"] for j in allegro.joints if j["child"] in links and j["dof"] >= 0
                    and inf.close_sign[j["dof"]] != 0]
            sel = np.isin(allegro.contact_links, list(links))
            at_limit = all(sq[d] == (allegro.upper[d] if inf.close_sign[d] > 0 else allegro.lower[d]) for d in dofs)
            assert dofs and (np.linalg.norm(p1[sel] - p0[sel], axis=1).max() >= travel - 1e-6 or at_limit)
    with pytest.raises(graspd.GraspdError, match="squeeze_travel"):
        graspd.approach_poses(allegro, sphere_obj, gs[0].base_pose(), q, graspd.ApproachOptions(squeeze_travel=-1))


def test_grasp_files_of_both_versions(tmp_path, allegro, sphere_obj):
    gs = _grasps(allegro, sphere_obj, 1, 50)
    hand = {"urdf": graspd.assets.allegro_right_hand_urdf(), "base_link": None, "geometry": "collision"}
    obj = {"mesh": str(tmp_path / "s.obj"), "scale": 1.0}
    p = tmp_path / "v2.json"
    graspd.save_grasps(p, hand, obj, gs)
    raw = json.loads(p.read_text())
    assert raw["version"] == 2 and set(raw["grasps"][0]["pregrasp_joint_positions"]) == set(allegro.joint_names)
    back = graspd.load_grasps(p).grasps[0]
    assert back.pregrasp_joint_positions == gs[0].pregrasp_joint_positions
    assert back.squeeze_joint_positions == gs[0].squeeze_joint_positions
    # Version 1: no poses (None), everything else as before.
    for g in raw["grasps"]:
        del g["pregrasp_joint_positions"], g["squeeze_joint_positions"]
    raw["version"] = 1
    p1 = tmp_path / "v1.json"
    p1.write_text(json.dumps(raw))
    g1 = graspd.load_grasps(p1).grasps[0]
    assert g1.pregrasp_joint_positions is None and g1.squeeze_joint_positions is None
    assert g1.joint_positions == gs[0].joint_positions
    # A bad value names its field; an unknown version is refused.
    raw["version"] = 2
    raw["grasps"][0]["squeeze_joint_positions"] = {"joint_0.0": "x"}
    p1.write_text(json.dumps(raw))
    with pytest.raises(graspd.GraspdError, match=r"squeeze_joint_positions\['joint_0.0'\] is not a number"):
        graspd.load_grasps(p1)
    raw["version"] = 3
    p1.write_text(json.dumps(raw))
    with pytest.raises(graspd.GraspdError, match="version 3"):
        graspd.load_grasps(p1)
