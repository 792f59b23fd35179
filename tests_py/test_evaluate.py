"""Grasp evaluation with known answers: IV, CA, epsilon / Vol, SD and the hold test,
the grasp file, the CLI and bad input."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import trimesh

import graspd
from graspd.evaluate import epsilon_and_volume

IDENTITY = [0.0, 0.0, 0.0, 1.0]


def box_hand(links):
    """A 'hand' of fixed box links: links = [(name, size (3), xyz (3))]; root is the first."""
    parts = ["<robot name='boxes'>"]
    for name, size, _ in links:
        parts.append(f"<link name='{name}'><collision><geometry><box size='{size[0]} {size[1]} {size[2]}'/>"
                     "</geometry></collision></link>")
    for name, _, xyz in links[1:]:
        parts.append(f"<joint name='j_{name}' type='fixed'><parent link='{links[0][0]}'/><child link='{name}'/>"
                     f"<origin xyz='{xyz[0]} {xyz[1]} {xyz[2]}'/></joint>")
    parts.append("</robot>")
    return graspd.Hand.from_urdf_string("".join(parts), n_points=0)


def grasp_at(pos, quat=IDENTITY, joints=None):
    return graspd.Grasp(list(pos), list(quat), joints or {})


def test_iv_of_two_overlapping_boxes():
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])  # [-0.02, 0.02]^3
    hand = box_hand([("b", (0.03, 0.02, 0.025), (0, 0, 0))])
    # Hand box x in [0.0073, 0.0373]: overlap 0.0127 x 0.02 x 0.025 m.
    r = graspd.evaluate(grasp_at([0.0223, 0.0011, -0.0013]), hand, obj, metrics=("iv", "iv_exact"))
    exact = 0.0127 * 0.02 * 0.025 * 1e6
    assert r["iv_cm3"] == pytest.approx(exact, rel=0.03)
    assert r["iv_exact_cm3"] == pytest.approx(exact, rel=1e-4)
    # Apart: nothing.
    r = graspd.evaluate(grasp_at([0.2, 0, 0]), hand, obj, metrics=("iv", "iv_exact"))
    assert r["iv_cm3"] == 0 and r["iv_exact_cm3"] == pytest.approx(0, abs=1e-9)


def test_ca_of_a_plate_pressed_onto_a_box_face():
    obj = trimesh.creation.box(extents=[0.06, 0.06, 0.06])
    obj.apply_translation([0, 0, 0.0002])  # top face at z = 0.0302, off the voxel lattice
    hand = box_hand([("plate", (0.02, 0.03, 0.004), (0, 0, 0))])
    pressed = graspd.evaluate(grasp_at([0.0003, -0.0004, 0.0302 + 0.002 - 0.0003]), hand, obj,
                              metrics=("ca", "iv"))
    # 6 cm^2 of face contact. Voxel counting (the paper's method) rounds outward: the plate
    # covers 21 x 31 voxel columns (6.51 cm^2) and its rim adds at most one ring above the face
    # whose centres are within the 0.5 mm tolerance (2 (21 + 31) - 4 voxels = 1.00 cm^2).
    assert 6.0 <= pressed["ca_cm2"] <= 6.51 + 1.0 + 1e-9
    assert pressed["iv_cm3"] == pytest.approx(0.02 * 0.03 * 0.0003 * 1e6, abs=0.25)
    lifted = graspd.evaluate(grasp_at([0, 0, 0.0302 + 0.002 + 0.002]), hand, obj, metrics=("ca",))
    assert lifted["ca_cm2"] == 0


def test_epsilon_of_known_wrench_sets():
    # The cross-polytope conv{+-e_i}: inradius 1/sqrt(6), volume 2^6 / 6!.
    W = np.concatenate([np.eye(6), -np.eye(6)])
    eps, vol = epsilon_and_volume(W)
    assert eps == pytest.approx(1 / math.sqrt(6), rel=1e-9)
    assert vol == pytest.approx(64 / 720, rel=1e-9)
    # Shifted so the origin is outside: 0.
    assert epsilon_and_volume(W + 2.0)[0] == 0.0
    # Flat (5-D) sets: 0.
    assert epsilon_and_volume(np.concatenate([np.eye(6)[:5], -np.eye(6)[:5]]))[0] == 0.0


def squeeze_hand(gap):
    """Two plates squeezing a 4 cm box on its +-x faces, each pressed `gap` m in."""
    off = 0.02 + 0.0025 - gap
    return box_hand([("root", (0.005, 0.05, 0.05), (0, 0, 0)), ("other", (0.005, 0.05, 0.05), (-2 * off, 0, 0))]), off


def test_epsilon_one_sided_is_zero_and_antipodal_is_positive():
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    one = box_hand([("plate", (0.05, 0.05, 0.005), (0, 0, 0))])
    r = graspd.evaluate(grasp_at([0, 0, 0.02 + 0.0025 - 0.0003]), one, obj, metrics=("epsilon",))
    assert r["num_contacts"] > 4 and r["epsilon"] == 0.0
    hand, off = squeeze_hand(0.0003)
    r = graspd.evaluate(grasp_at([off, 0, 0]), hand, obj, metrics=("epsilon",))
    assert r["epsilon"] > 0.01 and r["volume"] > 0
    # Independent check of the hull: min over random unit directions u of max_i u . w_i is an
    # upper bound of the inradius that tightens with more directions.
    from graspd.evaluate import _make_context, _posed, _surface_samples, contacts, grasp_wrenches

    from graspd.evaluate import DEFAULTS

    ctx = _make_context(hand, graspd.ExactMesh.from_trimesh(obj), "box", dict(DEFAULTS))
    T, hv, hf = _posed(ctx, grasp_at([off, 0, 0]).base_pose(), np.zeros(0))
    cp, nrm = contacts(ctx, *_surface_samples(hv, hf, ctx))
    assert np.allclose(np.abs(nrm[:, 0]), 1.0)  # contacts on the two squeezed faces
    W = grasp_wrenches(cp, nrm, ctx.com, ctx.char_length, 0.8, 8)
    u = np.random.default_rng(0).normal(size=(200000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    sampled = np.min(np.max(u @ W.T, axis=1))
    assert r["epsilon"] <= sampled + 1e-12 and sampled <= 1.15 * r["epsilon"]


def test_epsilon_is_invariant_to_the_object_pose():
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    hand, off = squeeze_hand(0.0003)
    base = np.array([off, 0, 0, 0, 0, 0, 1.0])
    r0 = graspd.evaluate(grasp_at(base[:3]), hand, obj, metrics=("epsilon",))
    from scipy.spatial.transform import Rotation

    def moved_by(R, t):
        m = obj.copy()
        m.apply_transform(np.block([[R.as_matrix(), t[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]]))
        return graspd.evaluate(grasp_at(R.apply(base[:3]) + t, R.as_quat()), hand, m, metrics=("epsilon",))

    # Translated: the same contacts and wrenches.
    r1 = moved_by(Rotation.identity(), np.array([0.3, -0.1, 0.05]))
    assert r1["num_contacts"] == r0["num_contacts"]
    assert r1["epsilon"] == pytest.approx(r0["epsilon"], rel=1e-6)
    assert r1["volume"] == pytest.approx(r0["volume"], rel=1e-6)
    # Rotated: the same contacts; only the friction pyramid's edges turn about each normal
    # (their azimuth is fixed in the object frame), which moves epsilon by well under 2%.
    r2 = moved_by(Rotation.from_euler("xyz", [0.4, -0.7, 1.1]), np.array([0.3, -0.1, 0.05]))
    assert r2["num_contacts"] == r0["num_contacts"]
    assert r2["epsilon"] == pytest.approx(r0["epsilon"], rel=2e-2)


def cage_hand(half, gap=0.0005, t=0.005):
    s = 2 * (half + t)
    off = half + t / 2 + gap
    links = [("px", (t, s, s), (0, 0, 0))]
    for name, xyz, size in [("nx", (-2 * off, 0, 0), (t, s, s)), ("py", (-off, off, 0), (s, t, s)),
                            ("ny", (-off, -off, 0), (s, t, s)), ("pz", (-off, 0, off), (s, s, t)),
                            ("nz", (-off, 0, -off), (s, s, t))]:
        links.append((name, size, xyz))
    return box_hand(links), off


def test_sd_and_hold_caged_object_stays():
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    hand, off = cage_hand(0.02)
    r = graspd.evaluate(grasp_at([off, 0, 0]), hand, obj, metrics=("sd", "hold"))
    assert r["sd_cm"] < 0.5 and r["sd_max_cm"] < 0.5
    assert r["hold_passed"] == 6 and r["hold"] is True
    # The hold test's hand is one static body per plate with separating-axis contacts: the
    # 0.5 mm gap bounds the motion (one concave mesh lets the box move ~2 mm and turn ~3
    # degrees: Bullet keeps at most 4 contact points per pair of bodies).
    assert r["hold_params"]["hand_bodies"] == "one per link geometry element" and r["hold_params"]["contact"] == "SAT"
    for d in r["hold_by_direction"].values():
        assert d["moved_cm"] < 0.1 and d["turned_deg"] < 1.0


def test_hold_test_bodies_are_the_urdf_elements_with_exact_spheres(allegro):
    from graspd import sim

    ev = sys.modules["graspd.evaluate"]
    ctx = ev._make_context(allegro, ev._as_mesh(trimesh.creation.icosphere(2, 0.04), 1.0)[0], "s", dict(ev.DEFAULTS))
    rng = np.random.default_rng(3)
    base = np.r_[rng.normal(size=3) * 0.05, rng.normal(size=4)]
    base[3:] /= np.linalg.norm(base[3:])
    q = allegro.lower + rng.uniform(0.2, 0.8, allegro.num_dofs) * (allegro.upper - allegro.lower)
    T, hv, hf = ev._posed(ctx, base, q)
    parts = ev._hold_parts(ctx, T)
    spheres = [p["sphere"] for p in parts if "sphere" in p]
    meshes = [p["mesh"] for p in parts if "mesh" in p]
    assert len(spheres) == 4 and len(meshes) == len(parts) - 4
    # Each sphere: the tessellated tip's vertices lie on it.
    for c, r in spheres:
        d = np.linalg.norm(hv - c, axis=1)
        assert np.sum(np.abs(d - r) < 1e-12) == 642
    # The meshes and the spheres' tessellations together are the posed hand mesh.
    assert sum(len(f) for _, f in meshes) + 4 * 1280 == len(hf)
    assert all(f.min() == 0 and f.max() == len(v) - 1 for v, f in meshes)
    # A box caged by spheres (four on each face, 2 mm away) stays put in the hold test. (At
    # 0.5 mm the spheres start inside the V-HACD hull, 0.3 mm larger than the box, plus
    # Bullet's ~1 mm collision margin, and the squeeze turns the box by 20 degrees.)
    c = 0.022 + 0.01
    xml = ["<robot name='balls'><link name='cage'>"]
    for axis in range(3):
        for sign in (-1, 1):
            for a in (-0.01, 0.01):
                for b in (-0.01, 0.01):
                    xyz = np.zeros(3)
                    xyz[axis] = sign * c
                    xyz[(axis + 1) % 3], xyz[(axis + 2) % 3] = a, b
                    xml.append(f"<collision><origin xyz='{xyz[0]} {xyz[1]} {xyz[2]}'/>"
                               "<geometry><sphere radius='0.01'/></geometry></collision>")
    xml.append("</link></robot>")
    balls = graspd.Hand.from_urdf_string("".join(xml), n_points=0)
    assert [s["type"] for s in balls.link_shapes(0)] == ["sphere"] * 24
    r = graspd.evaluate(grasp_at([0, 0, 0]), balls, trimesh.creation.box(extents=[0.04] * 3), metrics=("hold",))
    assert r["hold_passed"] == 6
    for d in r["hold_by_direction"].values():
        assert d["moved_cm"] < 0.3 and d["turned_deg"] < 1.0
    assert sim.HOLD_PARAMS["hand_bodies"] == r["hold_params"]["hand_bodies"]


def test_sd_and_hold_object_falls_when_the_hand_is_away():
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    hand = box_hand([("plate", (0.05, 0.05, 0.01), (0, 0, 0))])
    r = graspd.evaluate(grasp_at([0, 0, 0.12]), hand, obj, metrics=("sd", "hold"))
    # Free fall over 35 steps of semi-implicit Euler: g dt^2 N (N + 1) / 2.
    dt, N = 1 / 240, 35
    free = 9.8 * dt * dt * N * (N + 1) / 2 * 100
    assert r["sd_cm"] == pytest.approx(free, rel=0.03)
    assert r["hold_passed"] == 0 and r["hold"] is False


def test_grasp_file_cli_and_pool(tmp_path, plates_urdf):
    obj_path = tmp_path / "box.obj"
    trimesh.creation.box(extents=[0.04, 0.04, 0.04]).export(obj_path)
    urdf = plates_urdf
    off = 0.02 + 0.0025 - 0.0003
    grasps = [graspd.Grasp([off, 0, 0], IDENTITY, {"slide": 0.06 - 2 * off}, id="squeeze"),
              graspd.Grasp([off + 0.1, 0, 0], IDENTITY, {"slide": 0.0}, id="open")]
    path = tmp_path / "grasps.json"
    graspd.save_grasps(path, {"urdf": "plates.urdf", "base_link": None, "geometry": "collision"},
                       {"mesh": "box.obj", "scale": 1.0}, grasps)
    gf = graspd.load_grasps(path)
    assert gf.hand["urdf"] == str(urdf) and gf.grasps[0].joint_positions == {"slide": pytest.approx(0.06 - 2 * off)}
    one = graspd.evaluate_file(path, metrics=("ca", "iv", "epsilon"), workers=1)
    two = graspd.evaluate_file(path, metrics=("ca", "iv", "epsilon"), workers=2)
    for a, b in zip(one, two):
        assert a["ca_cm2"] == b["ca_cm2"] and a["epsilon"] == b["epsilon"]
    assert one[0]["epsilon"] > 0 and one[1]["ca_cm2"] == 0
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-m", "graspd", "eval", str(path), "--top-k", "1", "-o", str(out), "-q",
                          "--render", "1", "--render-quality", "0.3", "--export", "obj"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    png = (out / "grasp_box_squeeze.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 1000
    assert (out / "hand_box_squeeze.obj").stat().st_size > 0
    assert "| box | 1 |" in res.stdout and "overall" in res.stdout
    csv = (out / "results.csv").read_text().splitlines()
    assert csv[0].startswith("object,grasps,CA [cm^2],IV [cm^3],CA/IV [cm^-1],epsilon,Vol,SD [cm],hold rate")
    recs = json.loads((out / "records.json").read_text())
    assert [r["id"] for r in recs] == ["squeeze"]  # the lower SD of the two


def test_bad_inputs(tmp_path, allegro):
    mug = graspd.assets.pybullet_data_path("objects/mug.obj")
    with pytest.raises(graspd.GraspdError, match="unknown joint 'finger_7'"):
        graspd.evaluate(grasp_at([0, 0, 0.2], joints={"finger_7": 0.1}), allegro, mug, metrics=("ca",))
    with pytest.raises(graspd.GraspdError, match="cannot open mesh file"):
        graspd.evaluate(grasp_at([0, 0, 0.2]), allegro, tmp_path / "missing.obj", metrics=("ca",))
    with pytest.raises(graspd.GraspdError, match="not finite"):
        graspd.evaluate({"base_position": [0, float("nan"), 0], "base_quaternion_xyzw": IDENTITY}, allegro, mug)
    with pytest.raises(graspd.GraspdError, match="missing field 'base_quaternion_xyzw'"):
        graspd.evaluate({"base_position": [0, 0, 0]}, allegro, mug)
    with pytest.raises(graspd.GraspdError, match="unknown metrics"):
        graspd.evaluate(grasp_at([0, 0, 0.2]), allegro, mug, metrics=("fun",))
    bad = tmp_path / "bad.json"
    bad.write_text("{ not json")
    with pytest.raises(graspd.GraspdError, match="not valid JSON"):
        graspd.load_grasps(bad)
    with pytest.raises(graspd.GraspdError, match="cannot read grasp file"):
        graspd.load_grasps(tmp_path / "nope.json")
    res = subprocess.run([sys.executable, "-m", "graspd", "eval", str(bad)], capture_output=True, text=True)
    assert res.returncode == 1 and "not valid JSON" in res.stderr


def test_objects_the_grid_refuses_are_evaluated_exactly():
    """A sheet thinner than a grid cell: the grid cannot sign it, the exact queries can."""
    sheet = trimesh.creation.box(extents=[0.1, 0.1, 0.0004])
    with pytest.raises(graspd.GraspdError):
        graspd.Object.from_mesh(sheet, resolution=96)
    hand = box_hand([("plate", (0.02, 0.02, 0.004), (0, 0, 0))])
    r = graspd.evaluate(grasp_at([0.0003, 0.0004, 0.0021]), hand, sheet, metrics=("ca", "iv"))
    assert 3.5 <= r["ca_cm2"] <= 5.5 and r["iv_cm3"] < 0.05


def test_render_shows_the_object():
    box = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    img = graspd.render_meshes([(box.vertices, box.faces, (1.0, 0.0, 0.0, 1.0))], None, size=(64, 48))
    assert img.shape == (48, 64, 3)
    red = (img[..., 0] > 120) & (img[..., 1] < 60) & (img[..., 2] < 60)
    assert 100 < red.sum() < 64 * 48  # the box fills part of the frame


def test_evaluation_counts_synthesis_constraint_status_where_grasps_carry_it():
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    hand = box_hand([("b", (0.03, 0.02, 0.025), (0, 0, 0))])

    def status(task, limit):
        return {"constraints": {"task": {"term": "task", "value": 1.0, "bound": 0.5, "met": task},
                                "limit": {"term": "limit", "value": 0.0, "bound": 1e-4, "met": limit}}}

    grasps = [graspd.Grasp([0.2, 0, 0], IDENTITY, {}, id=str(i), extra=e)
              for i, e in enumerate([status(True, True), status(False, True), status(False, True), {}])]
    recs = graspd.evaluate(grasps, hand, obj, metrics=("iv",))
    assert [r.get("task_met") for r in recs] == [True, False, False, None]
    row = graspd.summarize(recs)[-1]
    assert (row["task met"], row["task met of"], row["limit met"], row["grasps"]) == (1, 3, 3, 4)
    md = graspd.table_markdown(graspd.summarize(recs))
    assert md.splitlines()[0].endswith("| hold rate | task met | limit met |") and md.splitlines()[-1].endswith(
        "| 1 | 3 |")
    assert graspd.table_csv(graspd.summarize(recs)).splitlines()[0].endswith(",hold rate,task met,limit met")
    # Grasps without a status (files from before, or other tools): no columns, no counts.
    plain = graspd.summarize(recs[3:])
    assert plain[-1]["task met"] is None and "task met" not in graspd.table_markdown(plain)
