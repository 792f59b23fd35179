"""The reused hold-test world (graspd.sim.HoldWorld, one per hand and object): no state leaks
from one grasp or direction to the next, and the early stop keeps the full run's verdicts."""

import warnings

import numpy as np
import pytest
import trimesh

import graspd
from graspd import metrics, sim
from graspd.mesh import ExactMesh
from test_evaluate import box_hand, cage_hand, grasp_at


def _strip(rec):
    return {k: v for k, v in rec.items() if k not in ("seconds", "id")}


def test_same_records_in_any_order_and_twice():
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    hand, off = cage_hand(0.02)
    caged, shifted, away = grasp_at([off, 0, 0]), grasp_at([off + 3e-4, 2e-4, 0]), grasp_at([0, 0, 0.12])
    # One context for the list: the world built for the first grasp serves the others.
    a = graspd.evaluate([caged, shifted, away, caged], hand, obj, metrics=("hold",))
    b = graspd.evaluate([away, shifted, caged], hand, obj, metrics=("hold",))
    assert [r["hold_passed"] for r in a] == [6, 6, 0, 6]
    assert _strip(a[0]) == _strip(a[3]) == _strip(b[2])  # bit for bit, whatever came before
    assert _strip(a[1]) == _strip(b[1]) and _strip(a[2]) == _strip(b[0])


def _ctx_world(hand, obj):
    mesh = ExactMesh(obj.vertices, obj.faces)
    ctx = metrics._make_context(hand, mesh, "box", dict(metrics.DEFAULTS))
    return ctx, sim.HoldWorld(mesh.vertices, mesh.faces)


def test_early_stop_keeps_the_verdicts():
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    cage, off = cage_hand(0.02)
    # A plate under the box: it holds along -z only (the box rests on it), it leaves otherwise.
    plate = box_hand([("plate", (0.06, 0.06, 0.005), (0, 0, 0))])
    for hand, pos, want in [(cage, [off, 0, 0], 6), (plate, [0, 0, -0.02 - 0.0025 - 0.0005], 1)]:
        ctx, world = _ctx_world(hand, obj)
        T = ctx.hand.link_poses_batch(grasp_at(pos).base_pose(), np.zeros(ctx.hand.num_dofs))
        parts = metrics._hold_parts(ctx, T)
        try:
            early, full = world.test(parts), world.test(parts, early_stop=False)
        finally:
            world.close()
        assert early["hold_passed"] == full["hold_passed"] == want
        stops = {d: r["stop"] for d, r in early["hold_by_direction"].items()}
        assert "settled" in stops.values()  # the rule is exercised, not only the 'left' stop
        for d, r in early["hold_by_direction"].items():
            f = full["hold_by_direction"][d]
            assert r["passed"] == f["passed"]
            assert f["stop"] in ("duration", "left") and r["steps"] <= f["steps"]
            if r["stop"] == "settled":  # it stopped inside the bounds and stayed there
                assert f["moved_cm"] < 100 * sim.HOLD_PARAMS["max_translation"]
        assert early["hold_params"]["early_stop"] == sim.EARLY_STOP and full["hold_params"]["early_stop"] is None


def test_reused_world_equals_a_fresh_world_bit_for_bit():
    # A grasp in the reused world (after another grasp) and in a world of its own (simulate,
    # the per-grasp world of before): the same runs to the last bit.
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    hand, off = cage_hand(0.02)
    ctx, world = _ctx_world(hand, obj)
    posed = [metrics._posed(ctx, grasp_at(p).base_pose(), np.zeros(0)) for p in ([off, 0, 0], [off + 4e-4, 0, 3e-4])]
    try:
        world.test(metrics._hold_parts(ctx, posed[1][0]), early_stop=False)
        reused = world.test(metrics._hold_parts(ctx, posed[0][0]), early_stop=False)
    finally:
        world.close()
    T, hv, hf = posed[0]
    fresh = sim.simulate(hv, hf, obj.vertices, obj.faces, sd=False, hold=True, hand_parts=metrics._hold_parts(ctx, T),
                         early_stop=False)
    assert reused == fresh


def test_a_new_client_past_the_shape_budget(monkeypatch):
    # PyBullet keeps every hand shape a body used; past the budget the world starts a new
    # client, with the same results.
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    hand, off = cage_hand(0.02)
    ctx, world = _ctx_world(hand, obj)
    parts = metrics._hold_parts(ctx, metrics._posed(ctx, grasp_at([off, 0, 0]).base_pose(), np.zeros(0))[0])
    try:
        first = world.test(parts)
        assert world.world.connections == 1
        monkeypatch.setattr(sim, "LEAKED_TRIANGLES_BUDGET", 10)
        again = world.test(parts)
        assert world.world.connections == 2 and again == first
    finally:
        world.close()


def test_convex_hand_keeps_the_box_verdicts():
    # hold_hand="convex": every box element as its hull (PyBullet convex shapes). The caged box
    # holds in all six directions, a plate under it holds along -z only, a hand away holds none.
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    cage, off = cage_hand(0.02)
    plate = box_hand([("plate", (0.06, 0.06, 0.005), (0, 0, 0))])
    recs = graspd.evaluate([grasp_at([off, 0, 0]), grasp_at([0, 0, 0.12])], cage, obj, metrics=("hold",),
                           hold_hand="convex")
    assert [r["hold_passed"] for r in recs] == [6, 0] and [r["hold"] for r in recs] == [True, False]
    assert recs[0]["hold_params"]["hand_bodies"] == metrics.HOLD_BODIES["convex"]
    assert recs[0]["params"]["hold_hand"] == "convex"
    (r,) = graspd.evaluate([grasp_at([0, 0, -0.02 - 0.0025 - 0.0005])], plate, obj, metrics=("hold",),
                           hold_hand="convex")
    assert r["hold_passed"] == 1 and r["hold_by_direction"]["-z"]["passed"] and not r["hold"]
    ctx = metrics._make_context(cage, ExactMesh(obj.vertices, obj.faces), "box", dict(metrics.DEFAULTS))
    T = cage.link_poses_batch(grasp_at([off, 0, 0]).base_pose(), np.zeros(cage.num_dofs))
    parts = metrics._hold_parts(ctx, T, "convex")
    assert parts and all("convex" in p and len(p["convex"]) == 8 for p in parts)  # a box is its own hull
    assert len(parts) == len(metrics._hold_parts(ctx, T, "mesh"))


def test_the_push_acts_at_the_given_centre_of_mass():
    # A box resting on a plate holds the -z push at its centre; with the centre of mass put 1 cm
    # beyond the box's edge (HoldWorld(com=)), the same push tips it over the edge.
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    plate = box_hand([("plate", (0.06, 0.06, 0.005), (0, 0, 0))])
    mesh = ExactMesh(obj.vertices, obj.faces)
    ctx = metrics._make_context(plate, mesh, "box", dict(metrics.DEFAULTS))
    T = plate.link_poses_batch(grasp_at([0, 0, -0.02 - 0.0025 - 0.0005]).base_pose(), np.zeros(0))
    parts = metrics._hold_parts(ctx, T)
    out = {}
    for name, com in (("centre", None), ("beyond the edge", [0.03, 0.0, 0.0])):
        world = sim.HoldWorld(mesh.vertices, mesh.faces, com=com)
        try:
            out[name] = world.test(parts)["hold_by_direction"]["-z"]
        finally:
            world.close()
    assert out["centre"]["passed"] and out["centre"]["turned_deg"] < 1.0
    assert not out["beyond the edge"]["passed"] and out["beyond the edge"]["turned_deg"] >= 15.0


def test_auto_holds_a_hand_of_many_triangles_by_its_convex_pieces(monkeypatch):
    # hold_hand "auto" (the default): the caged box's hand has 6 boxes (72 triangles), under the
    # budget: its meshes. Over a budget set below that: its convex pieces, said once per context.
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    cage, off = cage_hand(0.02)
    g = [grasp_at([off, 0, 0]), grasp_at([0, 0, 0.12])]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning under the budget
        recs = graspd.evaluate(g, cage, obj, metrics=("hold",), workers=1)
    assert recs[0]["params"]["hold_hand"] == "auto" and recs[0]["hold_params"]["hold_hand"] == "mesh"
    assert recs[0]["hold_params"]["hand_bodies"] == metrics.HOLD_BODIES["mesh"]
    n = recs[0]["hold_params"]["hand_triangles"]
    assert n == sum(len(f) for f in (cage.link_mesh(i)[1] for i in range(cage.num_links))) > 0
    monkeypatch.setattr(metrics, "HOLD_MESH_TRIANGLES", n - 1)
    with pytest.warns(graspd.GraspdWarning, match="convex pieces") as w:
        over = graspd.evaluate(g, cage, obj, metrics=("hold",), workers=1)
    assert len([x for x in w if "convex pieces" in str(x.message)]) == 1
    assert all(r["hold_params"]["hold_hand"] == "convex" for r in over)
    assert over[0]["hold_params"]["hand_bodies"] == metrics.HOLD_BODIES["convex"]
    assert [r["hold_passed"] for r in over] == [r["hold_passed"] for r in recs] == [6, 0]
    # Asked for by name, either is used whatever the count, without a warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (r,) = graspd.evaluate(g[:1], cage, obj, metrics=("hold",), workers=1, hold_hand="mesh")
    assert r["hold_params"]["hold_hand"] == "mesh"
    with pytest.raises(graspd.GraspdError, match="'auto', 'mesh' or 'convex'"):
        graspd.evaluate(g[:1], cage, obj, metrics=("hold",), workers=1, hold_hand="hulls")


def test_workers_share_the_hands_convex_pieces(tmp_path, monkeypatch):
    # A hand of one concave link (a U of 1 cm walls around a 4 cm box), held by convex pieces:
    # the evaluation decomposes it once, before its workers (which then read the disk cache),
    # and the workers' records equal one process's. The decomposition is a stand-in that counts
    # its calls in a file (a worker's too, under fork): what is tested is who runs it.
    coacd = pytest.importorskip("coacd")
    import manifold3d as m3

    monkeypatch.setenv("GRASPD_CACHE", str(tmp_path / "cache"))  # workers read it under any start method
    u = m3.Manifold.cube([0.07, 0.06, 0.05], center=True) - m3.Manifold.cube([0.05, 0.08, 0.08], center=True).translate(
        [0.0, 0.0, 0.02])
    mesh = u.to_mesh()
    trimesh.Trimesh(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts)).export(tmp_path / "u.stl")
    (tmp_path / "u.urdf").write_text(
        "<robot name='u'><link name='u'><collision><geometry><mesh filename='u.stl'/></geometry></collision>"
        "</link></robot>")
    hand = graspd.Hand.from_urdf(tmp_path / "u.urdf", n_points=0)
    calls = tmp_path / "calls.txt"

    def split_in_two(mesh, **settings):  # two halves' hulls, for CoACD (tens of seconds on this mesh)
        with open(calls, "a") as fh:
            fh.write("call\n")
        v = np.asarray(mesh.vertices)
        halves = [v[v[:, 0] <= 0], v[v[:, 0] >= 0]]
        return [[np.asarray(h.vertices), np.asarray(h.faces)] for h in (trimesh.convex.convex_hull(x) for x in halves)]

    monkeypatch.setattr(coacd, "run_coacd", split_in_two)
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    g = [grasp_at([0, 0, 0.003]), grasp_at([0, 0, 0.3])]  # the box on the U's floor; clear of it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        two = graspd.evaluate(g, hand, obj, metrics=("hold",), workers=2, hold_hand="convex")
    assert calls.read_text().count("call") == 1  # before the workers, not in them
    pieces = sorted(p.name for p in (tmp_path / "cache" / "coacd").glob("*.npz"))
    assert len(pieces) == 1
    one = graspd.evaluate(g, hand, obj, metrics=("hold",), workers=1, hold_hand="convex")
    assert calls.read_text().count("call") == 1  # the cache served it
    assert sorted(p.name for p in (tmp_path / "cache" / "coacd").glob("*.npz")) == pieces
    assert [r["hold_by_direction"] for r in two] == [r["hold_by_direction"] for r in one]
    assert two[0]["hold_params"]["hold_hand"] == "convex" and two[1]["hold_passed"] == 0
    assert len(two[0]["hold_by_direction"]) == 6
