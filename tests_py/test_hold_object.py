"""The hold test's object shape (graspd.convex, sim.hold_object_shape, the evaluation's hold_object):
the object's CoACD pieces follow a concave object's surface, where the SD protocol's V-HACD hulls
(the default) fill concavities."""

import numpy as np
import pybullet as p
import pytest
import trimesh

import graspd
from graspd import convex, sim
from graspd.mesh import ExactMesh
from test_evaluate import box_hand, grasp_at


def u_block():
    """A 6 x 4 x 4 cm block with a 2 cm slot, 3 cm deep, through it along y (concave)."""
    return trimesh.boolean.difference(
        [trimesh.creation.box([0.06, 0.04, 0.04]),
         trimesh.creation.box([0.02, 0.05, 0.03], trimesh.transformations.translation_matrix([0, 0, 0.01]))],
        engine="manifold")


def _inside_any(pieces, pts):
    """Whether each point (k, 3) lies inside one of the convex pieces (by their hulls' planes)."""
    inside = np.zeros(len(pts), dtype=bool)
    for v in pieces:
        h = trimesh.convex.convex_hull(v)
        off = np.einsum("ij,ij->i", h.face_normals, h.triangles[:, 0])
        inside |= np.all(pts @ h.face_normals.T <= off[None] + 1e-9, axis=1)
    return inside


def test_the_hold_objects_pieces_follow_a_concave_surface(tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPD_CACHE", str(tmp_path))
    U = u_block()
    path = sim.hold_object_shape(U.vertices, U.faces, "coacd")
    assert path == convex.hold_object_decomposition(U.vertices, U.faces)  # cached: the same file again
    pieces = convex.read_parts_obj(path)
    assert len(pieces) >= 3 and max(len(v) for v in pieces) <= convex.HOLD_OBJECT_COACD["max_ch_vertex"]
    # No point 0.5 mm or more outside the block lies inside a piece: the slot stays open.
    mesh = ExactMesh(U.vertices, U.faces)
    q = np.random.default_rng(0).uniform(U.bounds[0] - 0.01, U.bounds[1] + 0.01, size=(50000, 3))
    outside = q[mesh.signed_distance(q) >= 5e-4]
    assert len(outside) > 10000 and not _inside_any(pieces, outside).any()
    # ... and the pieces cover the block (points 0.5 mm inside it are inside a piece).
    inner = q[mesh.signed_distance(q) <= -5e-4]
    assert _inside_any(pieces, inner).mean() > 0.99
    # PyBullet loads the file as one convex shape per piece.
    c = p.connect(p.DIRECT)
    try:
        s = p.createCollisionShape(p.GEOM_MESH, fileName=path, physicsClientId=c)
        b = p.createMultiBody(1.0, s, physicsClientId=c)
        assert len(p.getCollisionShapeData(b, -1, physicsClientId=c)) == len(pieces)
    finally:
        p.disconnect(c)


def test_a_finger_in_the_slot_leaves_the_object_at_rest():
    # A static box finger in the slot, 1 mm clear of its walls and floor: nothing touches, and
    # with no load the object stays where it is (V-HACD's hulls, which fill the slot by up to 3 mm,
    # push it 0.5 mm in these 60 steps).
    U = u_block()
    finger = box_hand([("f", (0.018, 0.01, 0.02), (0, 0, 0))])
    mesh = ExactMesh(U.vertices, U.faces)
    ctx = graspd.metrics._make_context(finger, mesh, "u", dict(graspd.metrics.DEFAULTS))
    world = sim.HoldWorld(mesh.vertices, mesh.faces, object_shape="coacd")
    try:
        T = finger.link_poses_batch(grasp_at([0, 0, -0.005 + 0.001 + 0.01]).base_pose(), np.zeros(0))
        world.world.place(graspd.metrics._hold_parts(ctx, T))
        moved, turned = world.world.run(np.zeros(3), 60)
    finally:
        world.close()
    assert moved < 1e-5 and turned < 0.01


def test_hold_records_say_which_object_shape(tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPD_CACHE", str(tmp_path))
    obj = trimesh.creation.box(extents=[0.04, 0.04, 0.04])
    hand = box_hand([("b", (0.01, 0.01, 0.01), (0, 0, 0))])
    away = grasp_at([0, 0, 0.2])
    r = graspd.evaluate(away, hand, obj, metrics=("hold",))
    assert r["hold_params"]["object_shape"] == "vhacd" and "object_coacd" not in r["hold_params"]
    assert r["params"]["hold_object"] == "vhacd" and r["hold_passed"] == 0
    r = graspd.evaluate(away, hand, obj, metrics=("hold",), hold_object="coacd")
    assert r["hold_params"]["object_shape"] == "coacd"
    assert r["hold_params"]["object_coacd"] == convex.HOLD_OBJECT_COACD
    assert r["params"]["hold_object"] == "coacd" and r["hold_passed"] == 0
    with pytest.raises(graspd.GraspdError, match="hold_object must be one of"):
        graspd.evaluate(away, hand, obj, metrics=("hold",), hold_object="hull")
    with pytest.raises(graspd.GraspdError, match="object shape must be one of"):
        sim.HoldWorld(obj.vertices, obj.faces, object_shape="hull")


def test_without_coacd_a_concave_object_is_a_graspd_error(tmp_path, monkeypatch):
    import sys

    monkeypatch.setenv("GRASPD_CACHE", str(tmp_path))  # nothing cached
    monkeypatch.setitem(sys.modules, "coacd", None)  # import coacd raises ImportError
    U = u_block()
    hand = box_hand([("b", (0.01, 0.01, 0.01), (0, 0, 0))])
    with pytest.raises(graspd.GraspdError, match="pip install coacd"):
        graspd.evaluate(grasp_at([0, 0, 0.2]), hand, U, metrics=("hold",), hold_object="coacd")
    # The default, the SD protocol's shape, needs no CoACD.
    assert graspd.evaluate(grasp_at([0, 0, 0.2]), hand, U, metrics=("hold",))["hold_passed"] == 0


def test_a_convex_object_of_many_vertices_is_decimated(tmp_path, monkeypatch):
    # A convex mesh is its own hull, but the hold test's pieces have at most 64 vertices (a hull of
    # 642 costs the separating-axis test minutes a grasp): CoACD decimates it to one piece inside
    # the sphere with 87% of its volume (measured; its surface up to 1.8 mm inside on this 4 cm radius).
    monkeypatch.setenv("GRASPD_CACHE", str(tmp_path))
    ball = trimesh.creation.icosphere(3, 0.04)
    assert len(ball.vertices) > 64 and len(convex.convex_parts(ball.vertices, ball.faces)) == 1
    pieces = convex.read_parts_obj(convex.hold_object_decomposition(ball.vertices, ball.faces))
    assert len(pieces) == 1 and len(pieces[0]) <= convex.HOLD_OBJECT_COACD["max_ch_vertex"]
    assert np.linalg.norm(pieces[0], axis=1).max() <= 0.04 + 1e-6
    assert 0.85 * ball.volume < trimesh.convex.convex_hull(pieces[0]).volume < ball.volume
