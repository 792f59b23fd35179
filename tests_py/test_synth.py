"""Synthesis from Python: the step-level objective (GraspEnergy) against finite differences,
hand frames and hand-specs, bad input, repeatability, the CLI, and a small end-to-end run
with a quality assertion (PyBullet SD)."""

import ctypes
import json
import subprocess
import sys
import threading

import numpy as np
import pytest
import trimesh

import graspd
from graspd import assets
from grid_file import without_mesh


@pytest.fixture(scope="module")
def hand1k():
    return graspd.Hand.from_urdf(assets.allegro_right_hand_urdf(), n_points=1000)


@pytest.fixture(scope="module")
def ball():
    m = trimesh.creation.icosphere(3, 0.04)
    return m, graspd.Object.from_mesh(m, resolution=64)


def test_energy_layout_and_gradient(hand1k, ball):
    _, obj = ball
    E = graspd.GraspEnergy(hand1k, obj, contact=graspd.ContactParams(alpha=0.0))  # exact gradient
    nd, np_ = hand1k.num_dofs, hand1k.num_points
    assert E.num_params == 7 + nd + np_
    assert E.layout["forces"] == slice(7 + nd, 7 + nd + np_)
    assert E.F_ref == pytest.approx(E.sim.mass * E.v_ref / E.sim.dt)
    rng = np.random.default_rng(3)
    x = E.initial_params([4], approach_distance=0.03)[0]
    x[7:7 + nd] += rng.uniform(0, 0.6, nd)
    x[7 + nd:] = rng.uniform(0, 2.0, np_)
    w = np.array([1.3, 0.7, 0.05, 1.0, 0.4, 0.0])
    r = 0.02
    terms, total, g = E.value_and_grad(x, w, r=r)
    assert terms[0] > 0 and terms[1] > 0 and total == pytest.approx(terms @ w)
    idx = list(range(7 + nd)) + list(rng.choice(np.arange(7 + nd, E.num_params), 8, replace=False))
    for i in idx:
        eps = 1e-9 if i < 3 else 1e-7
        xp, xm = x.copy(), x.copy()
        xp[i] += eps
        xm[i] -= eps
        fd = (E.value_and_grad(xp, w, r=r)[1] - E.value_and_grad(xm, w, r=r)[1]) / (2 * eps)
        assert fd == pytest.approx(g[i], rel=1e-4, abs=1e-6 * np.abs(g).max()), i
    # batched = one by one
    X = np.stack([x, x * 1.0 + np.r_[np.zeros(7), np.full(nd, 0.05), np.zeros(np_)]])
    tb, _, gb = E.value_and_grad(X, w, r=r)
    assert np.array_equal(tb[0], terms) and np.array_equal(gb[0], g)


def test_energy_bad_input(hand1k, ball):
    _, obj = ball
    E = graspd.GraspEnergy(hand1k, obj)
    x = E.initial_params([0])[0]
    bad = x.copy()
    bad[9] = np.nan
    with pytest.raises(graspd.GraspdError) as e:
        E.value_and_grad(bad)
    assert e.value.status == "NON_FINITE"
    bad = x.copy()
    bad[-1] = -1.0
    with pytest.raises(graspd.GraspdError, match="lambda must be >= 0"):
        E.value_and_grad(bad)
    with pytest.raises(graspd.GraspdError):
        E.value_and_grad(x[:-1])
    with pytest.raises(graspd.GraspdError, match="unknown disturbance"):
        graspd.GraspEnergy(hand1k, obj, disturbances="sideways")
    with pytest.raises(graspd.GraspdError, match="unknown synthesis option"):
        graspd.synthesize(hand1k, obj, num=1, steps=1, learning_rate=1)
    many = np.zeros((18, 6))
    many[1:, :3] = 0.01 * np.random.default_rng(0).normal(size=(17, 3))  # 17 friction evaluations
    with pytest.raises(graspd.GraspdError, match="at most 16"):
        graspd.GraspEnergy(hand1k, obj, disturbances=many).value_and_grad(x)


def test_object_sim_params(ball, tmp_path):
    m, obj = ball
    p = graspd.object_sim_params(obj, mass=2.0)  # closed mesh: its mass properties, scaled
    ref = graspd.SimParams.from_object(obj, mass=2.0)
    assert p.mass == 2.0
    np.testing.assert_allclose(p.com, ref.com, atol=1e-15)
    np.testing.assert_allclose(p.inertia, ref.inertia, rtol=1e-12)
    assert abs(p.length - ref.length) < 1e-15
    obj.save(tmp_path / "ball.sdf")  # a loaded grid keeps its mesh: the same mass properties
    q = graspd.object_sim_params(graspd.Object.load(tmp_path / "ball.sdf"), mass=2.0)
    assert (q.mass, q.com, q.inertia, q.length) == (p.mass, p.com, p.inertia, p.length)
    # A grid without a mesh (a file saved without one): a solid box of the mesh bounds.
    bare = graspd.Object.load(without_mesh(tmp_path / "ball.sdf", tmp_path / "bare.sdf"))
    b = graspd.object_sim_params(bare, mass=2.0, dt=2e-5)
    lo, hi = m.bounds
    e = hi - lo
    np.testing.assert_allclose(b.com, 0.5 * (lo + hi), atol=1e-12)
    np.testing.assert_allclose(np.diag(b.inertia), 2.0 / 12 * np.array([e[1] ** 2 + e[2] ** 2, e[0] ** 2 + e[2] ** 2,
                                                                        e[0] ** 2 + e[1] ** 2]), rtol=1e-9)
    assert b.dt == 2e-5 and abs(b.length - np.sqrt(np.trace(np.array(b.inertia)) / 4.0)) < 1e-15
    with pytest.raises(graspd.GraspdError, match="mass must be > 0"):
        graspd.object_sim_params(obj, mass=0.0)


def test_hand_frames(hand1k, tmp_path):
    d = graspd.HandFrame.default(hand1k)
    assert d.palm_link == "palm_link"
    assert d.normal[0] > 0.9  # the Allegro palm faces +x
    assert abs(d.normal @ d.finger) < 1e-9 and d.finger[2] > 0.9
    s = graspd.HandFrame.from_spec(hand1k, assets.allegro_right_hand_spec())
    assert s.open_q[hand1k.joint_names.index("joint_12.0")] == pytest.approx(0.6)
    with pytest.raises(graspd.GraspdError) as e:
        graspd.HandFrame.from_spec(hand1k, tmp_path / "missing.xml")
    assert e.value.status == "IO"
    p = tmp_path / "bad.xml"
    p.write_text('<graspd_hand_spec><palm link="wrist"/></graspd_hand_spec>')
    with pytest.raises(graspd.GraspdError, match="'wrist' is not in the hand") as e:
        graspd.HandFrame.from_spec(hand1k, p)
    assert e.value.status == "PARSE"


def test_synthesis_repeatable_and_batch_independent(hand1k, ball):
    _, obj = ball
    a = graspd.synthesize(hand1k, obj, num=2, steps=60, seed=7, history_every=20, threads=2)
    b = graspd.synthesize(hand1k, obj, seeds=[8], steps=60, history_every=20, threads=1)
    assert a[1].to_dict() == {**b[0].to_dict(), "synthesis": a[1].to_dict()["synthesis"]}
    hist = a[1].extra["history"]
    assert a[1].extra["seed"] == 8 and len(hist["values"]) == 3 and len(hist["joint_positions"][2]) == 16
    assert np.allclose(hist["base_pose"][2][:3], a[1].base_position, rtol=0, atol=0)
    assert a[0].base_position != a[1].base_position


def test_end_to_end_synthesis_quality(hand1k, ball):
    mesh, obj = ball
    gs = graspd.synthesize(hand1k, obj, num=2, steps=1500, seed=0, hand_spec=assets.allegro_right_hand_spec())
    for g in gs:
        assert g.extra["losses"]["task"] < 0.5  # started at 6/7 (nothing resists the motion)
    recs = graspd.evaluate(gs, hand1k, mesh, metrics=("ca", "sd"), workers=1)
    assert all(r["ca_cm2"] > 1.0 for r in recs)  # in contact
    assert min(r["sd_cm"] for r in recs) < 1.0  # held (free fall would be 10.7 cm)


def cli(*args):
    return subprocess.run([sys.executable, "-m", "graspd", *map(str, args)], capture_output=True, text=True)


def test_cli_synth(tmp_path):
    out = tmp_path / "g.json"
    mesh = tmp_path / "ball.stl"
    trimesh.creation.icosphere(2, 0.04).export(mesh)
    cmd = ["synth", "--hand", assets.allegro_right_hand_urdf(), "--hand-spec",
           assets.allegro_right_hand_spec(), "--object", str(mesh), "--num", "2", "--steps", "30", "--points", "500",
           "--resolution", "48", "--history-every", "10", "--out", str(out)]
    r = cli(*cmd)
    assert r.returncode == 0, r.stderr
    gf = graspd.load_grasps(out)
    assert len(gf.grasps) == 2 and gf.grasps[1].extra["seed"] == 1
    assert set(gf.grasps[0].extra["losses"]) == set(graspd.TERMS)
    assert len(json.loads(out.read_text())["grasps"][0]["history"]["values"]) == 3
    h = cli("synth", "--help").stdout
    for opt in ("--hand", "--hand-spec", "--object", "--scale", "--num", "--steps", "--seed", "--threads", "--out",
                "--no-relaxation", "--no-coarse-to-fine", "--no-leaky"):
        assert opt in h
    bad = cli("synth", "--hand", "nope.urdf", "--object", mesh, "--out", out)
    assert bad.returncode == 1 and "cannot open URDF file" in bad.stderr


def test_terms_and_disturbances_are_the_c_tables(hand1k, ball):
    from graspd import _capi, synth

    names = []
    while (n := _capi.lib.graspd_term_name(len(names))) is not None:
        names.append(n.decode())
    assert graspd.TERMS == tuple(names) == ("task", "phys", "range", "limit", "inter", "grasp")
    sets = []
    while (n := _capi.lib.graspd_disturbance_name(len(sets))) is not None:
        sets.append(n.decode())
    assert list(graspd.DISTURBANCES) == sets and {"axes", "axes+spin", "paper", "diagonals"} <= set(sets)
    for name, value in graspd.DISTURBANCES.items():
        if name == "axes+spin":
            assert value is None  # depends on the object (its radius of gyration)
        else:
            assert np.array_equal(value, synth.disturbance_set(name))
    # The table's values (independently of it): rest first, |v| = 0.01 sqrt(3) m/s.
    v = 0.01 * np.sqrt(3.0)
    axes = graspd.DISTURBANCES["axes"]
    assert axes.shape == (7, 6) and not axes[0].any()
    assert np.allclose(np.abs(axes[1:, :3]).sum(axis=1), v, rtol=0, atol=1e-17) and not axes[:, 3:].any()
    assert np.array_equal(graspd.DISTURBANCES["paper"], graspd.PAPER_INITIAL_VELOCITIES)
    # "axes+spin" per object: the spins scale with 1 / length.
    _, obj = ball
    e = graspd.GraspEnergy(hand1k, obj, disturbances="axes+spin")
    spin = synth.disturbance_set("axes+spin", e.sim.length)
    assert np.array_equal(e.initial, spin) and spin.shape == (13, 6)
    assert np.array_equal(spin[:7], axes)
    assert np.allclose(np.abs(spin[7:, 3:]).sum(axis=1) * e.sim.length, v, rtol=1e-15, atol=0)
    with pytest.raises(graspd.GraspdError, match="axes"):  # the message lists the known sets
        graspd.GraspEnergy(hand1k, obj, disturbances="nope")


def test_hand_frame_output_capacity(hand1k):
    from graspd import _capi

    c = _capi.HandFrameC()
    short = np.zeros(hand1k.num_dofs - 1)
    with pytest.raises(graspd.GraspdError, match="open_q holds 15 values; the hand has 16"):
        _capi.call(_capi.lib.graspd_hand_frame_default, hand1k._handle, ctypes.byref(c), short, short.size)
    with pytest.raises(graspd.GraspdError, match="open_q holds 15 values"):
        _capi.call(_capi.lib.graspd_hand_frame_from_spec, hand1k._handle,
                   _capi.encode(assets.allegro_right_hand_spec()), ctypes.byref(c), short, short.size)
    full = np.zeros(hand1k.num_dofs)
    _capi.call(_capi.lib.graspd_hand_frame_default, hand1k._handle, ctypes.byref(c), full, full.size)
    assert np.array_equal(full, graspd.HandFrame.default(hand1k).open_q)


def test_concurrent_synthesis_with_different_thread_counts(hand1k, ball):
    _, obj = ball
    kw = dict(num=3, steps=40, seed=11, progress=False)
    serial = {t: graspd.synthesize(hand1k, obj, threads=t, **kw) for t in (1, 2)}
    got, errors = {}, []

    def run(t):
        try:
            for _ in range(2):
                got.setdefault(t, []).append(graspd.synthesize(hand1k, obj, threads=t, **kw))
        except BaseException as e:  # noqa: BLE001
            errors.append(e)

    ts = [threading.Thread(target=run, args=(t,)) for t in (1, 2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert not errors
    key = [g.to_dict() | {"synthesis": None} for g in serial[1]]
    assert [g.to_dict() | {"synthesis": None} for g in serial[2]] == key
    for t in (1, 2):
        for run_gs in got[t]:
            assert [g.to_dict() | {"synthesis": None} for g in run_gs] == key
    assert graspd.get_num_threads() >= 1


@pytest.mark.parametrize("exc", [KeyboardInterrupt, ValueError])
def test_progress_exception_cancels_and_is_reraised(hand1k, ball, monkeypatch, exc):
    from graspd import synth

    _, obj = ball
    calls = []

    def show(self, done, total):
        calls.append(done)
        if len(calls) == 3:
            raise exc("stop here")

    monkeypatch.setattr(synth._Progress, "show", show)
    with pytest.raises(exc, match="stop here"):
        graspd.synthesize(hand1k, obj, num=2, steps=2000, seed=0, threads=1, progress=False)
    # Cancelled right after the third report (about 1% each), not run to the end.
    assert len(calls) == 3 and calls[-1] < 0.1 * 2 * 2000


def test_ctrl_c_cancels_synthesis(hand1k, ball):
    """A real SIGINT during a synthesis: Python raises KeyboardInterrupt in the progress
    callback (on the calling thread with threads=1), which cancels the run."""
    import os
    import signal
    import time

    _, obj = ball
    # Python's own handler, as in a fresh interpreter (a library an earlier test imported may
    # have installed another one; synthesize turns SIGINT into a cancellation only under the
    # default, _Progress.cancel_on_sigint).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, os.kill, args=(os.getpid(), signal.SIGINT))
    t0 = time.time()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            graspd.synthesize(hand1k, obj, num=1, steps=1000000, seed=0, threads=1, progress=False)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert time.time() - t0 < 30  # 1,000,000 steps would take minutes


def _graspd_warnings(caught):
    return [w for w in caught if issubclass(w.category, graspd.GraspdWarning)]


def test_constraint_status_is_the_final_terms_against_the_mdmm_bounds(hand1k, ball):
    import warnings

    _, obj = ball
    v_ref = graspd.GraspEnergy(hand1k, obj).v_ref
    # An impossible task bound: recorded as missed on every grasp, one warning per call.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gs = graspd.synthesize(hand1k, obj, num=2, steps=20, seed=3, c_task=1e-12, progress=False)
    ws = _graspd_warnings(caught)
    assert len(ws) == 1 and issubclass(ws[0].category, UserWarning)
    msg = str(ws[0].message)
    assert "task constraint missed by 2 of 2 grasps" in msg and "limit constraint" not in msg and "try" in msg
    for g in gs:
        c, losses = g.extra["constraints"], g.extra["losses"]
        assert c["task"] == {"term": "task", "value": losses["task"], "bound": 1e-12 / v_ref, "met": False}
        assert c["limit"] == {"term": "limit", "value": losses["limit"], "bound": graspd.SynthOptions().c_limit,
                              "met": losses["limit"] <= graspd.SynthOptions().c_limit}
        assert c["limit"]["met"]  # joints projected onto their limits (project_limits)
    # A bound every grasp meets: no warning. An impossible limit bound: that one is named.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gs = graspd.synthesize(hand1k, obj, num=2, steps=20, seed=3, c_task=1e9, progress=False)
    assert not _graspd_warnings(caught) and all(g.extra["constraints"]["task"]["met"] for g in gs)
    with pytest.warns(graspd.GraspdWarning, match=r"^limit constraint missed by 2 of 2 grasps") as rec:
        graspd.synthesize(hand1k, obj, num=2, steps=5, c_task=1e9, c_limit=-1.0, progress=False)
    assert len(_graspd_warnings(rec.list)) == 1
    # Not relaxed: the task constraint bounds the grasp term (synthesize.cpp's Mdmm.task_term).
    with pytest.warns(graspd.GraspdWarning):
        g = graspd.synthesize(hand1k, obj, num=1, steps=5, relaxed=False, c_task=1e-12, progress=False)[0]
    v_ref_grasp = graspd.GraspEnergy(hand1k, obj, relaxed=False).v_ref
    assert g.extra["constraints"]["task"] == {"term": "grasp", "value": g.extra["losses"]["grasp"],
                                              "bound": 1e-12 / v_ref_grasp, "met": False}


def test_constraint_warning_counts_each_constraint():
    import warnings

    from graspd.synth import constraint_status, warn_constraints

    def terms(task, limit):
        t = np.zeros(len(graspd.TERMS))
        t[graspd.TERMS.index("task")], t[graspd.TERMS.index("limit")] = task, limit
        return t

    v_ref = 0.5
    st = [constraint_status(terms(*tl), True, 1e-3, 1e-4, v_ref) for tl in ((1e-3, 0), (3e-3, 0), (1e-2, 2e-4))]
    assert [s["task"]["met"] for s in st] == [True, False, False]  # bound 1e-3 / 0.5 = 2e-3
    assert [s["limit"]["met"] for s in st] == [True, True, False]
    assert st[0]["task"]["bound"] == 2e-3
    with pytest.warns(graspd.GraspdWarning) as rec:
        warn_constraints(st)
    assert len(rec) == 1
    msg = str(rec[0].message)
    assert "task constraint missed by 2 of 3 grasps (closest: task 0.003 against a bound of 0.002;" in msg
    assert "limit constraint missed by 1 of 3 grasps (closest: limit 0.0002 against a bound of 0.0001;" in msg
    # NaN is never met.
    assert not constraint_status(terms(float("nan"), 0), True, 1.0, 1.0, 1.0)["task"]["met"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_constraints(st[:1])  # all met: silent


def test_grasp_files_find_an_object_given_by_a_relative_path(tmp_path, monkeypatch, allegro):
    """synthesize records the object's path absolute: a grasp file elsewhere still finds it."""
    import trimesh

    monkeypatch.chdir(tmp_path)
    trimesh.creation.icosphere(subdivisions=2, radius=0.04).export("ball.stl")
    obj = graspd.Object.from_mesh("ball.stl", resolution=32)
    with pytest.warns(graspd.GraspdWarning):
        gs = graspd.synthesize(allegro, obj, num=1, steps=5, progress=False)
    (tmp_path / "sub").mkdir()
    graspd.save_grasps("sub/g.json", {"urdf": graspd.assets.allegro_right_hand_urdf()}, {"mesh": str(tmp_path / "ball.stl")}, gs)
    g = graspd.load_grasps("sub/g.json").grasps[0]
    assert g.object["mesh"] == str(tmp_path / "ball.stl")


@pytest.mark.filterwarnings("ignore::graspd.GraspdWarning")
def test_synthesis_keeps_the_contact_offset(hand1k, ball):
    # ContactParams.r is the level set the contacts push against (phi = r, docs/contact.md): a
    # synthesis with r = 4 mm leaves the hand's deepest point about 4 mm farther out than with
    # r = 0 (the same seed, the same steps), and its final losses are the energy's at r = 4 mm.
    # With coarse-to-fine the schedule's radius adds to it: the final losses are again at 4 mm.
    _, obj = ball
    kw = dict(num=1, steps=400, seed=3, hand_spec=assets.allegro_right_hand_spec(), threads=1, candidates=1)
    c4 = graspd.ContactParams(r=0.004)
    (g0,) = graspd.synthesize(hand1k, obj, **kw)
    (g4,) = graspd.synthesize(hand1k, obj, contact=c4, **kw)
    assert g4.extra["synthesis"]["contact_r"] == 0.004 and g0.extra["synthesis"]["contact_r"] == 0.0
    E4, E0 = graspd.GraspEnergy(hand1k, obj, contact=c4), graspd.GraspEnergy(hand1k, obj)
    for g in (g4, graspd.synthesize(hand1k, obj, contact=c4, coarse_to_fine=True, **kw)[0]):
        x = E4.initial_params([0])[0]
        x[:7], x[7:7 + hand1k.num_dofs] = g.base_pose(), hand1k.q_from_dict(g.joint_positions)
        at4, at0 = (dict(zip(graspd.TERMS, E.terms(x))) for E in (E4, E0))
        # L_grasp (the paper's metric of the real contact forces) at 4 mm, not at 0
        assert at4["grasp"] == pytest.approx(g.extra["losses"]["grasp"], rel=1e-9)
        assert at0["grasp"] != pytest.approx(g.extra["losses"]["grasp"], rel=1e-3)

    def deepest(g):
        pts = hand1k.points_world(g.base_pose(), hand1k.q_from_dict(g.joint_positions))
        return float(obj.sdf(pts)[0].min())

    d0, d4 = deepest(g0), deepest(g4)
    assert d0 < 0.0015  # touching (or pressed into) the ball
    assert 0.002 < d4 - d0 < 0.006
