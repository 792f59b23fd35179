"""The hand model inferred from a URDF alone (docs/method.md#hand-model), and a cross-hand
smoke test of synthesis: every development hand of issue 13 loads, its inferred closing
directions close it, and a short synthesis on a box is finite and reaches the object."""

import os
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspd
from graspd import assets

DATA = Path(__file__).resolve().parent / "data"


def _erd(*parts):
    share = assets.example_robot_data_share()
    if share is None:
        pytest.skip("example-robot-data is not installed")
    return str(share.joinpath("example-robot-data", "robots", *parts))


HANDS = {
    "allegro_right": lambda: (assets.allegro_right_hand_urdf(), None),
    "allegro_left": lambda: (_erd("allegro_hand_description", "urdf", "allegro_left_hand.urdf"), None),
    "romeo": lambda: (_erd("romeo_description", "urdf", "romeo.urdf"), "r_wrist"),
    "panda": lambda: (_erd("panda_description", "urdf", "panda.urdf"), "panda_hand"),
    "pr2": lambda: (_erd("pr2_description", "urdf", "pr2.urdf"), "r_gripper_palm_link"),
    "baxter": lambda: (_erd("baxter_description", "urdf", "baxter.urdf"), "right_gripper_base_link"),
    "three_finger": lambda: (str(DATA / "three_finger_hand.urdf"), None),
    "three_jaw": lambda: (str(DATA / "three_jaw_gripper.urdf"), None),
    "barrett_like": lambda: (str(DATA / "barrett_like_hand.urdf"), None),
    "linkage": lambda: (str(DATA / "linkage_gripper.urdf"), None),
    "palm_on_child": lambda: (str(DATA / "palm_on_child_hand.urdf"), None),
}
GRIPPERS = {"panda", "pr2", "baxter", "three_jaw", "barrett_like", "linkage"}


def _hand(name, n_points=400):
    urdf, base = HANDS[name]()
    return graspd.Hand.from_urdf(urdf, base_link=base, n_points=n_points)


def _tips(hand):
    """Fingertip links (links with points, no descendant with points) and their centres (local)."""
    nl = hand.num_links
    has = np.bincount(hand.contact_links, minlength=nl) > 0
    below = has.astype(int)
    for link in range(nl - 1, 0, -1):
        if below[link]:
            below[hand.link_parents[link]] += 1
    tips = [k for k in range(nl) if has[k] and not any(hand.link_parents[c] == k and below[c] for c in range(nl))]
    return tips, [hand.contact_points[hand.contact_links == t].mean(axis=0) for t in tips]


def _tip_spread(hand, q, palm):
    """Sum of pairwise distances of the fingertip centres [m] at q (palm-link frame)."""
    tips, local = _tips(hand)
    T = hand.link_poses_batch(np.array([0, 0, 0, 0, 0, 0, 1.0]), q)
    inv = np.linalg.inv(T[palm])
    pts = [(inv @ T[t] @ np.r_[c, 1])[:3] for t, c in zip(tips, local)]
    return sum(np.linalg.norm(pts[a] - pts[b]) for a in range(len(pts)) for b in range(a + 1, len(pts)))


def _tip_distances(hand, q, palm, goal):
    """Distances [m] of the fingertip centres to `goal` (palm-link frame) at q."""
    tips, local = _tips(hand)
    T = hand.link_poses_batch(np.array([0, 0, 0, 0, 0, 0, 1.0]), q)
    inv = np.linalg.inv(T[palm])
    return np.array([np.linalg.norm((inv @ T[t] @ np.r_[c, 1])[:3] - goal) for t, c in zip(tips, local)])


@pytest.mark.parametrize("name", sorted(HANDS))
def test_inferred_closing_directions_close_the_hand(name):
    hand = _hand(name)
    m = graspd.InferredHand.of(hand)
    palm = hand.link_names.index(m.frame.palm_link)
    assert m.size > 0.02 and np.isfinite(m.size)
    assert m.gripper == (name in GRIPPERS), m
    closing = [j for j in range(hand.num_dofs) if m.close_sign[j] != 0 and m.roles[j] == "close"]
    assert closing, f"{name}: no closing degree of freedom found ({m.roles})"
    open_s = _tip_spread(hand, m.frame.open_q, palm)
    # Each closing dof alone, from the open pose halfway toward its closed value, brings most
    # of the tips it moves, and their sum of distances, toward the grasp region (0.3 x size out of the palm centre along the
    # normal); all of them together bring the fingertips closer to each other by >= 1 cm.
    goal = m.frame.center + 0.3 * m.size * m.frame.normal
    d_open = _tip_distances(hand, m.frame.open_q, palm, goal)
    for j in closing:
        q = m.frame.open_q.copy()
        q[j] = 0.5 * (q[j] + m.closed_q[j])
        d = _tip_distances(hand, q, palm, goal)
        moved = np.abs(d - d_open) > 1e-6
        closer = d[moved] < d_open[moved]
        assert moved.any() and closer.mean() > 0.5 and d[moved].sum() < d_open[moved].sum(), \
            f"{name}: {hand.joint_names[j]} does not close ({d_open[moved]} -> {d[moved]})"
        assert np.sign(m.closed_q[j] - m.frame.open_q[j]) == m.close_sign[j]
    q = m.frame.open_q.copy()
    q[closing] = 0.5 * (q[closing] + m.closed_q[closing])
    assert _tip_spread(hand, q, palm) < open_s - 0.01
    # The open pose lies within the limits; the frame is orthonormal.
    assert np.all(m.frame.open_q >= hand.lower - 1e-12) and np.all(m.frame.open_q <= hand.upper + 1e-12)
    assert abs(np.linalg.norm(m.frame.normal) - 1) < 1e-9 and abs(m.frame.normal @ m.frame.finger) < 1e-9


@pytest.mark.parametrize("name", ["allegro_right", "allegro_left"])
def test_inferred_allegro_agrees_with_the_shipped_hand_spec(name):
    """Tolerances: palm normal and finger direction within 5 degrees, every joint of the open
    pre-shape within 0.1 rad, palm centre within 2 cm (the spec puts it 1.8 cm nearer the
    finger bases than the palm's face centre the inference finds)."""
    hand = _hand(name)
    m = graspd.InferredHand.of(hand)
    spec = graspd.HandFrame.from_spec(_hand("allegro_right"), assets.allegro_right_hand_spec())
    assert m.frame.palm_link == spec.palm_link
    ang = lambda a, b: np.degrees(np.arccos(np.clip(a @ b, -1, 1)))  # noqa: E731
    assert ang(m.frame.normal, spec.normal) < 5 and ang(m.frame.finger, spec.finger) < 5
    assert np.linalg.norm(m.frame.center - spec.center) < 0.02
    # The left hand's joints are the right hand's (same names), listed in another order.
    right = _hand("allegro_right")
    spec_q = dict(zip(right.joint_names, spec.open_q))
    for j, jn in enumerate(hand.joint_names):
        assert abs(m.frame.open_q[j] - spec_q[jn]) < 0.1, (jn, m.frame.open_q[j], spec_q[jn])
    assert m.roles[hand.joint_names.index("joint_12.0")] == "oppose"


def test_three_finger_hand_roles():
    """The primitive hand: the coupled spread stays neutral, the continuous thumb roll is an
    unbounded opposition dof, the prismatic stage and the flexions close."""
    hand = _hand("three_finger")
    m = graspd.InferredHand.of(hand)
    roles = dict(zip(hand.joint_names, m.roles))
    assert roles["a_spread"] == "spread" and roles["t_roll"] == "oppose"
    assert roles["a_proximal"] == roles["b_proximal"] == roles["t_flex"] == roles["t_slide"] == "close"
    assert m.frame.palm_link == "palm" and m.frame.normal[0] > 0.99  # the palm faces +x


def _angle(a, b):
    return float(np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))))


def test_three_jaw_gripper_frame():
    """Two jaws against one, splayed open: the lone jaw points 50 degrees from the pair, so it is
    a thumb, and the pair alone closes sideways, not over a palm. All three close against each
    other, so it is a gripper: it approaches along the jaws (-z; within 2 degrees), its grasp
    axis runs from the pair to the lone jaw (-y; within 2 degrees), and its centre lies on the
    base's face (z = -0.015, within 1 cm) between the jaws. (Taken for a hand before
    2026-12-17: normal 66 degrees off the jaws.)"""
    hand = _hand("three_jaw")
    m = graspd.InferredHand.of(hand)
    assert m.gripper and m.frame.palm_link == "base"
    assert _angle(m.frame.normal, np.array([0, 0, -1.0])) < 2, m.frame.normal
    assert _angle(m.frame.finger, np.array([0, -1.0, 0])) < 2, m.frame.finger  # from the pair to the lone jaw
    assert np.linalg.norm(m.frame.center - np.array([0, 0, -0.015])) < 0.01, m.frame.center
    assert m.roles == ["close"] and m.close_sign[0] == -1


def test_structures_that_misled_the_inference():
    """Three primitive hands whose structure the rule got wrong before 2026-12-17:
    - a palm whose geometry sits on a fixed child of a root without geometry: that child was
      taken for a fingertip and the palm centre was the root's origin, 5 cm inside the palm;
      links no dof moves relative to the palm are now part of it, and the centre lies on the
      palm's face (x = 0.01, z 0..0.1; within 1 cm), the normal within 10 degrees of +x;
    - a Barrett-like hand (three jaws that all point out of the palm): its flexion was taken
      for a twist about the line between the two farthest tips and nothing closed; with three
      or more jaws the grasp axis is the line the jaws close along;
    - a linkage gripper whose levers are leaf links: taken for a hand facing 60 degrees off its
      jaws; it is a gripper approaching along +z (within 5 degrees);
    - a one-jaw gripper whose fixed jaw is a link of its own (below)."""
    m = graspd.InferredHand.of(_hand("palm_on_child", n_points=1000))
    assert m.frame.palm_link == "root" and not m.gripper
    assert abs(m.frame.center[0] - 0.01) < 0.01 and 0.0 < m.frame.center[2] < 0.1, m.frame.center
    assert _angle(m.frame.normal, np.array([1.0, 0, 0])) < 10, m.frame.normal
    hand = _hand("barrett_like", n_points=1000)
    m = graspd.InferredHand.of(hand)
    roles = dict(zip(hand.joint_names, m.roles))
    assert m.gripper and roles["p0"] == "close" and roles["s0"] == "spread", roles
    assert _angle(m.frame.normal, np.array([0, 0, 1.0])) < 10, m.frame.normal
    assert abs(m.frame.finger[0]) > 0.99, m.frame.finger  # the jaws close along x (the line of two tips was y)
    m = graspd.InferredHand.of(_hand("linkage", n_points=1000))
    assert m.gripper and _angle(m.frame.normal, np.array([0, 0, 1.0])) < 5, m.frame.normal
    # A sliding jaw against a fixed jaw on a fixed child link (no geometry on the base): the
    # fixed jaw was a fingertip that never moved and the frame faced along the slide.
    # Also with a pad fixed on the sliding jaw (its one moving tip keeps the palm: the nearest
    # ancestor with points of the pad is the jaw, on its own chain).
    padded = ONE_JAW_ON_A_FIXED_LINK.replace("</robot>", JAW_PAD + "</robot>")
    for urdf in (ONE_JAW_ON_A_FIXED_LINK, padded):
        hand = graspd.Hand.from_urdf_string(urdf, n_points=1000)
        m = graspd.InferredHand.of(hand)
        assert m.frame.palm_link == "base" and m.gripper and m.close_sign[0] == 1, m
        assert _angle(m.frame.normal, np.array([0, 0, 1.0])) < 5 and abs(m.frame.finger[1]) > 0.99, m.frame


ONE_JAW_ON_A_FIXED_LINK = """<robot name="one_jaw">
  <link name="base"/>
  <link name="body"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.04 0.04 0.04"/></geometry></collision></link>
  <joint name="body_fix" type="fixed"><parent link="base"/><child link="body"/></joint>
  <link name="fixed_jaw"><collision><origin xyz="0 0.02 0.07"/><geometry><box size="0.02 0.006 0.06"/></geometry></collision></link>
  <joint name="jaw_fix" type="fixed"><parent link="base"/><child link="fixed_jaw"/></joint>
  <link name="jaw"><collision><origin xyz="0 0 0.03"/><geometry><box size="0.02 0.006 0.06"/></geometry></collision></link>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="jaw"/><origin xyz="0 -0.02 0.04"/>
    <axis xyz="0 1 0"/><limit lower="-0.03" upper="0.035" effort="1" velocity="1"/></joint>
</robot>"""
JAW_PAD = """  <link name="pad"><collision><origin xyz="0 0.004 0.05"/><geometry><box size="0.02 0.004 0.02"/></geometry></collision></link>
  <joint name="pad_fix" type="fixed"><parent link="jaw"/><child link="pad"/></joint>
"""


def test_talos_gripper_is_a_gripper():
    """A regression test of the same rule on a real three-jaw gripper (talos_full_v2.urdf,
    gripper_right_base_link; not a development hand: found by loading hands outside the set).
    Its jaws hang along the base link's -z (tolerance 8 degrees); taken for a hand, its frame was tilted 49 degrees
    and synthesis pressed the base's side against the object with the jaws open."""
    hand = graspd.Hand.from_urdf(_erd("talos_data", "robots", "talos_full_v2.urdf"),
                                 base_link="gripper_right_base_link", n_points=1000)
    m = graspd.InferredHand.of(hand)
    assert m.gripper
    assert _angle(m.frame.normal, np.array([0, 0, -1.0])) < 8, m.frame.normal  # 4 degrees here, 3 at 3,000 points
    assert abs(m.frame.finger[1]) > 0.99, m.frame.finger  # across the jaws: the pair at +y, the lone one at -y


@pytest.fixture(scope="module")
def box_obj():
    return graspd.Object.from_mesh(trimesh.creation.box((0.05, 0.05, 0.08)), resolution=40)


@pytest.mark.parametrize("name", sorted(HANDS))
def test_cross_hand_synthesis_smoke(name, box_obj):
    """A short synthesis on every development hand: finite, the hand reaches the object
    (its closest point within 5 mm of the surface), and a hand's closing joints are, on
    balance, no more open than at the start."""
    hand = _hand(name, n_points=300)
    m = graspd.InferredHand.of(hand)
    gs = graspd.synthesize(hand, box_obj, num=2, steps=400, progress=False, threads=1)
    for g in gs:
        q = hand.q_from_dict(g.joint_positions)
        base = g.base_pose()
        assert np.all(np.isfinite(q)) and np.all(np.isfinite(base))
        assert all(np.isfinite(v) for v in g.extra["losses"].values())
        phi = box_obj.sdf(hand.points_world(base, q))[0]
        assert phi.min() < 0.005, f"{name} {g.id}: the hand stays {phi.min() * 100:.1f} cm away"
        if name not in GRIPPERS:  # a gripper may open wider than its pre-shape to fit the object
            c = (m.close_sign != 0) & np.isfinite(hand.lower) & np.isfinite(hand.upper)
            closed = (q - m.frame.open_q)[c] * m.close_sign[c] / (hand.upper - hand.lower)[c]
            assert closed.mean() > -0.02, f"{name} {g.id}: the hand opened ({closed})"



def test_a_splayed_finger_still_bends_closed():
    """A finger's twist is judged against its own direction, not the fingers' mean one. TIAGo's
    index finger (tiago.urdf, hand_palm_link; not a development hand: this is a regression test of
    the rule, found by loading hands outside the set) leaves the palm 30 degrees out of its plane
    and is abducted in the opened hand, so its bending axes lie within 45 degrees of the mean
    finger direction; the rule took them for twists and kept the finger straight."""
    hand = graspd.Hand.from_urdf(_erd("tiago_description", "robots", "tiago.urdf"), base_link="hand_palm_link",
                                 n_points=1000)
    m = graspd.InferredHand.of(hand)
    roles = dict(zip(hand.joint_names, m.roles))
    signs = dict(zip(hand.joint_names, m.close_sign.tolist()))
    for finger in ("index", "middle", "ring", "little"):
        for joint in ("virtual_1", "flex_1", "virtual_2", "flex_2"):
            name = f"hand_{finger}_{joint}_joint"
            assert roles[name] == "close" and signs[name] == 1, (name, roles[name], signs[name])
    palm = hand.link_names.index(m.frame.palm_link)
    goal = m.frame.center + 0.3 * m.size * m.frame.normal
    index = [hand.joint_names.index(n) for n in hand.joint_names if n.startswith("hand_index_") and roles[n] == "close"]
    q = m.frame.open_q.copy()
    d0 = _tip_distances(hand, q, palm, goal)
    q[index] = 0.5 * (q[index] + m.closed_q[index])
    d = _tip_distances(hand, q, palm, goal)
    assert d.sum() < d0.sum() - 0.005  # the index tip comes toward the grasp region
