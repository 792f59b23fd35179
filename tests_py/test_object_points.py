"""Object points in L_inter (docs/method.md#heuristic-losses): object surface points deeper than
object_margin inside a link's SDF cost like a self-collision. The adjoint is checked against
central differences in tests_cpp/test_hand_contact.cpp; here, that the options reach the
library, are recorded, and are checked."""

import numpy as np
import pytest

import graspd


@pytest.fixture(scope="module")
def small_allegro():
    return graspd.Hand.from_urdf(graspd.assets.allegro_right_hand_urdf(), n_points=300)


def _run(hand, obj, **kw):
    return graspd.synthesize(hand, obj, seeds=[3], steps=150, candidates=1, progress=False, **kw)[0]


def test_object_points_reach_the_objective(small_allegro, sphere_obj):
    off = _run(small_allegro, sphere_obj, object_points=0)
    assert off.extra["losses"] == _run(small_allegro, sphere_obj).extra["losses"]  # off by default
    free = _run(small_allegro, sphere_obj, object_points=2048, object_margin=1.0)  # no point is 1 m inside a link
    # The same grasp, bit for bit, when no object point ever costs anything.
    assert np.array_equal(off.base_pose(), free.base_pose()) and off.joint_positions == free.joint_positions
    assert off.extra["losses"]["inter"] == free.extra["losses"]["inter"]
    # With no free depth, the contacts' own penetration (the hand's points inside the object,
    # so the object's points inside the links) costs: a different optimisation.
    strict = _run(small_allegro, sphere_obj, object_points=2048, object_margin=0.0)
    assert not np.array_equal(off.base_pose(), strict.base_pose())
    syn = strict.extra["synthesis"]
    assert syn["object_points"] == 2048 and syn["object_margin"] == 0.0


def test_bad_object_point_options(small_allegro, sphere_obj):
    for kw in (dict(object_points=-1), dict(object_margin=-0.001), dict(object_margin=float("nan")),
               dict(object_margin=float("inf"))):
        with pytest.raises(graspd.GraspdError, match="object_"):
            graspd.synthesize(small_allegro, sphere_obj, num=1, steps=2, progress=False, **kw)


def test_defaults():
    o = graspd.SynthOptions()
    assert o.object_points == 0 and o.object_margin == pytest.approx(0.003)  # off by default (docs/method.md)
