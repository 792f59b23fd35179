"""The 3-D viewer (graspd.viewer, graspd.view_data, graspd_cli view; docs/viewer.md): what it
shows, computed without a browser, and the viewer itself in headless Chromium."""

import json
import subprocess
import sys
import urllib.request
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspd
from graspd import view_data

DATA = Path(__file__).parent / "data"
URDF = str(DATA / "three_finger_hand.urdf")
pytestmark = pytest.mark.filterwarnings("ignore::graspd.GraspdWarning")  # tiny syntheses miss the task constraint


@pytest.fixture(scope="module")
def hand():
    return graspd.Hand.from_urdf(URDF, n_points=400)


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    path = tmp_path_factory.mktemp("viewer") / "box.obj"
    trimesh.creation.box((0.05, 0.05, 0.08)).export(path)
    return str(path), graspd.Object.from_mesh(str(path), resolution=40)


def test_import_graspd_does_not_import_viser():
    code = "import sys, graspd; assert not {'viser', 'graspd.viewer', 'websockets'} & set(sys.modules), sys.modules"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_coarse_radius_is_the_schedule_synthesis_ran(hand, box):
    """The r the viewer derives for each recorded step is the one the optimiser used: once the
    relaxed synthesis has closed in, the hand rides on the level set phi = r (its deepest contact
    point within 1 mm of it) while r falls by 2.8 mm between records. A non-default
    c2f_fraction (1, against the default 5/7) is read back from the file's record."""
    _, obj = box
    g = graspd.synthesize(hand, obj, num=1, steps=200, seed=3, coarse_to_fine=True, history_every=20,
                          c2f_fraction=1.0, candidates=1, threads=1, progress=False)[0]
    assert g.extra["synthesis"]["c2f_fraction"] == 1.0
    h = view_data.history(g, hand.num_dofs)
    assert h.step.tolist() == list(range(20, 201, 20)) and h.computed == ["task", "phys", "range", "limit", "inter"]
    r0 = g.extra["synthesis"]["r0"]
    assert r0 > 0.02 and h.r[0] == pytest.approx(r0 * (1 - 19 / 200), rel=1e-12)
    closest = np.array([obj.sdf(hand.points_world(b, q))[0].min() for b, q in zip(h.base, h.q)])
    assert np.all(np.abs(closest[4:] - h.r[4:]) < 1e-3), (closest, h.r)
    wrong = view_data.coarse_radius(dict(g.extra["synthesis"], c2f_fraction=graspd.SynthOptions.c2f_fraction),
                                    h.step)
    assert np.all(np.abs(closest[4:9] - wrong[4:9]) > 2e-3)
    assert h.bounds["task"] == g.extra["constraints"]["task"]["bound"]
    # the schedule's ends; without coarse-to-fine r is 0; without a record, unknown
    s = dict(r0=0.02, steps=10, coarse_to_fine=True, c2f_fraction=0.5)
    assert view_data.coarse_radius(s, [1, 3, 6, 10]).tolist() == [0.02, 0.012, 0.0, 0.0]
    assert view_data.coarse_radius(dict(s, coarse_to_fine=False), 1) == 0
    # a standing offset (ContactParams.r) adds to the schedule
    assert view_data.coarse_radius(dict(s, contact_r=0.001), [1, 10]).tolist() == [0.021, 0.001]
    assert view_data.coarse_radius(dict(s, coarse_to_fine=False, contact_r=0.001), 1) == 0.001
    assert view_data.coarse_radius({"steps": 10}, 1) is None


def test_contact_view_is_the_contact_model(hand, box):
    _, obj = box
    base = np.array([-0.02, 0.0, -0.01, 0.0, 0.0, 0.0, 1.0])  # the palm inside the box's -x face
    q = hand.neutral()
    pts, f, normal = view_data.contact_view(hand, obj, base, q)
    res = hand.contact(obj, base, q)
    touching = np.linalg.norm(res["forces"], axis=1) > 0
    assert len(pts) == touching.sum() > 10
    np.testing.assert_array_equal(f, res["forces"][touching])
    assert np.all(res["phi"][touching] < 0)
    # at rest the force is the normal penalty force, pressing into the object
    assert np.all(normal > 0)
    np.testing.assert_allclose(normal, np.linalg.norm(f, axis=1), rtol=1e-9)
    # the colour scale: blue for the least normal force, red for the most
    from graspd.view_panels import force_colors

    c = force_colors(np.array([0.0, 1.0, 4.0]))
    assert c[0, 2] > c[0, 0] + 100 and c[2, 0] > c[2, 2] + 100 and c.dtype == np.uint8
    assert force_colors(np.zeros(0)).shape == (0, 3)
    # with a coarse-to-fine radius more points touch
    assert len(view_data.contact_view(hand, obj, base, q, r=0.01)[0]) > len(pts)


def _grasp_file(tmp_path, hand, box, metrics=True):
    mesh, obj = box
    gs = graspd.synthesize(hand, obj, num=1, steps=30, seed=0, history_every=10, coarse_to_fine=True, candidates=1,
                           threads=1, progress=False)
    pressed = graspd.Grasp.from_config(hand, [-0.02, 0.0, -0.01, 0.0, 0.0, 0.0, 1.0], hand.neutral(), id="pressed")
    path = tmp_path / "g.json"
    graspd.save_grasps(path, dict(urdf=URDF, base_link=None, geometry="collision"), dict(mesh=mesh, scale=1.0),
                       [pressed] + gs)
    if metrics:
        (tmp_path / "records.json").write_text(json.dumps([
            dict(object="box", id="pressed", sd_cm=2.0, hold_passed=1, iv_cm3=3.0, epsilon=0.1),
            dict(object="box", id="seed0", sd_cm=0.5, hold_passed=6, iv_cm3=4.0)]))
    return path


def test_collect_grasp_files_records_and_datasets(tmp_path, hand, box):
    path = _grasp_file(tmp_path, hand, box)
    items = view_data.collect(path)
    assert [it.grasp.id for it in items] == ["pressed", "seed0"] and items[1].record["hold_passed"] == 6
    assert [it.grasp.id for it in view_data.sort_items(items, "SD")] == ["seed0", "pressed"]
    assert [it.grasp.id for it in view_data.sort_items(items, "IV")] == ["pressed", "seed0"]
    assert [it.grasp.id for it in view_data.sort_items(items, "hold")] == ["seed0", "pressed"]
    # a metric only one grasp has: the others follow, in file order
    assert [it.grasp.id for it in view_data.sort_items(items, "epsilon")] == ["pressed", "seed0"]
    assert "SD 0.5" in items[1].label() and "hold 6/6" in items[1].label()
    # records given explicitly (the file, or the folder holding it) replace the ones beside
    other = tmp_path / "other"
    other.mkdir()
    (other / "records.json").write_text(json.dumps([dict(object="box", id="seed0", sd_cm=9.0)]))
    assert view_data.collect([path, other])[1].record["sd_cm"] == 9.0
    with pytest.raises(graspd.GraspdError, match="records.json holds metrics, not grasps"):
        view_data.collect(other)
    with pytest.raises(graspd.GraspdError, match="no such file"):
        view_data.collect(tmp_path / "missing.json")
    (tmp_path / "x.json").write_text('{"a": 1}')
    with pytest.raises(graspd.GraspdError, match="neither a grasp file"):
        view_data.collect(tmp_path / "x.json")
    with pytest.raises(graspd.GraspdError, match="needs hand="):
        view_data.collect(items[0].grasp)
    assert view_data.collect([items[0].grasp], hand=hand, obj=box[1])[0].hand is hand
    # a dataset folder (docs/dataset.md): units from the manifest, shards carrying their metrics
    ds = tmp_path / "ds"
    (ds / "shards").mkdir(parents=True)
    shard = json.loads(path.read_text())
    shard["grasps"][0]["metrics"], shard["grasps"][0]["accepted"] = {"sd_cm": 0.3, "hold_passed": 6}, True
    shard["grasps"][1]["metrics"], shard["grasps"][1]["accepted"] = {"sd_cm": 4.0, "hold_passed": 0}, False
    shard["hand"]["urdf"] = URDF
    (ds / "shards" / "box-s1.0.json").write_text(json.dumps(shard))
    (ds / "manifest.json").write_text(json.dumps({
        "format": "graspd-dataset", "version": 1, "completed": {"box.obj@1.0": {"grasps": 2, "accepted": 1}},
        "failed": {"box.obj@2.0": {"error": "GraspdError: boom"}},
        "units": [{"key": "box.obj@1.0", "object": "box.obj", "scale": 1.0, "shard": "shards/box-s1.0.json"},
                  {"key": "box.obj@2.0", "object": "box.obj", "scale": 2.0, "shard": "shards/box-s2.0.json"}]}))
    assert [u["status"] for u in view_data.dataset_units(ds)] == ["completed", "failed"]
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "manifest.json").write_text(json.dumps({"format": "graspd-dataset", "units": []}))
    with pytest.raises(graspd.GraspdError, match="no completed unit"):
        view_data.collect(empty)
    its = view_data.collect(ds)
    assert [(it.unit, it.grasp.id, it.record["accepted"]) for it in its] == [
        ("box.obj@1.0", "pressed", True), ("box.obj@1.0", "seed0", False)]


def test_cli_view_errors(tmp_path):
    r = subprocess.run([sys.executable, "-m", "graspd", "view", str(tmp_path / "missing.json")], capture_output=True,
                       text=True)
    assert r.returncode == 1 and "graspd_cli view: cannot read" in r.stderr and "no such file" in r.stderr, r.stderr
    r = subprocess.run([sys.executable, "-m", "graspd", "view", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "--screenshot" in r.stdout


def test_viewer_in_headless_chromium(tmp_path, hand, box):
    """The viewer on a free loopback port, opened in headless Chromium: the picture shows the
    hand (its colour) and the object (theirs), the history slider plays back."""
    pytest.importorskip("viser", reason="the viewer needs viser (pip install 'graspd[viewer]')")
    from PIL import Image

    from graspd import viewer
    from graspd._chromium import find_chromium

    if find_chromium() is None:
        pytest.skip("no Chromium (apt-get install chromium)")
    path = _grasp_file(tmp_path, hand, box)
    v = graspd.view(path, port=0, block=False, n_points=400, resolution=40)
    try:
        assert v.url.startswith("http://127.0.0.1:") and not v.url.endswith(":0")
        with urllib.request.urlopen(v.url, timeout=10) as resp:
            assert resp.status == 200 and b"<html" in resp.read(2000).lower()
        assert "**contacts**" in v._details.content and "pressed" in v._details.content
        v.screenshot(tmp_path / "shot.png", size=(960, 600))
        img = np.asarray(Image.open(tmp_path / "shot.png").convert("RGB")).astype(int)
        assert img.shape == (600, 960, 3)
        scene = img[:, :560]  # the control panel is on the right
        r, g, b = scene[..., 0], scene[..., 1], scene[..., 2]
        assert (scene.std(axis=(0, 1)) > 10).all()  # not blank
        hand_px = (b > r + 50) & (b > g + 25)  # HAND_RGB, shaded
        obj_px = (r > b + 50) & (r > g + 10)  # OBJECT_RGB, see-through on white
        assert hand_px.sum() > 1500 and obj_px.sum() > 1500, (hand_px.sum(), obj_px.sum())
        assert viewer.HAND_RGB[2] > viewer.HAND_RGB[0] + 50 and viewer.OBJECT_RGB[0] > viewer.OBJECT_RGB[2] + 50
        # playback: the synthesised grasp's first recorded step, its r and terms
        v.show(1, step=0)
        assert "**step 10** of 30" in v._step_md.content and "coarse-to-fine r = " in v._step_md.content
        v.show(1)
        assert v._step_md.content.startswith("final grasp")
    finally:
        v.stop()
