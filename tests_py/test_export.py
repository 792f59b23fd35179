"""Export to DexGraspBench (graspd.export, docs/grasp_format.md#export-to-dexgraspbench): the
.npy round trip, a user MJCF whose root body frame is not the URDF's, and our MuJoCo judge
against a minimal re-implementation of their fc_mocap loop on the exported files only."""

import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspd
from graspd.mj_scene import convex_parts

try:
    import coacd  # noqa: F401
    import mujoco
except ImportError:
    mujoco = None
pytestmark = pytest.mark.skipif(mujoco is None, reason="needs the mujoco extra (mujoco, coacd)")

DATA = Path(__file__).parent / "data"
THREE = DATA / "three_finger_hand.urdf"


def _grasp_file(tmp_path, urdf, grasps, mesh_extents=(0.02, 0.02, 0.02), scale=2.0, name="grasps.json"):
    """A version-2 grasp file on a box mesh of mesh_extents [mesh units] times `scale`."""
    trimesh.creation.box(extents=mesh_extents).export(tmp_path / "box.obj")
    path = tmp_path / name
    graspd.save_grasps(path, {"urdf": str(urdf), "base_link": None, "geometry": "collision"},
                       {"mesh": "box.obj", "scale": scale}, grasps)
    return path


def _random_grasps(hand, rng, n):
    lo = np.where(np.isfinite(hand.lower), hand.lower, -np.pi)
    hi = np.where(np.isfinite(hand.upper), hand.upper, np.pi)
    out = []
    for k in range(n):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        qs = [dict(zip(hand.joint_names, rng.uniform(lo, hi).tolist())) for _ in range(3)]
        out.append(graspd.Grasp(rng.uniform(-0.1, 0.1, 3).tolist(), quat.tolist(), qs[1], id=f"r{k}",
                                pregrasp_joint_positions=qs[0], squeeze_joint_positions=qs[2]))
    return out


def _joint_value(hand, j, q):
    """A URDF joint's value at dof values q (mimic: multiplier * driver + offset)."""
    return j["multiplier"] * q[j["dof"]] + j["offset"] if j["mimic"] else q[j["dof"]]


@pytest.fixture(scope="module")
def three_finger():
    return graspd.Hand.from_urdf(THREE, n_points=0)


@pytest.mark.parametrize("layout", ["qpos", "pose_qpos"])
def test_round_trip_through_the_npy_files(tmp_path, three_finger, layout):
    hand, rng = three_finger, np.random.default_rng(3)
    grasps = _random_grasps(hand, rng, 3)
    # a grasp without pre-grasp and squeeze (as in a version-1 file), in one of the two runs
    v1 = [graspd.Grasp([0.0, 0.0, 0.08], [0.0, 1.0, 0.0, 0.0], {"a_proximal": 0.3, "b_proximal": 0.3}, id="v1")]
    v1 = v1 if layout == "qpos" else []
    r = graspd.export_dexgraspbench(_grasp_file(tmp_path, THREE, grasps + v1), tmp_path / "out", layout=layout)
    # The layout: DIR/hand/<hand>.xml, DIR/object/box/{urdf/meshes, info}, DIR/grasp/box/<i>.npy.
    out = tmp_path / "out"
    assert r["hand_xml"] == str(out / "hand" / "three_finger_hand.xml")
    n = 3 + len(v1)
    assert [Path(p).relative_to(out).as_posix() for p, _ in r["grasps"]] == [f"grasp/box/{i}.npy" for i in range(n)]
    assert [i for _, i in r["grasps"]] == ["r0", "r1", "r2", "v1"][:n]
    model = mujoco.MjModel.from_xml_path(r["hand_xml"])  # the MJCF alone: no free joint
    names = [model.joint(k).name for k in range(model.njnt)]
    assert names == r["joint_names"] and model.nq == len(names) == 9  # every moving URDF joint, mimic ones too
    assert sorted(names) == sorted(j["name"] for j in hand.joints if j["type"] != "fixed")
    assert sorted(model.body(b).name for b in range(1, model.nbody)) == sorted(hand.link_names)
    assert r["link_error_m"] < 1e-12 and r["link_error_rad"] < 1e-12
    by_name = {j["name"]: j for j in hand.joints}
    for (path, gid), g in zip(r["grasps"], grasps + v1):
        d = np.load(path, allow_pickle=True).item()
        assert d["obj_path"] == str(out / "object" / "box") and d["obj_scale"] == 2.0 and d["graspd_id"] == gid
        np.testing.assert_array_equal(d["obj_pose"], [0, 0, 0, 1, 0, 0, 0])
        if g.pregrasp_joint_positions is None:  # version 1: graspd.approach_poses' poses
            hp = graspd.Hand.from_urdf(THREE, n_points=3000)  # the export's hand: contact points for the rule
            grid = graspd.Object.from_mesh(tmp_path / "box.obj", scale=2.0, resolution=96, padding=0.01)
            a = graspd.approach_poses(hp, grid, g.base_pose(), hand.q_from_dict(g.joint_positions))
            g.pregrasp_joint_positions = dict(zip(hand.joint_names, a.pregrasp[0]))
            g.squeeze_joint_positions = dict(zip(hand.joint_names, a.squeeze[0]))
            assert not np.array_equal(a.pregrasp[0], a.squeeze[0])
        for key, jp in (("pregrasp", g.pregrasp_joint_positions), ("grasp", g.joint_positions),
                        ("squeeze", g.squeeze_joint_positions)):
            if layout == "qpos":
                qpos = d[f"{key}_qpos"]
            else:
                assert d[f"{key}_pose"].shape == (7,) and d[f"{key}_qpos"].shape == (9,)
                qpos = np.r_[d[f"{key}_pose"], d[f"{key}_qpos"]]
            assert qpos.shape == (7 + 9,) and qpos.dtype == np.float64
            # Back to graspd: root position, quaternion w, x, y, z -> x, y, z, w; joints by the MJCF's names.
            base = np.r_[qpos[:3], qpos[4:7], qpos[3]]
            want = np.asarray(g.base_pose())
            np.testing.assert_allclose(base, np.r_[want[:3], want[3:] / np.linalg.norm(want[3:])], atol=1e-12, rtol=0)
            q = hand.q_from_dict(jp)
            for n, v in zip(names, qpos[7:]):
                assert abs(v - _joint_value(hand, by_name[n], q)) < 1e-12, (key, n)
        if layout == "qpos":
            np.testing.assert_array_equal(d["init_qpos"], d["pregrasp_qpos"])
        else:
            assert "init_qpos" not in d
    # The object: pieces at scale 1 that their loader (mesh scale = obj_scale) brings to the judge's.
    judge_mesh = graspd.ExactMesh.from_file(tmp_path / "box.obj", 2.0)  # the judge's (graspd.evaluate)
    judge_parts = convex_parts(judge_mesh.vertices, judge_mesh.faces)
    pieces = sorted((out / "object" / "box" / "urdf" / "meshes").iterdir())
    assert [p.name for p in pieces] == [f"convex_piece_{k}.obj" for k in range(len(judge_parts))]
    for p, (pv, _) in zip(pieces, judge_parts):
        np.testing.assert_allclose(trimesh.load(p, process=False).vertices * 2.0, pv, atol=1e-12)
    # Their density rule (base.py) gives 0.1 kg at obj_scale for their obj_mass 0.1.
    info = json.loads((out / "object" / "box" / "info" / "simplified.json").read_text())
    coef = info["mass"] / (info["density"] * info["scale"] ** 3)
    density = 0.1 / (coef * 2.0 ** 3)
    assert density * 0.04 ** 3 == pytest.approx(0.1, rel=1e-6)


def _their_scene(hand_xml, obj_path, obj_scale, obj_mass=0.1):
    """DexGraspBench's MjHO (src/util/hand_util.py, mocap mode, no floor) and base.py's density,
    from the exported files only. Returns (model, data, qpos2ctrl (nu, nv_hand))."""
    info = json.loads((Path(obj_path) / "info" / "simplified.json").read_text())
    obj_coef = info["mass"] / (info["density"] * info["scale"] ** 3)
    density = obj_mass / (obj_coef * obj_scale ** 3)
    spec = mujoco.MjSpec()
    spec.meshdir = str(Path(obj_path).parents[2])  # their repo root; our paths are absolute
    spec.option.timestep = 0.004
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.disableflags = mujoco.mjtDisableBit.mjDSBL_GRAVITY
    child = mujoco.MjSpec.from_file(str(hand_xml))
    for m in child.meshes:
        m.file = os.path.join(os.path.dirname(hand_xml), child.meshdir, m.file)
    child.meshdir = spec.meshdir
    for g in child.geoms:
        g.solimp[:3] = [0.5, 0.99, 0.0001]
        g.solref[:2] = [0.005, 1]
    world = spec.worldbody.add_frame().attach_body(child.worldbody, "child-", "")
    world.add_freejoint(name="hand_freejoint")
    spec.worldbody.add_body(name="mocap_body", mocap=True)
    weld = spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1="mocap_body", name2="child-world",
                             objtype=mujoco.mjtObj.mjOBJ_BODY, solimp=[0.9, 0.95, 0.001, 0.5, 2])
    weld.data[:] = 0  # relative pose from qpos0 (their zero quaternion), torquescale 1
    weld.data[10] = 1
    body = spec.worldbody.add_body(name="object")
    body.add_freejoint(name="obj_freejoint")
    folder = os.path.join(obj_path, "urdf/meshes")
    for file in os.listdir(folder):
        mesh = file.replace(".obj", "")
        spec.add_mesh(name=mesh, file=os.path.join(folder, file), scale=[obj_scale] * 3)
        body.add_geom(name=f"object_visual_{mesh}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh, density=0,
                      contype=0, conaffinity=0)
        body.add_geom(name=f"object_collision_{mesh}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh,
                      density=density)
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.noslip_iterations = 2
    spec.option.impratio = 10
    for g in spec.geoms:
        g.friction[:2] = [0.6, 0.02]
        g.condim = 4
    spec.add_key()
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nu, model.nv))
    mujoco.mju_sparse2dense(M, data.actuator_moment, data.moment_rownnz, data.moment_rowadr, data.moment_colind)
    assert model.body(model.nbody - 1).name == "object"  # their xfrc_applied[-1]
    return model, data, M[:, :-6]


def _delta(q1, q2):
    """np_get_delta_qpos: position change [m] and rotation [deg] between two free-joint qpos."""
    rel = np.empty(4)
    mujoco.mju_mulQuat(rel, q2[3:], q1[3:] * [1, -1, -1, -1])
    return np.linalg.norm(q1[:3] - q2[:3]), np.degrees(2 * np.arccos(min(1.0, abs(rel[0]))))


def _their_fc_mocap(scene, grasp, obj_mass=0.1):
    """fc_mocap.py's loop on one exported grasp: (success, delta_pos [m], delta_angle [deg])."""
    model, data, M = scene

    def reset(q):
        model.key_qpos[0] = np.r_[q, grasp["obj_pose"]]
        model.key_ctrl[0] = M[:, 6:] @ q[7:]
        model.key_qvel[0] = 0
        model.key_mpos[0], model.key_mquat[0] = q[:3], q[3:7]
        mujoco.mj_resetDataKeyframe(model, data, 0)
        mujoco.mj_forward(model, data)

    def interp(q1, q2):
        for c in np.linspace(M[:, 6:] @ q1[7:], M[:, 6:] @ q2[7:], 11)[1:]:
            data.mocap_pos[0], data.mocap_quat[0] = q2[:3], q2[3:7]  # the root pose is the same in all three
            data.ctrl[:] = c
            mujoco.mj_forward(model, data)
            mujoco.mj_step(model, data, nstep=10)

    assert model.nq == len(grasp["pregrasp_qpos"]) + 7  # the qpos layout their keyframe needs
    reset(grasp["init_qpos"])
    if data.ncon and np.min(data.contact.dist[:data.ncon]) < -0.01:
        return False, 100, 100
    pre = data.qpos[-7:].copy()
    for f in ([-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]):
        reset(grasp["pregrasp_qpos"])
        interp(grasp["pregrasp_qpos"], grasp["grasp_qpos"])
        interp(grasp["grasp_qpos"], grasp["squeeze_qpos"])
        data.xfrc_applied[-1] = 10 * np.r_[f, 0, 0, 0] * obj_mass
        for _ in range(10):
            mujoco.mj_step(model, data, nstep=50)
            dp, da = _delta(pre, data.qpos[-7:])
            ok = dp < 0.05 and da < 15
            if not ok:
                break
        if not ok:
            break
    dp, da = _delta(pre, data.qpos[-7:])
    return bool(dp < 0.05 and da < 15), dp, da


def _box_urdf(links):
    """test_evaluate.box_hand's URDF text: fixed box links [(name, size (3), xyz (3))]."""
    parts = ["<robot name='boxes'>"]
    parts += [f"<link name='{n}'><collision><geometry><box size='{s[0]} {s[1]} {s[2]}'/></geometry></collision>"
              "</link>" for n, s, _ in links]
    parts += [f"<joint name='j_{n}' type='fixed'><parent link='{links[0][0]}'/><child link='{n}'/>"
              f"<origin xyz='{x[0]} {x[1]} {x[2]}'/></joint>" for n, _, x in links[1:]]
    return "".join(parts) + "</robot>"


VICE = ("<robot name='vice'>"
        "<link name='a'><collision><geometry><box size='0.005 0.05 0.05'/></geometry></collision></link>"
        "<link name='b'><collision><geometry><box size='0.005 0.05 0.05'/></geometry></collision></link>"
        "<joint name='slide' type='prismatic'><parent link='a'/><child link='b'/><origin xyz='-0.06 0 0'/>"
        "<axis xyz='1 0 0'/><limit lower='0' upper='0.05'/></joint></robot>")


def _cage():
    half, gap, t = 0.02, 0.0005, 0.005
    s, off = 2 * (half + t), half + t / 2 + gap
    links = [("px", (t, s, s), (0, 0, 0))] + [
        (n, size, xyz) for n, xyz, size in [("nx", (-2 * off, 0, 0), (t, s, s)), ("py", (-off, off, 0), (s, t, s)),
                                            ("ny", (-off, -off, 0), (s, t, s)), ("pz", (-off, 0, off), (s, s, t)),
                                            ("nz", (-off, 0, -off), (s, s, t))]]
    return _box_urdf(links), off


def test_our_judge_and_their_loop_agree_on_the_exported_scene(tmp_path):
    from graspd.mj import MjJudge

    cage, off = _cage()
    I = [0, 0, 0, 1.0]
    # (hand URDF, grasps (base position, (pre, grasp, squeeze) of the one dof or None), expected verdict)
    cases = {
        "cage": (cage, [([off, 0, 0], None)], [True]),  # a caged 4 cm box holds
        "away": (_box_urdf([("plate", (0.05, 0.05, 0.01), (0, 0, 0))]), [([0, 0, 0.12], None)], [False]),
        # the vice squeezing 15 mm past touching holds; opened by half it slips sideways
        "vice": (VICE, [([0.0225, 0, 0], (0.005, 0.015, 0.030)), ([0.0225, 0, 0], (0.0025, 0.0075, 0.015))],
                 [True, False]),
    }
    box = trimesh.creation.box(extents=[0.02, 0.02, 0.02])  # at scale 2: the 4 cm box of test_mj
    for name, (urdf, grasps, expected) in cases.items():
        d = tmp_path / name
        d.mkdir()
        (d / "hand.urdf").write_text(urdf)
        hand = graspd.Hand.from_urdf(d / "hand.urdf", n_points=0)
        gs = [graspd.Grasp(pos, I, {"slide": qs[1]} if qs else {}, id=str(k),
                           pregrasp_joint_positions={"slide": qs[0]} if qs else {},
                           squeeze_joint_positions={"slide": qs[2]} if qs else {})
              for k, (pos, qs) in enumerate(grasps)]
        r = graspd.export_dexgraspbench(_grasp_file(d, d / "hand.urdf", gs), d / "out")
        scene = _their_scene(r["hand_xml"], r["objects"]["box"], 2.0)
        judge = MjJudge(hand, box.vertices * 2.0, box.faces)
        for (path, _), (pos, qs), want in zip(r["grasps"], grasps, expected):
            theirs, dp, da = _their_fc_mocap(scene, np.load(path, allow_pickle=True).item())
            q = [[v] for v in qs] if qs else [[], [], []]
            ours = judge.hold(np.r_[pos, I], *q)
            assert ours["mj_hold"] is want and theirs is want, (name, ours["mj_hold_by_direction"], dp, da)
            if want:  # held: both see the object barely move (we at its centre of mass, they at its origin)
                assert 100 * dp < 1.0 and ours["mj_hold_moved_cm"] < 1.0
            else:  # they stop at the first failed direction: the same figures as ours there (the box's
                # centre of mass is its origin up to float32 rounding; our restored approach is their rerun)
                first = ours["mj_hold_by_direction"][ours["mj_hold_first_failed"]]
                assert first["moved_cm"] == pytest.approx(100 * dp, abs=1e-4)  # 1 um: the mesh centre (float32)
                assert first["turned_deg"] == pytest.approx(da, abs=1e-5)


def test_user_mjcf_with_an_offset_root_is_compensated(tmp_path, three_finger):
    hand, rng = three_finger, np.random.default_rng(5)
    path = _grasp_file(tmp_path, THREE, _random_grasps(hand, rng, 3))
    r = graspd.export_dexgraspbench(path, tmp_path / "ours")
    # The user's MJCF: ours with the palm moved and turned in its world, under a mount body.
    tree = ET.parse(r["hand_xml"])
    world = tree.getroot().find("worldbody")
    palm = world.find("body")
    world.remove(palm)
    mount = ET.SubElement(world, "body", name="mount", pos="0.01 -0.02 0.03", quat="0.9 0.1 -0.3 0.2")
    palm.set("pos", "0.005 0 -0.04")
    palm.set("quat", "0.3 0.8 0.1 0.5")
    mount.append(palm)
    user = Path(r["hand_xml"]).with_name("user.xml")
    tree.write(user)
    ru = graspd.export_dexgraspbench(path, tmp_path / "user", mjcf=user)
    assert ru["hand_xml"] == str(user) and not (tmp_path / "user" / "hand").exists()
    assert np.linalg.norm(ru["root_offset"][:3]) > 0.03 and ru["link_error_m"] < 1e-9
    # Posed as their MjHO poses it (the MJCF's world on a free joint), every link is where graspd puts it.
    spec = mujoco.MjSpec()
    child = mujoco.MjSpec.from_file(str(user))
    spec.worldbody.add_frame().attach_body(child.worldbody, "child-", "").add_freejoint(name="hand_freejoint")
    m = spec.compile()
    d = mujoco.MjData(m)
    for (p, _), g in zip(ru["grasps"], graspd.load_grasps(path).grasps):
        d.qpos[:] = np.load(p, allow_pickle=True).item()["grasp_qpos"]
        mujoco.mj_kinematics(m, d)
        T = hand.link_poses_batch(g.base_pose(), hand.q_from_dict(g.joint_positions))
        for li, n in enumerate(hand.link_names):
            b = m.body(f"child-{n}").id
            np.testing.assert_allclose(d.xpos[b], T[li, :3, 3], atol=1e-9, rtol=0)
            np.testing.assert_allclose(d.xmat[b].reshape(3, 3), T[li, :3, :3], atol=1e-9, rtol=0)
        # and differs from our MJCF's qpos only in the root pose
        ours = np.load(Path(p.replace("/user/", "/ours/")), allow_pickle=True).item()["grasp_qpos"]
        np.testing.assert_array_equal(ours[7:], d.qpos[7:])
        assert np.abs(ours[:7] - d.qpos[:7]).max() > 1e-3
    # A joint or the root link missing by name: an error that names it.
    for what, old, new, msg in (("joint", "t_slide", "slider", "no joint named 't_slide'"),
                                ("body", "palm", "hand_palm", "no body named 'palm'")):
        bad = tmp_path / f"no_{what}.xml"
        bad.write_text(user.read_text().replace(f'name="{old}"', f'name="{new}"').replace(f'joint="{old}"',
                                                                                          f'joint="{new}"'))
        with pytest.raises(graspd.GraspdError, match=msg):
            graspd.export_dexgraspbench(path, tmp_path / "bad", mjcf=bad)


def test_cli_export(tmp_path, three_finger):
    path = _grasp_file(tmp_path, THREE, _random_grasps(three_finger, np.random.default_rng(1), 2))
    run = lambda *a: subprocess.run([sys.executable, "-m", "graspd", "export", *map(str, a)],  # noqa: E731
                                    capture_output=True, text=True)
    res = run(path, "--format", "dexgraspbench", "-o", tmp_path / "out")
    assert res.returncode == 0, res.stderr
    assert "2 grasps on box" in res.stdout and "a_spread" in res.stdout
    d = np.load(tmp_path / "out" / "grasp" / "box" / "1.npy", allow_pickle=True).item()
    assert d["grasp_qpos"].shape == (16,) and d["graspd_id"] == "r1"
    res = run(path, "--format", "dexgraspbench", "-o", tmp_path / "out2", "--mjcf", tmp_path / "none.xml")
    assert res.returncode == 1 and "cannot open the hand MJCF" in res.stderr
    res = run(path, "-o", tmp_path / "out3")
    assert res.returncode == 2 and "--format" in res.stderr


def test_mesh_links_are_files_their_loader_reads_and_the_scene_is_the_judges(tmp_path):
    """The Panda gripper (a mesh palm, box fingers, a mimic finger): their MjHO builds the hand
    from the written MJCF and its mesh files, and at an exported qpos every hand geom sits where
    the judge's scene puts it, with the same size, mass and contact parameters."""
    from graspd.mj import MjJudge

    share = graspd.assets.example_robot_data_share()
    urdf = Path(share) / "example-robot-data" / "robots" / "panda_description" / "urdf" / "panda.urdf"
    spec = {"urdf": str(urdf), "base_link": "panda_hand", "geometry": "collision", "package_dirs": [str(share)]}
    hand = graspd.Hand.from_urdf(urdf, base_link="panda_hand", n_points=0, package_dirs=[str(share)])
    trimesh.creation.box(extents=[0.02, 0.02, 0.02]).export(tmp_path / "box.obj")
    g = graspd.Grasp([0.01, -0.02, 0.15], [0.3, -0.2, 0.1, 0.9], {"panda_finger_joint1": 0.03}, id="p",
                     pregrasp_joint_positions={"panda_finger_joint1": 0.04},
                     squeeze_joint_positions={"panda_finger_joint1": 0.02})
    graspd.save_grasps(tmp_path / "g.json", spec, {"mesh": "box.obj", "scale": 2.0}, [g])
    r = graspd.export_dexgraspbench(tmp_path / "g.json", tmp_path / "out", hand_meshes="hull")
    assert r["joint_names"] == ["panda_finger_joint1", "panda_finger_joint2"]
    meshes = sorted(p.name for p in (tmp_path / "out" / "hand" / "meshes").iterdir())
    assert meshes and all(n.endswith(".obj") for n in meshes)
    model, data, M = _their_scene(r["hand_xml"], r["objects"]["box"], 2.0)
    np.testing.assert_array_equal(M[:, 6:], [[1.0, 0.0]])  # one actuator, on the driven finger
    box = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    judge = MjJudge(hand, box.vertices, box.faces, hand_meshes="hull")
    jm, jd = judge.model, judge.data
    data.qpos[:-7] = np.load(r["grasps"][0][0], allow_pickle=True).item()["grasp_qpos"]
    mujoco.mj_kinematics(model, data)
    judge.set_hand(g.base_pose(), hand.q_from_dict(g.joint_positions))
    mujoco.mj_kinematics(jm, jd)
    hand_geoms = [k for k in range(jm.ngeom) if jm.geom_bodyid[k] != judge.obj_body]
    assert len(hand_geoms) == sum(model.geom(k).name.startswith("child-") for k in range(model.ngeom)) > 0
    for k in hand_geoms:
        t = model.geom("child-" + jm.geom(k).name).id
        np.testing.assert_allclose(data.geom_xpos[t], jd.geom_xpos[k], atol=1e-9, rtol=0)
        np.testing.assert_allclose(data.geom_xmat[t], jd.geom_xmat[k], atol=1e-9, rtol=0)
        np.testing.assert_allclose(model.geom_size[t], jm.geom_size[k], rtol=1e-6)
        for f in ("geom_contype", "geom_conaffinity", "geom_condim", "geom_friction", "geom_solref", "geom_solimp"):
            np.testing.assert_array_equal(getattr(model, f)[t], getattr(jm, f)[k])
    np.testing.assert_allclose(model.body_subtreemass[model.body("child-world").id],
                               jm.body_subtreemass[judge.link_body[0]], rtol=1e-9)
    # The object: 0.1 kg from simplified.json's density at obj_scale (one convex piece: no overlaps).
    assert model.body_mass[model.nbody - 1] == pytest.approx(0.1, rel=1e-6)
