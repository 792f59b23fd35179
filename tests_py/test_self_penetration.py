"""Hand self-collision pairs from Python (Hand.self_collision_pairs, extra/remove pairs, errors)
and the self_penetration metric: hand-hand overlap measured on the link meshes."""

import numpy as np
import pytest
import trimesh

import graspd
from graspd.self_penetration import SelfPenetration, self_penetration

R = 0.008  # [m] tip radius

# Two sphere tips on prismatic slides along x above a palm box; the slides' mid-range leaves
# them 3 cm apart, their inner limits make them overlap.
TIPS = f"""<robot name='tips'>
<link name='palm'><collision><origin xyz='0 0 0.01'/><geometry><box size='0.08 0.02 0.02'/></geometry></collision></link>
<link name='tip_a'><collision><geometry><sphere radius='{R}'/></geometry></collision></link>
<link name='tip_b'><collision><geometry><sphere radius='{R}'/></geometry></collision></link>
<joint name='sa' type='prismatic'><parent link='palm'/><child link='tip_a'/><origin xyz='0 0 0.04'/>
  <axis xyz='1 0 0'/><limit lower='-0.026' upper='-0.004'/></joint>
<joint name='sb' type='prismatic'><parent link='palm'/><child link='tip_b'/><origin xyz='0 0 0.04'/>
  <axis xyz='1 0 0'/><limit lower='0.004' upper='0.026'/></joint>
</robot>"""
BASE = np.array([0, 0, 0, 0, 0, 0, 1.0])


def test_pairs_by_name_and_options():
    h = graspd.Hand.from_urdf_string(TIPS, n_points=400)
    assert ("tip_a", "tip_b") in h.self_collision_pairs
    assert ("palm", "tip_a") not in h.self_collision_pairs  # parent and child
    names = {(h.link_names[a], h.link_names[b]) for a, b in h.collision_pairs}
    assert ("tip_a", "tip_b") in names and ("tip_b", "tip_a") in names
    # the unordered list does not depend on the contact points
    assert graspd.Hand.from_urdf_string(TIPS, n_points=0).self_collision_pairs == h.self_collision_pairs
    e = graspd.Hand.from_urdf_string(TIPS, n_points=400, extra_collision_pairs=[("tip_a", "palm")],
                                     remove_collision_pairs=[("tip_b", "tip_a")])
    assert ("palm", "tip_a") in e.self_collision_pairs and ("tip_a", "tip_b") not in e.self_collision_pairs
    with pytest.raises(graspd.GraspdError, match=r"extra_collision_pairs: no link named 'tip_c'.*tip_a"):
        graspd.Hand.from_urdf_string(TIPS, extra_collision_pairs=[("tip_a", "tip_c")])
    with pytest.raises(graspd.GraspdError, match=r"remove_collision_pairs: no link named 'x'"):
        graspd.Hand.from_urdf_string(TIPS, remove_collision_pairs=[("x", "tip_a")])
    with pytest.raises(graspd.GraspdError, match="link name"):
        graspd.Hand.from_urdf_string(TIPS, extra_collision_pairs=[("tip_a", "a,b")])
    with pytest.raises(graspd.GraspdError, match="pairs"):
        graspd.Hand.from_urdf_string(TIPS, extra_collision_pairs=["tip_a"])
    with pytest.raises(graspd.GraspdError, match="self_collision_margin"):
        graspd.Hand.from_urdf_string(TIPS, self_collision_margin=-1.0)


def test_margin_acts_before_contact():
    # tips 1 mm apart: no energy without a margin, energy with the default 2 mm
    q = np.array([-R - 0.0005, R + 0.0005])
    e0 = graspd.Hand.from_urdf_string(TIPS, n_points=800, self_collision_margin=0).self_collision(BASE, q)
    e2 = graspd.Hand.from_urdf_string(TIPS, n_points=800).self_collision(BASE, q)
    assert e0 == 0 and e2 > 0


def test_self_penetration_of_overlapping_and_apart_tips():
    h = graspd.Hand.from_urdf_string(TIPS, n_points=0)
    sp = SelfPenetration(h)
    for d in (0.008, 0.012, 0.015):  # centre distance [m]: overlap 2 R - d
        T = h.link_poses_batch(BASE, np.array([-d / 2, d / 2]))
        assert sp.depth(T) == pytest.approx(2 * R - d, abs=2e-4)
    assert self_penetration(h, BASE, np.array([-0.015, 0.015])) == 0.0
    # through evaluate(): recorded in mm
    obj = trimesh.creation.box(extents=[0.02, 0.02, 0.02])
    gs = [graspd.Grasp([0, 0, 0.2], [0, 0, 0, 1], {"sa": -0.005, "sb": 0.005}),
          graspd.Grasp([0, 0, 0.2], [0, 0, 0, 1], {"sa": -0.02, "sb": 0.02})]
    r = graspd.evaluate(gs, h, obj, metrics=("self_penetration",))
    assert r[0]["self_penetration_mm"] == pytest.approx(6.0, abs=0.2) and r[1]["self_penetration_mm"] == 0.0
    assert "self_penetration" in graspd.metrics.METRICS  # computed by default


def test_spec_keeps_the_pairs(tmp_path):
    # process pools rebuild the hand from hand.spec: the user's pairs and margin go with it
    (tmp_path / "tips.urdf").write_text(TIPS)
    h = graspd.Hand.from_urdf(tmp_path / "tips.urdf", n_points=200, extra_collision_pairs=[("palm", "tip_a")],
                              remove_collision_pairs=[("tip_a", "tip_b")], self_collision_margin=1e-3)
    again = graspd.Hand.from_urdf(**dict(h.spec, n_points=0))
    assert again.self_collision_pairs == h.self_collision_pairs == [("palm", "tip_a")]  # added though adjacent
    assert h.spec["self_collision_margin"] == 1e-3
