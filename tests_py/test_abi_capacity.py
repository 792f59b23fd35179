"""Outputs carry their capacity (graspd.h): a short buffer is refused with a message naming the
output, its capacity and the size needed, nothing written; the rest pose and the object
dynamics come from the library."""

import ctypes

import numpy as np
import pytest
import trimesh

import graspd
from graspd import _capi
from graspd._capi import call, lib
from grid_file import without_mesh

TWO_JOINTS = """<robot name="h"><link name="a"><collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision></link>
  <link name="b"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
  <link name="c"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
  <joint name="spin" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0 0 0.01"/><axis xyz="0 0 1"/></joint>
  <joint name="bend" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0 0.04"/><axis xyz="1 0 0"/>
  <limit lower="-0.5" upper="1.3"/></joint></robot>"""


@pytest.fixture(scope="module")
def hand():
    return graspd.Hand.from_urdf_string(TWO_JOINTS, n_points=50)


def refused(fn, *args, match):
    with pytest.raises(graspd.GraspdError, match=match) as e:
        call(fn, *args)
    assert e.value.status == "INVALID_ARGUMENT"


def test_short_hand_outputs_are_refused(hand):
    h, nl, nd, n = hand._handle, hand.num_links, hand.num_dofs, hand.num_points
    base, q = np.array([0, 0, 0, 0, 0, 0, 1.0]), hand.neutral()
    poses = np.full(nl * 16 - 1, 7.0)
    refused(lib.graspd_hand_link_poses, h, 1, base, q, poses, poses.size,
            match=rf"poses holds {nl * 16 - 1} elements \(poses_capacity\), {nl * 16} needed \(B = 1 x num_links x 16\)")
    assert np.all(poses == 7.0)  # nothing written
    two = np.empty(2 * nl * 16)
    refused(lib.graspd_hand_link_poses, h, 2, np.tile(base, 2), np.tile(q, 2), two, nl * 16,
            match=rf"{2 * nl * 16} needed \(B = 2 x")
    pts = np.empty(3 * n)
    refused(lib.graspd_hand_points_world, h, 1, base, q, pts, pts.size, np.empty(3 * n - 3), 3 * n - 3,
            match=rf"normals holds {3 * n - 3} elements \(normals_capacity\), {3 * n} needed")
    lo = np.empty(nd)
    refused(lib.graspd_hand_dof_limits, h, lo, nd, np.empty(1), 1, match=rf"upper holds 1 elements.*{nd} needed")
    refused(lib.graspd_hand_neutral, h, np.empty(1), 1, match=rf"q holds 1 elements \(q_capacity\), {nd} needed")
    refused(lib.graspd_hand_contact_points, h, None, 0, None, 0, np.empty(n - 1, dtype=np.int32), n - 1,
            match=rf"links holds {n - 1} elements \(links_capacity\), {n} needed \(num_points\)")
    npairs = ctypes.c_int64()
    call(lib.graspd_hand_collision_pairs, h, ctypes.byref(npairs), None, 0)
    if npairs.value:
        refused(lib.graspd_hand_collision_pairs, h, ctypes.byref(npairs), np.empty(1, dtype=np.int32), 1,
                match="pairs holds 1 elements")
    call(lib.graspd_hand_self_collision_link_pairs, h, ctypes.byref(npairs), None, 0)
    if npairs.value:
        refused(lib.graspd_hand_self_collision_link_pairs, h, ctypes.byref(npairs), np.empty(1, dtype=np.int32), 1,
                match="pairs holds 1 elements")
    box = graspd.Object.from_mesh(trimesh.creation.box(extents=[0.05] * 3), resolution=24)
    params = graspd.ContactParams()._c()
    f, phi = np.empty(3 * n), np.empty(n - 1)
    refused(lib.graspd_hand_contact, h, box._handle, params, 1, base, q, None, f, f.size, None, phi, phi.size,
            match=rf"phi holds {n - 1} elements \(phi_capacity\), {n} needed")
    refused(lib.graspd_hand_contact_adj, h, box._handle, params, 1, base, q, None, np.zeros(7), np.zeros(nd), None,
            np.ones(6), np.empty(5), 5, match=r"forces_out holds 5 elements")
    # A large enough buffer works and the wrapper's results are unchanged.
    big = np.empty(nl * 16 + 5)
    call(lib.graspd_hand_link_poses, h, 1, base, q, big, big.size)
    np.testing.assert_array_equal(big[:nl * 16].reshape(nl, 4, 4), hand.link_poses_batch(base, q))


def test_neutral_is_the_libraries_rest_pose(hand, allegro):
    assert hand.joint_names == ["spin", "bend"]
    np.testing.assert_array_equal(hand.neutral(), [0.0, 0.5 * (-0.5 + 1.3)])  # unbounded side -> 0
    np.testing.assert_array_equal(allegro.neutral(), 0.5 * (allegro.lower + allegro.upper))
    assert np.isinf(hand.lower[0]) and np.isinf(hand.upper[0])


def test_sim_params_from_object_calls_the_library(sphere_obj, tmp_path):
    mass = 0.37
    p = graspd.SimParams.from_object(sphere_obj, mass=mass)
    c = graspd.object_sim_params(sphere_obj, mass=mass)  # graspd_sim_params_of_object, the CLI's too
    assert (p.mass, p.com, p.inertia, p.length) == (c.mass, c.com, c.inertia, c.length)
    # Bit for bit the values the former Python copy computed (com, inertia; the mass is now
    # exactly `mass`, where mp["mass"] * (mass / mp["mass"]) could be off by an ulp).
    mp = sphere_obj.mass_properties(1000.0)
    assert p.mass == mass
    assert np.array_equal(np.array(p.com), mp["com"])
    assert np.array_equal(np.array(p.inertia), mp["inertia"] * (mass / mp["mass"]))
    assert p.length == np.sqrt((p.inertia[0][0] + p.inertia[1][1] + p.inertia[2][2]) / (2 * mass))
    # With a density: the mass the mesh encloses there, the same shape of inertia.
    d = graspd.SimParams.from_object(sphere_obj, density=500.0, gravity=(0, 0, -9.8))
    m500 = sphere_obj.mass_properties(500.0)
    assert d.mass == m500["mass"] and d.gravity == (0, 0, -9.8)
    np.testing.assert_allclose(d.inertia, m500["inertia"], rtol=1e-14, atol=1e-20)
    # A grid without a mesh (a file saved without one): the solid box of its bounds stands in.
    sphere_obj.save(tmp_path / "s.sdf")
    loaded = graspd.Object.load(without_mesh(tmp_path / "s.sdf", tmp_path / "bare.sdf"))
    b = graspd.SimParams.from_object(loaded, mass=mass)
    np.testing.assert_allclose(b.com, 0.5 * (loaded.bbox_min + loaded.bbox_max), atol=1e-15)
    with pytest.raises(graspd.GraspdError, match="no mesh for mass properties"):
        graspd.SimParams.from_object(loaded, density=500.0)  # density needs a mesh
    assert _capi.capacity(None) == 0 and _capi.capacity(np.empty((3, 4))) == 12


def test_short_synthesis_outputs_are_refused(hand):
    """graspd_synth_initial's out and graspd_synthesize's params and history carry their
    capacity: refused before any step (the progress callback never runs), nothing written."""
    box = graspd.Object.from_mesh(trimesh.creation.box(extents=[0.05] * 3), resolution=24)
    nd = hand.num_dofs
    fc, q = graspd.HandFrame.default(hand)._c(hand)
    seeds = np.array([3, 4], dtype=np.uint64)
    out = np.full(2 * (7 + nd) - 1, 7.0)
    refused(lib.graspd_synth_initial, hand._handle, box._handle, ctypes.byref(fc), q, 0.1, 2, seeds, out, out.size,
            match=rf"out holds {out.size} elements \(out_capacity\), {2 * (7 + nd)} needed \(N = 2 x \(7 \+ num_dofs\)\)")
    assert np.all(out == 7.0)
    energy = graspd.GraspEnergy(hand, box, relaxed=False, disturbances="paper")
    n = energy.num_params
    opts = graspd.SynthOptions(steps=4, history_every=2, threads=1)._c()
    calls = []
    cb = _capi.PROGRESS_FN(lambda done, total, user: calls.append(done) or 0)
    setup = energy._setup()
    params, terms, r0 = np.full(n - 1, 7.0), np.empty(6), np.empty(1)
    hist = np.full(2 * (14 + nd), 7.0)
    refused(lib.graspd_synthesize, hand._handle, box._handle, ctypes.byref(fc), q, ctypes.byref(setup),
            ctypes.byref(opts), 1, seeds[:1], params, params.size, terms, r0, hist, hist.size, cb, None,
            match=rf"params holds {n - 1} elements \(params_capacity\), {n} needed \(N = 1 x {n} parameters\)")
    params = np.full(n, 7.0)
    short = np.full(2 * (14 + nd) - 1, 7.0)
    refused(lib.graspd_synthesize, hand._handle, box._handle, ctypes.byref(fc), q, ctypes.byref(setup),
            ctypes.byref(opts), 1, seeds[:1], params, params.size, terms, r0, short, short.size, cb, None,
            match=rf"history holds {short.size} elements \(history_capacity\), {hist.size} needed "
                  rf"\(N = 1 x H = 2 x \(14 \+ num_dofs\)\)")
    assert np.all(params == 7.0) and np.all(short == 7.0) and calls == []
    call(lib.graspd_synthesize, hand._handle, box._handle, ctypes.byref(fc), q, ctypes.byref(setup),
         ctypes.byref(opts), 1, seeds[:1], params, params.size, terms, r0, hist, hist.size, cb, None)
    assert calls and np.all(np.isfinite(params)) and hist[0] == 2 and hist[14 + nd] == 4  # the step of each row
    # The wrappers pass the capacities.
    g = graspd.synthesize(hand, box, seeds=[3], steps=4, relaxed=False, disturbances="paper", history_every=2,
                          threads=1)
    assert [row[0] for row in g[0].extra["history"]["values"]] == [2, 4]
    assert energy.initial_params([3, 4]).shape == (2, n)


def test_two_call_mesh_getters_read_capacities_in_rows(hand):
    box = graspd.Object.from_mesh(trimesh.creation.box(extents=[0.05] * 3), resolution=24)
    nv, nf = ctypes.c_int64(), ctypes.c_int64()
    call(lib.graspd_sdf_get_mesh, box._handle, None, ctypes.byref(nv), None, ctypes.byref(nf))
    nverts, nfaces = nv.value, nf.value
    v, f = np.full((nverts, 3), 7.0), np.full((nfaces - 1, 3), -1, dtype=np.int32)
    nf.value = nfaces - 1
    refused(lib.graspd_sdf_get_mesh, box._handle, v, ctypes.byref(nv), f, ctypes.byref(nf),
            match=rf"faces holds {nfaces - 1} rows \(\*nf, rows of 3 int32s\), {nfaces} needed")
    assert nv.value == nverts and nf.value == nfaces - 1 and np.all(v == 7.0) and np.all(f == -1)
    lv, lf = ctypes.c_int64(), ctypes.c_int64()
    call(lib.graspd_hand_link_mesh, hand._handle, 1, None, ctypes.byref(lv), None, ctypes.byref(lf))
    lv.value -= 1
    refused(lib.graspd_hand_link_mesh, hand._handle, 1, np.empty((lv.value, 3)), ctypes.byref(lv), None,
            ctypes.byref(lf), match=rf"vertices holds {lv.value} rows \(\*nv, rows of 3 doubles\)")
