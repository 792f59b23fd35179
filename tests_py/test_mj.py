"""The MuJoCo judge (graspd.mj, graspd.mj_scene): the scene is the hand (joints, limits, mimic
equalities, forward kinematics against graspd's), and the hold test's known answers (a caged box
holds, a hand 10 cm away fails, a squeezing grasp holds and the same grasp opened by half fails,
a deep pre-grasp is rejected); a missing mujoco module is a GraspdError."""

import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspd

from graspd.mj import HOLD_PROTOCOL, MjJudge
from graspd.mj_scene import SCENE_PARAMS, convex_parts, joint_values

from test_evaluate import box_hand, cage_hand, grasp_at

try:
    import coacd  # noqa: F401
    import mujoco
except ImportError:  # the [mujoco] extra is missing: only the error test runs
    mujoco = None
needs_mujoco = pytest.mark.skipif(mujoco is None, reason="needs the mujoco extra (mujoco, coacd)")

DATA = Path(__file__).parent / "data"
BOX = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
MJ_KEYS = ("mj_hold_passed", "mj_hold", "mj_hold_first_failed", "mj_hold_moved_cm", "mj_hold_turned_deg",
           "mj_hold_by_direction", "mj_penetration_mm", "mj_contacts", "mj_hold_params")


def random_q(hand, rng):
    lo = np.where(np.isfinite(hand.lower), hand.lower, -np.pi)
    hi = np.where(np.isfinite(hand.upper), hand.upper, np.pi)
    return rng.uniform(lo, hi)


@pytest.fixture(scope="module")
def three_finger():
    return graspd.Hand.from_urdf(DATA / "three_finger_hand.urdf", n_points=0)


@needs_mujoco
@pytest.mark.parametrize("which", ["allegro", "three_finger"])
def test_scene_is_the_hand(which, allegro, three_finger):
    hand = allegro if which == "allegro" else three_finger
    judge = MjJudge(hand, BOX.vertices, BOX.faces, hand_meshes="hull")
    m, d = judge.model, judge.data
    moving = [j for j in hand.joints if j["type"] != "fixed"]
    mimic = [j for j in moving if j["mimic"]]
    # Joints: the root's free joint, the object's, one per moving URDF joint with its limits.
    assert m.njnt == 2 + len(moving) and m.nu == hand.num_dofs
    for i, j in enumerate(hand.joints):
        if j["type"] == "fixed":
            continue
        mj_j = m.joint(f"joint_{i}")
        kind = mujoco.mjtJoint.mjJNT_SLIDE if j["type"] == "prismatic" else mujoco.mjtJoint.mjJNT_HINGE
        assert mj_j.type[0] == kind
        np.testing.assert_allclose(mj_j.axis, j["axis"] / np.linalg.norm(j["axis"]), atol=1e-12)
        if j["type"] == "continuous":
            assert not m.jnt_limited[mj_j.id]
        else:
            assert m.jnt_limited[mj_j.id]
            np.testing.assert_allclose(mj_j.range, [j["lower"], j["upper"]], atol=0)
    # Mimic joints: joint equalities q_mimic = offset + multiplier * q_driver (plus the root weld).
    joint_eq = [e for e in range(m.neq) if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT]
    assert len(joint_eq) == len(mimic) and m.neq == len(mimic) + 1
    for e in joint_eq:
        j = hand.joints[int(m.joint(m.eq_obj1id[e]).name.split("_")[1])]
        driver = hand.joints[int(m.joint(m.eq_obj2id[e]).name.split("_")[1])]
        assert j["mimic"] and not driver["mimic"] and driver["dof"] == j["dof"]
        np.testing.assert_allclose(m.eq_data[e, :2], [j["offset"], j["multiplier"]], atol=0)
    # Forward kinematics at random configurations: MuJoCo's body frames are graspd's link frames.
    rng = np.random.default_rng(7)
    for _ in range(5):
        base = np.r_[rng.normal(size=3) * 0.1, rng.normal(size=4)]
        base[3:] /= np.linalg.norm(base[3:])
        q = random_q(hand, rng)
        judge.set_hand(base, q)
        mujoco.mj_forward(m, d)
        T = hand.link_poses_batch(base, q)
        np.testing.assert_allclose(d.xpos[judge.link_body], T[:, :3, 3], atol=1e-9, rtol=0)
        np.testing.assert_allclose(d.xmat[judge.link_body].reshape(-1, 3, 3), T[:, :3, :3], atol=1e-9, rtol=0)
        # The primitives sit where graspd puts them: centre and axes of each box, cylinder, sphere.
        for li in range(hand.num_links):
            for k, sh in enumerate(hand.link_shapes(li)):
                if sh["type"] != "mesh":
                    G = T[li] @ sh["pose"]
                    g = m.geom(f"g{li}_{k}").id
                    np.testing.assert_allclose(d.geom_xpos[g], G[:3, 3], atol=1e-9, rtol=0)
                    np.testing.assert_allclose(d.geom_xmat[g].reshape(3, 3), G[:3, :3], atol=1e-9, rtol=0)
                    size = {"box": np.asarray(sh["size"]) / 2, "cylinder": [sh["radius"], sh["length"] / 2],
                            "sphere": [sh["radius"]]}[sh["type"]]
                    np.testing.assert_allclose(m.geom_size[g][:len(size)], size, rtol=1e-12)
        # The mimic equalities hold there (graspd's mimic values satisfy MuJoCo's constraints).
        eq_rows = d.efc_type[:d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert np.all(np.abs(d.efc_pos[:d.nefc][eq_rows]) < 1e-9)
    if mimic:  # a broken mimic value violates its equality
        vals = joint_values(hand, q)
        i = hand.joints.index(mimic[0])
        d.qpos[judge.joint_qadr[i]] = vals[i] + 0.1
        mujoco.mj_forward(m, d)
        eq_rows = d.efc_type[:d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert np.max(np.abs(d.efc_pos[:d.nefc][eq_rows])) == pytest.approx(0.1, abs=1e-9)


@needs_mujoco
def test_a_coupled_dof_servo_drives_its_mimic_joints(three_finger):
    """A dof's servo drives its mimic joints too: its gain is the sum of multiplier^2 x each coupled
    joint's own gain (tip stiffness x lever^2), and after a step of its target the mimic joints
    reach theirs as fast as a joint with a servo of its own (one joint's gain and MuJoCo's soft
    default equality left the distal joints 40-48% short after 0.4 s)."""
    hand = three_finger
    judge = MjJudge(hand, BOX.vertices, BOX.faces, hand_meshes="hull")
    m, d = judge.model, judge.data
    levers = judge.info["levers"]
    tip = SCENE_PARAMS["tip_stiffness"]
    for a in range(m.nu):
        dof = int(judge.ctrl_dof[a])
        want = sum((j["multiplier"] if j["mimic"] else 1.0) ** 2
                   * tip * (1.0 if j["type"] == "prismatic" else max(levers[i], 1e-3) ** 2)
                   for i, j in enumerate(hand.joints) if j["type"] != "fixed" and j["dof"] == dof)
        assert m.actuator_gainprm[a, 0] == pytest.approx(want, rel=1e-12)
        assert m.actuator_biasprm[a, 1] == pytest.approx(-want, rel=1e-12)
    joint_eq = [e for e in range(m.neq) if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT]
    np.testing.assert_allclose(m.eq_solref[joint_eq], [SCENE_PARAMS["mimic_solref"]] * len(joint_eq))
    distal = [i for i, j in enumerate(hand.joints) if j["mimic"] and j["name"].endswith("_distal")]
    assert len(distal) == 2
    # A step of the targets, the hand far from the object: 0.4 s (the approach's 100 steps).
    lo, hi = np.asarray(hand.lower), np.asarray(hand.upper)
    lo, hi = np.where(np.isfinite(lo), lo, -1.0), np.where(np.isfinite(hi), hi, 1.0)
    qa, qb = lo + 0.2 * (hi - lo), lo + 0.8 * (hi - lo)
    judge.reset(np.array([1.0, 1.0, 1.0, 0, 0, 0, 1]), qa)
    d.ctrl[:] = qb[judge.ctrl_dof]
    mujoco.mj_step(m, d, nstep=100)
    va, vb = joint_values(hand, qa), joint_values(hand, qb)
    for i in distal:
        left = (d.qpos[judge.joint_qadr[i]] - vb[i]) / (va[i] - vb[i])
        assert abs(left) < 0.05, (hand.joints[i]["name"], left)


@needs_mujoco
def test_object_mass_and_scene_parameters(three_finger):
    m = MjJudge(three_finger, BOX.vertices, BOX.faces, hand_meshes="hull").model
    assert m.body_mass[m.body("object").id] == pytest.approx(SCENE_PARAMS["object_mass"], rel=1e-12)
    assert m.opt.timestep == 0.004 and m.opt.impratio == 10 and m.opt.noslip_iterations == 2
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_GRAVITY
    assert m.narena >= SCENE_PARAMS["arena_bytes"]  # room for the contacts of a penetrating grasp
    assert np.all(m.geom_condim == 4) and np.allclose(m.geom_friction[:, :2], [0.6, 0.02])
    hand_geoms = m.geom_bodyid != m.body("object").id
    np.testing.assert_allclose(m.geom_solref[hand_geoms], [[0.005, 1.0]] * int(hand_geoms.sum()))
    np.testing.assert_allclose(m.geom_solimp[hand_geoms, :3], [[0.5, 0.99, 1e-4]] * int(hand_geoms.sum()))


@needs_mujoco
def test_convex_parts_are_cached_and_convex_meshes_are_their_hull(tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPD_CACHE", str(tmp_path))
    assert len(convex_parts(BOX.vertices, BOX.faces)) == 1
    assert not (tmp_path / "coacd").exists()  # a convex mesh needs no decomposition (nor cache)
    # An L of two boxes is concave: CoACD splits it, and the second call reads the cache.
    L = trimesh.boolean.union([trimesh.creation.box([0.04, 0.01, 0.01]),
                               trimesh.creation.box([0.01, 0.04, 0.01],
                                                    trimesh.transformations.translation_matrix([0.015, 0.015, 0]))],
                              engine="manifold")
    parts = convex_parts(L.vertices, L.faces)
    assert len(parts) >= 2
    assert len(list((tmp_path / "coacd").iterdir())) == 1
    again = convex_parts(L.vertices, L.faces)
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(parts, again))
    vol = sum(trimesh.Trimesh(v, f).convex_hull.volume for v, f in parts)
    assert vol == pytest.approx(L.volume, rel=0.1)


@needs_mujoco
def test_caged_box_holds_in_all_six_directions():
    hand, off = cage_hand(0.02)
    r = graspd.evaluate(grasp_at([off, 0, 0]), hand, BOX, metrics=("mj_hold",))
    assert all(k in r for k in MJ_KEYS)
    assert r["mj_hold_passed"] == 6 and r["mj_hold"] is True and r["mj_hold_first_failed"] is None
    assert list(r["mj_hold_by_direction"]) == list(HOLD_PROTOCOL["directions"])
    # The 0.5 mm gap and the soft contacts bound the motion far inside the 5 cm / 15 degrees.
    assert r["mj_hold_moved_cm"] < 0.5 and r["mj_hold_turned_deg"] < 5.0 and r["mj_penetration_mm"] == 0.0


@needs_mujoco
def test_hand_ten_cm_away_fails():
    hand = box_hand([("plate", (0.05, 0.05, 0.01), (0, 0, 0))])
    r = graspd.evaluate(grasp_at([0, 0, 0.12]), hand, BOX, metrics=("mj_hold",))
    assert r["mj_hold_passed"] == 0 and r["mj_hold"] is False and r["mj_hold_first_failed"] == "-x"
    assert r["mj_contacts"] == 0
    # Free flight under 10 m/s^2 until the first check past 5 cm (every 50 steps of 4 ms).
    for d in r["mj_hold_by_direction"].values():
        assert d["moved_cm"] > 5.0 and not d["passed"]


VICE = ("<robot name='vice'>"
        "<link name='a'><collision><geometry><box size='0.005 0.05 0.05'/></geometry></collision></link>"
        "<link name='b'><collision><geometry><box size='0.005 0.05 0.05'/></geometry></collision></link>"
        "<joint name='slide' type='prismatic'><parent link='a'/><child link='b'/><origin xyz='-0.06 0 0'/>"
        "<axis xyz='1 0 0'/><limit lower='0' upper='0.05'/></joint></robot>")


@pytest.fixture(scope="module")
def vice():
    if mujoco is None:
        pytest.skip("needs the mujoco extra")
    """Two 5 x 5 cm plates, 6 cm apart at q = 0, the second sliding 0..5 cm toward the first:
    on the 4 cm box at the origin it touches at q = 15 mm."""
    hand = graspd.Hand.from_urdf_string(VICE, n_points=0)
    return hand, MjJudge(hand, BOX.vertices, BOX.faces)


@needs_mujoco
def test_squeezing_grasp_holds_and_the_same_grasp_opened_by_half_fails(vice):
    hand, judge = vice
    base = np.array([0.0225, 0, 0, 0, 0, 0, 1.0])  # plate a's inner face on the box's +x face
    # pre-grasp 1 cm open, grasp touching, squeeze 15 mm further (1.8 N at 120 N/m on each side:
    # friction 2 x 0.6 x 1.8 N > the 1 N push)
    r = judge.hold(base, [0.005], [0.015], [0.030])
    assert r["mj_hold_passed"] == 6 and r["mj_hold"] and r["mj_contacts"] == 2
    assert r["mj_hold_moved_cm"] < 1.0
    half = judge.hold(base, [0.0025], [0.0075], [0.015])  # every joint half-way back to 0
    # It squeezes no more than touching: only the pushes into a plate (+-x) can hold.
    assert not half["mj_hold"] and half["mj_hold_first_failed"] == "-y"
    assert not any(half["mj_hold_by_direction"][k]["passed"] for k in ("-y", "+y", "-z", "+z"))
    # Without a squeeze (the grasp's pose for all three) nothing presses: the push wins.
    none = judge.hold(base, [0.015], [0.015], [0.015])
    assert not none["mj_hold"]
    # The judge is reused: the same grasp again gives the same figures.
    again = judge.hold(base, [0.005], [0.015], [0.030])
    assert again["mj_hold_by_direction"] == r["mj_hold_by_direction"]


@needs_mujoco
def test_tip_stiffness_sets_the_squeeze_force(vice):
    hand, _ = vice
    base = np.array([0.0225, 0, 0, 0, 0, 0, 1.0])
    # A squeeze of 5 mm: 0.6 N a side at 120 N/m, friction 2 x 0.6 x 0.6 N < the 1 N push; four
    # times stiffer, 2.4 N a side, it holds (docs/evaluation.md#grippers-and-the-gains).
    soft = MjJudge(hand, BOX.vertices, BOX.faces).hold(base, [0.005], [0.015], [0.020])
    stiff_judge = MjJudge(hand, BOX.vertices, BOX.faces, tip_stiffness=480.0)
    stiff = stiff_judge.hold(base, [0.005], [0.015], [0.020])
    assert not soft["mj_hold"] and stiff["mj_hold"]
    assert stiff["mj_hold_params"]["tip_stiffness"] == 480.0 and soft["mj_hold_params"]["tip_stiffness"] == 120.0
    assert stiff_judge.model.actuator_gainprm[0, 0] == 480.0  # prismatic: kp = the tip stiffness
    for bad in (0.0, -1.0, float("nan"), "stiff"):
        with pytest.raises(graspd.GraspdError, match="mj_tip_stiffness"):
            MjJudge(hand, BOX.vertices, BOX.faces, tip_stiffness=bad)


@needs_mujoco
def test_deep_pre_grasp_is_rejected(vice):
    hand, judge = vice
    r = judge.hold(np.array([0.0225, 0, 0, 0, 0, 0, 1.0]), [0.03], [0.03], [0.03])  # 15 mm into the box
    assert r["mj_penetration_mm"] == pytest.approx(15.0, abs=0.5)
    assert r["mj_hold_passed"] == 0 and r["mj_hold_rejected"] == "pre-grasp penetration"


@pytest.mark.parametrize("module", ["mujoco", "coacd"])
def test_missing_mujoco_is_a_graspd_error(monkeypatch, module):
    monkeypatch.setitem(sys.modules, module, None)  # import <module> raises ImportError
    hand, off = cage_hand(0.02)
    with pytest.raises(graspd.GraspdError, match=r"pip install 'graspd\[mujoco\]'"):
        graspd.evaluate(grasp_at([off, 0, 0]), hand, BOX, metrics=("mj_hold",))


@needs_mujoco
def test_cli_eval_metrics_mj_hold(tmp_path, plates_urdf):
    import json
    import subprocess

    trimesh.creation.box(extents=[0.04, 0.04, 0.04]).export(tmp_path / "box.obj")
    off = 0.02 + 0.0025 - 0.0003  # the plates 0.3 mm into the box on both sides
    grasps = [graspd.Grasp([off, 0, 0], [0, 0, 0, 1.0], {"slide": 0.06 - 2 * off}, id="squeeze"),
              graspd.Grasp([off + 0.1, 0, 0], [0, 0, 0, 1.0], {"slide": 0.0}, id="open")]
    path = tmp_path / "grasps.json"
    graspd.save_grasps(path, {"urdf": "plates.urdf", "base_link": None, "geometry": "collision"},
                       {"mesh": "box.obj", "scale": 1.0}, grasps)
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-m", "graspd", "eval", str(path), "--metrics", "mj_hold", "-o", str(out),
                          "-q", "-j", "2", "--mj-tip-stiffness", "130"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "MuJoCo hold rate" in res.stdout.splitlines()[1]
    recs = {r["id"]: r for r in json.loads((out / "records.json").read_text())}
    assert all(r["mj_hold_params"]["tip_stiffness"] == 130.0 for r in recs.values())
    # 0.6 mm of press at 130 N/m is 0.08 N: the pushes into a plate hold, the sideways ones slip.
    assert recs["squeeze"]["mj_hold_by_direction"]["+x"]["passed"] and not recs["squeeze"]["mj_hold"]
    assert recs["open"]["mj_hold_passed"] == 0 and recs["open"]["mj_contacts"] == 0
    assert "mj_hold_passed,mj_hold" in (out / "grasps.csv").read_text().splitlines()[0]


@needs_mujoco
def test_one_approach_restored_per_direction_equals_six_separate_runs(vice, monkeypatch):
    hand, judge = vice
    monkeypatch.setitem(HOLD_PROTOCOL, "settle_stop", False)
    base, qs = np.array([0.0225, 0, 0, 0, 0, 0, 1.0]), ([0.005], [0.015], [0.022])
    r = judge.hold(base, *qs)
    m, d, P = judge.model, judge.data, HOLD_PROTOCOL
    for name, direction in (("+y", (0, 1, 0)), ("-z", (0, 0, -1))):
        judge.reset(base, qs[0])
        c0 = judge._object_state()[0]
        judge._drive(qs[0], qs[1])
        judge._drive(qs[1], qs[2])
        d.xfrc_applied[judge.obj_body, :3] = P["acceleration"] * m.body_mass[judge.obj_body] * np.array(direction)
        for _ in range(P["hold_outer"]):
            mujoco.mj_step(m, d, nstep=P["hold_inner"])
            moved = np.linalg.norm(judge._object_state()[0] - c0)
            if moved >= P["max_translation"]:
                break
        assert r["mj_hold_by_direction"][name]["moved_cm"] == 100.0 * moved  # bit for bit


@needs_mujoco
def test_pre_grasp_and_squeeze_come_from_the_grasp_or_the_rule(vice, tmp_path):
    hand = graspd.Hand.from_urdf_string(VICE, n_points=400)  # the rule needs contact points
    assert graspd.InferredHand.of(hand).close_sign.tolist() == [1]
    g = dict(base_position=[0.0225, 0, 0], base_quaternion_xyzw=[0, 0, 0, 1], joint_positions={"slide": 0.015})
    # The grasp's own poses ("file"): 1 cm open, 15 mm squeeze: it holds.
    own = dict(g, pregrasp_joint_positions={"slide": 0.005}, squeeze_joint_positions={"slide": 0.03})
    r = graspd.evaluate(own, hand, BOX, metrics=("mj_hold",))
    assert r["mj_approach"] == "file" and r["mj_hold"]
    # Without them, the rule on the evaluation's grid without its least travel: 5% of the 15 mm
    # way out, 40% in: 6 mm of squeeze, 0.72 N a plate, friction 2 x 0.6 x 0.72 N, too little
    # against the 1 N push sideways.
    r = graspd.evaluate(g, hand, BOX, metrics=("mj_hold",), squeeze_travel=0.0)
    assert r["mj_approach"] == "computed" and r["mj_penetration_mm"] == 0.0 and not r["mj_hold"]
    # The rule as it is: the plate travels at least 2 cm past the grasp (2.4 N): it holds.
    r = graspd.evaluate(g, hand, BOX, metrics=("mj_hold",))
    assert r["mj_approach"] == "computed" and r["mj_hold"]
    # The rule with the whole way as squeeze (15 mm, as the file's) holds, even over the file's poses.
    r = graspd.evaluate(own, hand, BOX, metrics=("mj_hold",), approach="compute", squeeze=1.0)
    assert r["mj_approach"] == "computed" and r["mj_hold"]
    # A hand loaded without contact points (as evaluate_file loads hands) is reloaded with them for
    # the rule: the same verdict.
    path = tmp_path / "vice.urdf"
    path.write_text(VICE)
    bare = graspd.Hand.from_urdf(str(path), n_points=0)
    r = graspd.evaluate(g, bare, BOX, metrics=("mj_hold",), approach="compute", squeeze=1.0)
    assert r["mj_approach"] == "computed" and r["mj_hold"]
