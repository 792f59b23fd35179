"""graspd.plot / graspd.animate / `graspd_cli plot`: history figures of synthesised grasps,
metric histograms of an evaluation's output, an animated GIF, and the errors (no history, an
MP4 without ffmpeg, a wrong hand); skipped without matplotlib."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspd

pytest.importorskip("matplotlib")
from graspd._plot_cli import plot_main  # noqa: E402
from graspd.plot import history_of, load_records  # noqa: E402
from graspd.report import grasps_csv  # noqa: E402

URDF = str(Path(__file__).parent / "data" / "three_finger_hand.urdf")


@pytest.fixture(scope="module")
def synth(tmp_path_factory):
    d = tmp_path_factory.mktemp("plot")
    trimesh.creation.box(extents=[0.04, 0.04, 0.06]).export(d / "box.obj")
    hand = graspd.Hand.from_urdf(URDF, n_points=150)
    obj = graspd.Object.from_mesh(str(d / "box.obj"), resolution=40)
    with pytest.warns(graspd.GraspdWarning):  # 200 steps: the task constraint is missed
        gs = graspd.synthesize(hand, obj, num=2, steps=200, seed=0, history_every=20, coarse_to_fine=True,
                               threads=1, progress=False)
    graspd.save_grasps(d / "g.json", {"urdf": URDF}, {"mesh": str(d / "box.obj"), "scale": 1.0}, gs)
    return d, hand, gs


def png_ok(path):
    b = Path(path).read_bytes()
    return b[:8] == b"\x89PNG\r\n\x1a\n" and len(b) > 5000


def test_history_figure_draws_every_term_and_constraint(synth, tmp_path):
    _, _, gs = synth
    h = history_of(gs[0])
    assert h["step"].tolist() == list(range(20, 201, 20)) and h["base_pose"].shape == (10, 7)
    fig = graspd.plot_history(gs, tmp_path / "h.png")
    assert png_ok(tmp_path / "h.png")
    titles = [ax.get_title() for ax in fig.axes]
    live = [t for t in graspd.TERMS if np.any(h["terms"][t] != 0)]
    assert titles[:len(live)] == [f"loss term: {t}" for t in live]
    assert any(t.startswith("task constraint") for t in titles) and any(t.startswith("limit constraint") for t in titles)
    assert titles[-1].startswith("coarse-to-fine radius")  # synthesised coarse-to-fine
    task_ax = fig.axes[titles.index("loss term: task")]
    assert len(task_ax.lines) == 2 and np.allclose(task_ax.lines[0].get_ydata(), h["terms"]["task"])
    r = fig.axes[-1].lines[0].get_ydata()
    assert r[0] > 0 and r[-1] == 0 and np.all(np.diff(r) <= 0)  # r falls to 0
    one = graspd.plot_history(gs[1], terms=["task"])
    assert one.axes[0].get_title() == "loss term: task" and len(one.axes[0].lines) == 1


def test_no_history_and_unknown_terms_are_refused(synth):
    _, _, gs = synth
    bare = graspd.Grasp([0, 0, 0.1], [0, 0, 0, 1], {}, id="x")
    with pytest.raises(graspd.GraspdError, match="no grasp has a history"):
        graspd.plot_history([bare])
    with pytest.raises(graspd.GraspdError, match="unknown loss term"):
        graspd.plot_history(gs, terms=["nope"])
    broken = graspd.Grasp([0, 0, 0.1], [0, 0, 0, 1], {}, id="b", extra={"history": {"terms": ["step"], "values": 3}})
    with pytest.raises(graspd.GraspdError, match="malformed history"):
        history_of(broken)


def test_metric_histograms_from_records_folder_and_csv(tmp_path):
    recs = [dict(object="box", id=str(i), ca_cm2=1.0 + i, sd_cm=0.1 * i, hold=i % 3 == 0, seconds=1.0,
                 iv_method="voxels") for i in range(9)]
    fig = graspd.plot_metrics(recs, tmp_path / "m.png")
    assert png_ok(tmp_path / "m.png")
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["CA [cm^2] (n = 9)", "SD [cm] (n = 9)", "hold (all six) (n = 9)"]
    ca = fig.axes[0].patches
    assert sum(p.get_height() for p in ca) == 9
    bars = [p.get_height() for p in fig.axes[2].patches]
    assert bars == [6, 3]  # no, yes
    (tmp_path / "ev").mkdir()
    (tmp_path / "ev" / "records.json").write_text(json.dumps(recs))
    (tmp_path / "ev" / "grasps.csv").write_text(grasps_csv(recs))
    assert load_records(tmp_path / "ev") == recs
    from_csv = load_records(tmp_path / "ev" / "grasps.csv")
    assert [r["ca_cm2"] for r in from_csv] == [r["ca_cm2"] for r in recs] and from_csv[3]["hold"] is True
    assert plot_main([str(tmp_path / "ev")]) == 0 and png_ok(tmp_path / "ev" / "metrics.png")
    assert plot_main([str(tmp_path / "ev" / "grasps.csv"), "-o", str(tmp_path / "c.png")]) == 0
    assert png_ok(tmp_path / "c.png")
    with pytest.raises(graspd.GraspdError, match="no evaluation records"):
        graspd.plot_metrics([])


def test_cli_history_and_animated_gif(synth, tmp_path, capsys):
    d, hand, gs = synth
    out, gif = tmp_path / "h.png", tmp_path / "a.gif"
    assert plot_main([str(d / "g.json"), "-o", str(out), "--grasp", gs[1].id, "--animate", str(gif),
                      "--frames", "3", "--size", "160x120"]) == 0
    assert png_ok(out)
    PIL = pytest.importorskip("PIL.Image")
    with PIL.open(gif) as im:
        assert im.n_frames == 4  # 3 history records and the final grasp
        im.seek(0)
        first = np.asarray(im.convert("RGB")).astype(int)
        im.seek(3)
        last = np.asarray(im.convert("RGB")).astype(int)
    assert first.std() > 20 and np.abs(first - last).mean() > 0.5  # pictures, and the hand moved
    assert f"4 frames, grasp {gs[1].id}" in capsys.readouterr().out
    assert plot_main([str(d / "g.json"), "--grasp", "nope"]) == 1
    assert "no grasp with id 'nope'" in capsys.readouterr().err


def test_animation_errors(synth, tmp_path, capsys):
    d, hand, gs = synth
    if shutil.which("ffmpeg") is None:
        with pytest.raises(graspd.GraspdError, match="MP4 needs ffmpeg"):
            graspd.animate_history(gs[0], hand, d / "box.obj", tmp_path / "a.mp4")
    with pytest.raises(graspd.GraspdError, match=r"\.gif or \.mp4"):
        graspd.animate_history(gs[0], hand, d / "box.obj", tmp_path / "a.avi")
    allegro = graspd.Hand.from_urdf(graspd.assets.allegro_right_hand_urdf(), n_points=0)
    with pytest.raises(graspd.GraspdError, match="not the hand it was synthesised with"):
        graspd.animate_history(gs[0], allegro, d / "box.obj", tmp_path / "a.gif")
    assert plot_main([str(d / "box.obj")]) == 1 and "not JSON" in capsys.readouterr().err
