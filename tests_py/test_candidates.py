"""Candidate pools (docs/method.md#candidates): every returned grasp is the best of
`candidates` starts after a screening share of the steps, and still depends on its seed alone."""

import numpy as np
import pytest

import graspd
from graspd.synth import candidate_seed


@pytest.fixture(scope="module")
def small_allegro():
    return graspd.Hand.from_urdf(graspd.assets.allegro_right_hand_urdf(), n_points=300)


def test_candidate_seeds():
    assert candidate_seed(7, 0) == 7
    s = [candidate_seed(7, c) for c in range(1, 6)]
    assert len(set(s)) == 5 and 7 not in s
    assert s == [candidate_seed(7, c) for c in range(1, 6)]  # deterministic
    assert candidate_seed(8, 1) != candidate_seed(7, 1)


def test_the_best_candidate_is_returned(small_allegro, sphere_obj):
    """Screening over all the steps (candidate_fraction = 1): the grasp returned is, bit for
    bit, the lone run of the candidate whose task term was lowest at the last step."""
    steps, P = 40, 3
    best = graspd.synthesize(small_allegro, sphere_obj, seeds=[5], steps=steps, candidates=P, candidate_fraction=1.0,
                             progress=False)[0]
    alone = [graspd.synthesize(small_allegro, sphere_obj, seeds=[candidate_seed(5, c)], steps=steps, candidates=1,
                               history_every=steps, progress=False)[0] for c in range(P)]
    task = [g.extra["history"]["values"][0][1 + graspd.TERMS.index("task")] for g in alone]
    assert len(set(task)) == P  # distinct starts
    pick = alone[int(np.argmin(task))]
    assert np.array_equal(best.base_pose(), pick.base_pose())
    assert best.joint_positions == pick.joint_positions
    assert best.extra["synthesis"]["candidates"] == P


def test_finalists_run_to_the_end(small_allegro, sphere_obj):
    """finalists = 2: the two candidates lowest after screening run all the steps, and the one
    whose task term is lower at its final parameters is returned, bit for bit its lone run."""
    steps, P, screen = 40, 4, 10
    got = graspd.synthesize(small_allegro, sphere_obj, seeds=[5], steps=steps, candidates=P,
                            candidate_fraction=screen / steps, finalists=2, progress=False)[0]
    alone = [graspd.synthesize(small_allegro, sphere_obj, seeds=[candidate_seed(5, c)], steps=steps, candidates=1,
                               history_every=screen, progress=False)[0] for c in range(P)]
    at_screen = [g.extra["history"]["values"][0][1 + graspd.TERMS.index("task")] for g in alone]
    final = [g.extra["losses"]["task"] for g in alone]
    two = np.argsort(at_screen, kind="stable")[:2]
    pick = alone[int(min(two, key=lambda c: final[c]))]
    assert np.array_equal(got.base_pose(), pick.base_pose())
    assert got.joint_positions == pick.joint_positions
    assert got.extra["losses"] == pick.extra["losses"]
    assert got.extra["synthesis"]["finalists"] == 2
    # One finalist (the default) keeps the single best after screening, which here is not
    # the one the final task term picks among the two: the test tells the rules apart.
    one = graspd.synthesize(small_allegro, sphere_obj, seeds=[5], steps=steps, candidates=P,
                            candidate_fraction=screen / steps, progress=False)[0]
    first = alone[int(two[0])]
    assert one.joint_positions == first.joint_positions
    assert min(two, key=lambda c: final[c]) != two[0]


def test_candidates_keep_seed_repeatability(small_allegro, sphere_obj):
    """With pools, grasp k still depends only on its seed: batch of 3 on 2 threads == each alone."""
    kw = dict(steps=30, candidates=3, candidate_fraction=0.3, progress=False)
    batch = graspd.synthesize(small_allegro, sphere_obj, seeds=[1, 2, 3], threads=2, **kw)
    for g, s in zip(batch, [1, 2, 3]):
        one = graspd.synthesize(small_allegro, sphere_obj, seeds=[s], threads=1, **kw)[0]
        assert np.array_equal(g.base_pose(), one.base_pose()) and g.joint_positions == one.joint_positions


def test_bad_candidate_options(small_allegro, sphere_obj):
    for kw in (dict(candidates=0), dict(candidate_fraction=1.5), dict(candidate_fraction=float("nan")),
               dict(finalists=0),
               dict(approach_distance=-0.1)):
        with pytest.raises(graspd.GraspdError):
            graspd.synthesize(small_allegro, sphere_obj, num=1, steps=2, progress=False, **kw)
