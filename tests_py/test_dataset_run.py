"""Dataset runs (graspd.dataset.run, docs/dataset.md): -j 1 and -j 2 give the same bytes, shards
are grasp files carrying every metric and the rule's verdict, the table has one row per grasp,
failures are recorded and retried, a second run is locked out, a corrupt shard is redone."""

import json
import os
import subprocess
import sys
import warnings

import pytest

import graspd
import graspd.dataset as ds
from graspd.dataset_io import Lock, read_manifest
from graspd.dataset_rule import Rule

from dataset_helpers import CUBE_OBJ, files_of, reference, tiny_spec

pa = pytest.importorskip("pyarrow")
import pyarrow.parquet as pq  # noqa: E402


def test_workers_do_not_change_a_bit(tmp_path_factory, tmp_path):
    """A pool of 2 processes gives the bytes of the run in this process (and so does -j 1:
    test_cli_run_and_status)."""
    spec, ref = reference(tmp_path_factory)
    s = ds.run(spec, tmp_path / "out", workers=2, quiet=True)
    assert s["completed"] == s["units"] == 6 and s["failed"] == 0 and s["grasps"] == 12
    assert files_of(tmp_path / "out") == files_of(ref)
    m1, m2 = read_manifest(ref), read_manifest(tmp_path / "out")
    assert m1["units"] == m2["units"]
    assert {k: v["shard_sha256"] for k, v in m1["completed"].items()} == \
        {k: v["shard_sha256"] for k, v in m2["completed"].items()}
    # A run of a finished dataset runs nothing and changes nothing.
    again = ds.run(spec, tmp_path / "out", workers=2, quiet=True)
    assert again["ran"] == 0 and files_of(tmp_path / "out") == files_of(ref)


def test_shards_are_grasp_files_with_metrics_and_verdicts(tmp_path_factory):
    spec, ref = reference(tmp_path_factory)
    m = read_manifest(ref)
    rule = Rule(m["spec"]["evaluation"]["accept"], m["metric_kinds"])
    accepted = 0
    for u in m["units"]:
        gf = graspd.load_grasps(ref / u["shard"])
        assert gf.object["mesh"] == u["mesh"] and gf.object["scale"] == u["mesh_scale"] == 0.015 * u["scale"]
        assert [g.extra["seed"] for g in gf.grasps] == u["seeds"]
        assert gf.extra["dataset"]["unit"] == u["key"] and gf.extra["dataset"]["spec_sha256"] == m["spec_sha256"]
        for g in gf.grasps:
            met = g.extra["metrics"]
            assert {"ca_cm2", "iv_cm3", "epsilon", "volume", "num_contacts", "task_met"} <= set(met)
            assert "seconds" not in met and "wall_s_batch" not in g.extra["synthesis"]
            assert g.extra["accepted"] == (met["iv_cm3"] < 1 and met["ca_cm2"] > 0) == rule(met)
            accepted += g.extra["accepted"]
        assert m["completed"][u["key"]]["accepted"] == sum(g.extra["accepted"] for g in gf.grasps)
    assert 0 < accepted < 12  # the rule both accepts and rejects here: the test can fail both ways
    # The shard is what synthesis gives for the seed: the same grasp synthesised directly.
    u = m["units"][0]
    hand = graspd.Hand.from_urdf(m["hand"]["urdf"], n_points=200)
    obj = graspd.Object.from_mesh(u["mesh"], scale=u["mesh_scale"], resolution=24)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g = graspd.synthesize(hand, obj, seeds=u["seeds"][1:], steps=20, threads=1, progress=False)[0]
    shard_g = graspd.load_grasps(ref / u["shard"]).grasps[1]
    assert shard_g.base_position == g.base_position and shard_g.joint_positions == g.joint_positions


def test_table_has_a_row_per_grasp(tmp_path_factory):
    spec, ref = reference(tmp_path_factory)
    m = read_manifest(ref)
    t = pq.read_table(ref / "grasps.parquet")
    assert t.num_rows == 12 == m["table"]["rows"]
    assert t.column_names[:4] == ["unit", "object", "source", "mesh"] and t.column_names[-1] == "accepted"
    assert set(m["metric_names"]) <= set(t.column_names)
    assert t.schema.field("seed").type == pa.int64() and t.schema.field("num_contacts").type == pa.int64()
    assert t.schema.field("task_met").type == pa.bool_()
    joints = json.loads(t.schema.metadata[b"graspd_joint_names"])
    assert joints == m["hand"]["joint_names"]
    rows = t.to_pylist()
    assert [r["unit"] for r in rows] == [u["key"] for u in m["units"] for _ in range(2)]
    for r in rows:
        u = next(x for x in m["units"] if x["key"] == r["unit"])
        g = graspd.load_grasps(ref / u["shard"]).grasps[r["grasp"]]
        assert r["seed"] == g.extra["seed"] == u["seeds"][r["grasp"]]
        assert r["base_position"] == g.base_position and r["mesh_sha256"] == u["mesh_sha256"]
        assert r["joints"] == [g.joint_positions[j] for j in joints]
        assert r["squeeze_joints"] == [g.squeeze_joint_positions[j] for j in joints]
        assert r["iv_cm3"] == g.extra["metrics"]["iv_cm3"] and r["accepted"] == g.extra["accepted"]
        assert r["loss_task"] == g.extra["losses"]["task"]
    assert sum(r["accepted"] for r in rows) == sum(d["accepted"] for d in m["completed"].values())


def test_failures_are_recorded_and_retried(tmp_path):
    (tmp_path / "good.obj").write_text(CUBE_OBJ)
    (tmp_path / "bad.obj").write_text("this is not a mesh\n")
    (tmp_path / "gone.urdf").write_text("<robot name='g'><link name='l'><collision><geometry>"
                                       "<mesh filename='missing.obj'/></geometry></collision></link></robot>")
    (tmp_path / "open.obj").write_text(CUBE_OBJ.rsplit("f ", 1)[0])  # a face short: not watertight
    spec = tiny_spec(tmp_path, objects='paths = ["good.obj", "bad.obj", "gone.urdf", "open.obj"]', scales="[0.04]")
    s = ds.run(spec, tmp_path / "out", executor=ds.Inline(), quiet=True)
    assert s["completed"] == 2 and s["failed"] == 2
    m = read_manifest(tmp_path / "out")
    assert any("not watertight" in w for w in m["completed"]["open.obj@0.04"]["warnings"])
    assert m["completed"]["good.obj@0.04"]["warnings"] == [] and m["completed"]["good.obj@0.04"]["cpu_s"] > 0
    st = ds.status(tmp_path / "out")
    assert st["failed"] == 2 and st["pending"] == 0
    errs = {f["key"]: f["error"] for f in st["failures"]}
    assert "bad.obj" in errs["bad.obj@0.04"] and "GraspdError" in errs["bad.obj@0.04"]
    assert "cannot read the mesh" in errs["gone.urdf@0.04"] and "missing.obj" in errs["gone.urdf@0.04"]
    text = ds.format_status(st, tmp_path / "out")
    assert "2 failed" in text and "bad.obj@0.04 (1 attempt)" in text and "--retry-failed" in text
    # Without --retry-failed a resumed run leaves them; with it they run again (one is fixed now).
    assert ds.run(spec, tmp_path / "out", executor=ds.Inline(), quiet=True)["ran"] == 0
    (tmp_path / "bad.obj").write_text(CUBE_OBJ)
    with pytest.raises(graspd.GraspdError, match="the spec's objects changed"):  # a changed mesh is another dataset
        ds.run(spec, tmp_path / "out", executor=ds.Inline(), quiet=True)
    (tmp_path / "bad.obj").write_text("this is not a mesh\n")
    s = ds.run(spec, tmp_path / "out", executor=ds.Inline(), quiet=True, retry_failed=True)
    assert s["ran"] == 2 and s["failed"] == 2
    assert {f["key"]: f["attempts"] for f in ds.status(tmp_path / "out")["failures"]} == \
        {"bad.obj@0.04": 2, "gone.urdf@0.04": 2}


def test_a_second_run_is_locked_out(tmp_path):
    spec = tiny_spec(tmp_path, objects='paths = ["pybullet_data:random_urdfs/001/001.urdf"]', scales="[1.0]")
    out = tmp_path / "out"
    out.mkdir()
    with Lock(out):
        with pytest.raises(graspd.GraspdError, match=r"is in use by another run \(pid %d" % os.getpid()):
            ds.run(spec, out, executor=ds.Inline(), quiet=True)
    # A lock left by a dead process (here: one that has exited) is replaced, with a warning.
    p = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    import socket

    (out / "run.lock").write_text(json.dumps(dict(pid=int(p.stdout), host=socket.gethostname(), since="then")))
    with pytest.warns(graspd.GraspdWarning, match="replacing the stale lock of a dead run"):
        s = ds.run(spec, out, executor=ds.Inline(), quiet=True)
    assert s["completed"] == 1 and not (out / "run.lock").exists()
    # A lock of another host is not ours to judge: refused, saying how to remove it.
    (out / "run.lock").write_text(json.dumps(dict(pid=1, host="elsewhere.example", since="then")))
    with pytest.raises(graspd.GraspdError, match="locked by a run on host 'elsewhere.example'.*remove"):
        ds.run(spec, out, executor=ds.Inline(), quiet=True)


def test_corrupt_shard_is_redone_and_other_spec_refused(tmp_path_factory, tmp_path):
    spec, ref = reference(tmp_path_factory)
    import shutil

    out = tmp_path / "out"
    shutil.copytree(ref, out)
    m = read_manifest(out)
    victim = out / m["units"][2]["shard"]
    b = bytearray(victim.read_bytes())
    i = b.index(b"0.", len(b) // 2)
    b[i + 2] = ord("1") if b[i + 2] != ord("1") else ord("2")  # one digit of a number: still valid JSON
    victim.write_bytes(bytes(b))
    with pytest.warns(graspd.GraspdWarning, match="fails its checksum"):
        s = ds.run(spec, out, executor=ds.Inline(), quiet=True)
    assert s["ran"] == 1
    assert files_of(out) == files_of(ref)
    victim.unlink()
    with pytest.warns(graspd.GraspdWarning, match="is missing; redoing it"):
        assert ds.run(spec, out, executor=ds.Inline(), quiet=True)["ran"] == 1
    assert files_of(out) == files_of(ref)
    other = tiny_spec(tmp_path, accept="iv_cm3 < 2", name="other.toml")
    with pytest.raises(graspd.GraspdError, match="holds a dataset of another spec"):
        ds.run(other, out, executor=ds.Inline(), quiet=True)


def test_cli_run_and_status(tmp_path_factory, tmp_path, capsys):
    """graspd_cli dataset run -j 1 (the CLI's function, in this process): the bytes of the
    reference run too; status and the CLI's errors."""
    from graspd._dataset_cli import dataset_main

    spec, ref = reference(tmp_path_factory)
    assert dataset_main(["run", str(spec), "-o", str(tmp_path / "out"), "-j", "1", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "6/6 units done, 0 failed" in err and "[1/6]" not in err  # quiet: the final line only
    assert files_of(tmp_path / "out") == files_of(ref)
    assert dataset_main(["status", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "units: 6 (6 done, 0 failed, 0 pending)" in out and "table: grasps.parquet, 12 rows of 6 units" in out
    assert dataset_main(["status", str(tmp_path / "nothing")]) == 1
    assert "no dataset here" in capsys.readouterr().err
    assert dataset_main(["run", str(tmp_path / "nope.toml"), "-o", str(tmp_path / "o2")]) == 1
    assert "cannot read dataset spec" in capsys.readouterr().err
    assert dataset_main(["frobnicate"]) == 2 and "unknown subcommand 'frobnicate'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        dataset_main(["run", str(spec), "-o", str(tmp_path / "o3"), "-j", "0"])
    assert "-j must be at least 1" in capsys.readouterr().err


def test_progress_figures():
    import io

    from graspd.dataset_progress import Progress

    buf = io.StringIO()
    p = Progress(4, done=1, accepted=2, stream=buf, bar=False)
    p.update(dict(key="a@1.0"), dict(ok=True, accepted=3, grasps=4, timings_s=dict(prepare=1.0)))
    p.update(dict(key="b@1.0"), dict(ok=False, error="ValueError: no"))
    assert p.done == 2 and p.failed == 1 and p.accepted == 5 and p.new_accepted == 3
    assert p.rate_per_min() > 0 and p.eta_s() is not None
    p.close("end")
    out = buf.getvalue()
    assert "[2/4] a@1.0: 3/4 accepted" in out and "[3/4] b@1.0: FAILED: ValueError: no" in out and "end" in out
    pytest.importorskip("rich")
    buf = io.StringIO()
    p = Progress(2, stream=buf, bar=True)
    p.update(dict(key="a@1.0"), dict(ok=True, accepted=1, grasps=2, timings_s={}))
    p.close("end")
    assert "1 grasps accepted" in buf.getvalue() and "/min" in buf.getvalue() and "ETA" in buf.getvalue()


def test_grids_come_from_the_cache(tmp_path, monkeypatch):
    """prepare_object is graspd.grid_cache: the first run builds the grid entry, the next loads
    it (same shard bytes), a damaged entry is rebuilt with a warning in the unit's record."""
    monkeypatch.setenv("GRASPD_CACHE", str(tmp_path / "cache"))
    spec = tiny_spec(tmp_path, objects='paths = ["pybullet_data:random_urdfs/001/001.urdf"]', scales="[1.0]")
    ds.run(spec, tmp_path / "a", executor=ds.Inline(), quiet=True)
    entries = list((tmp_path / "cache" / "grids").glob("*.sdf"))
    assert len(entries) == 1
    stamp = entries[0].stat().st_mtime_ns
    ds.run(spec, tmp_path / "b", executor=ds.Inline(), quiet=True)
    assert entries[0].stat().st_mtime_ns == stamp and files_of(tmp_path / "b") == files_of(tmp_path / "a")
    b = bytearray(entries[0].read_bytes())
    b[len(b) // 2] ^= 0x40
    entries[0].write_bytes(bytes(b))
    ds.run(spec, tmp_path / "c", executor=ds.Inline(), quiet=True)
    (key,) = read_manifest(tmp_path / "c")["completed"]
    assert any("is unusable and is rebuilt" in w for w in read_manifest(tmp_path / "c")["completed"][key]["warnings"])
    assert files_of(tmp_path / "c") == files_of(tmp_path / "a")
