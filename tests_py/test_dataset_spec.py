"""The dataset spec, the acceptance rule and the unit plan (graspd.dataset_spec, dataset_rule,
dataset_units): every key checked with a clear error, the rule safe, seeds from identity."""

import math
import os

import pytest

import graspd
from graspd.dataset_rule import Rule
from graspd.dataset_spec import load_spec, metric_names
from graspd.dataset_units import find_objects, grasp_seed, plan_units, resolve_hand, urdf_mesh

HAND = os.path.join(os.path.dirname(__file__), "data", "three_finger_hand.urdf")
CUBE = "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n" \
       "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n"


def write_spec(tmp_path, body, name="spec.toml"):
    p = tmp_path / name
    p.write_text(body)
    return p


BASE = f"""
grasps = 2
[hand]
urdf = "{HAND}"
[objects]
paths = ["a.obj"]
"""


@pytest.fixture
def objdir(tmp_path):
    (tmp_path / "a.obj").write_text(CUBE)
    return tmp_path


def test_defaults_and_hash(objdir):
    s = load_spec(write_spec(objdir, BASE))
    assert s.data["seed"] == 0 and s.data["objects"]["scales"] == [1.0]
    assert s.data["evaluation"]["metrics"] == ["ca", "iv", "epsilon"] and s.data["evaluation"]["accept"] == "true"
    assert s.data["synthesis"]["threads"] == 1
    # The hash is of the content: the same spec elsewhere has it, a changed value does not.
    s2 = load_spec(write_spec(objdir, BASE, "other.toml"))
    assert s2.sha256 == s.sha256
    s3 = load_spec(write_spec(objdir, BASE.replace("grasps = 2", "grasps = 3"), "third.toml"))
    assert s3.sha256 != s.sha256


@pytest.mark.parametrize("edit, message", [
    (("grasps = 2", "grasps = 2\ncolour = 1"), "unknown key 'colour'"),
    (("grasps = 2", "grasps = 0"), "grasps must be >= 1"),
    (("grasps = 2", "grasps = 'x'"), "grasps must be an integer"),
    (("[objects]", "[objects]\nglob = '*.obj'"), "exactly one of folder, glob, list, paths (got glob, paths)"),
    (('paths = ["a.obj"]', 'paths = ["a.obj"]\nscales = []'), "objects.scales must be a non-empty list"),
    (('paths = ["a.obj"]', 'paths = ["a.obj"]\nscales = [1.0, -2]'), "objects.scales[1] must be > 0"),
    (('paths = ["a.obj"]', 'paths = ["a.obj"]\nscales = {min = 1, max = 2}'), "missing key 'objects.scales.num'"),
    (('paths = ["a.obj"]', 'paths = ["a.obj"]\nscales = [1.0, 1.0]'), "has a value twice"),
    (("[hand]", "[hand]\nfingers = 3"), "unknown key 'hand.fingers'"),
    (("[hand]", "[hand]\ngeometry = 'mesh'"), "hand.geometry must be 'collision' or 'visual'"),
    (("grasps = 2", "grasps = 2\n[synthesis]\nsteps = 0"), "synthesis.steps must be >= 1"),
    (("grasps = 2", "grasps = 2\n[synthesis]\nlr_posee = 0.1"), "unknown key 'synthesis.lr_posee'"),
    (("grasps = 2", "grasps = 2\n[synthesis]\ndisturbances = 'all'"), "synthesis.disturbances: unknown set 'all'"),
    (("grasps = 2", "grasps = 2\n[synthesis.approach]\nsqueez = 0.1"), "unknown key 'synthesis.approach.squeez'"),
    (("grasps = 2", "grasps = 2\n[evaluation]\nmetrics = ['ca', 'grip']"), "evaluation.metrics[1]: unknown metric 'grip'"),
    (("grasps = 2", "grasps = 2\n[evaluation.params]\nvoxel = 1"), "unknown key 'evaluation.params.voxel'"),
    (("grasps = 2", "grasps = 2\n[prepare]\nresolution = 4"), "prepare.resolution must be >= 8"),
])
def test_bad_specs_name_the_key(objdir, edit, message):
    body = BASE.replace(*edit)
    with pytest.raises(graspd.GraspdError, match="spec.toml: ") as e:
        load_spec(write_spec(objdir, body))
    assert message in str(e.value)


def test_missing_tables_and_bad_toml(objdir):
    with pytest.raises(graspd.GraspdError, match=r"missing table \[hand\]"):
        load_spec(write_spec(objdir, "grasps = 1\n[objects]\npaths=['a.obj']\n"))
    with pytest.raises(graspd.GraspdError, match="not a valid TOML file"):
        load_spec(write_spec(objdir, "grasps = = 1\n"))
    with pytest.raises(graspd.GraspdError, match="missing key 'hand.urdf'"):
        load_spec(write_spec(objdir, "[hand]\n[objects]\npaths=['a.obj']\n"))
    with pytest.raises(graspd.GraspdError, match="cannot read dataset spec"):
        load_spec(objdir / "nope.toml")


def test_scale_range(objdir):
    s = load_spec(write_spec(objdir, BASE.replace('paths = ["a.obj"]',
                                                  'paths = ["a.obj"]\nscales = {min = 0.8, max = 1.2, num = 3}')))
    assert s.data["objects"]["scales"] == pytest.approx([0.8, 1.0, 1.2], abs=1e-15)


NAMES = metric_names(["ca", "iv", "epsilon", "sd", "hold"])


def test_rule_evaluates():
    r = Rule("hold and sd_cm < 1 and iv_cm3 < 3", NAMES)
    assert r(dict(hold=True, sd_cm=0.5, iv_cm3=1.0))
    assert not r(dict(hold=False, sd_cm=0.5, iv_cm3=1.0))
    assert not r(dict(hold=True, sd_cm=1.5, iv_cm3=1.0))
    assert Rule("hold_passed == 6 or not (epsilon <= 0.1)", NAMES)(dict(hold_passed=5, epsilon=0.2))
    assert Rule("0.1 < epsilon < 2", NAMES)(dict(epsilon=1.0))
    assert not Rule("0.1 < epsilon < 2", NAMES)(dict(epsilon=3.0))
    assert Rule("loss_task < -1 or ca_cm2 >= 0", NAMES)(dict(loss_task=0.0, ca_cm2=0.0))
    assert Rule("true", NAMES)({}) and not Rule("false", NAMES)({})
    assert Rule("task_met == true", NAMES)(dict(task_met=True))
    # Missing or not finite: every comparison with it is false.
    assert not Rule("ca_over_iv > 0", NAMES)(dict(ca_over_iv=math.inf))
    assert not Rule("ca_over_iv <= 1e300 or ca_over_iv > 1e300", NAMES)(dict(ca_over_iv=None))
    assert Rule("not ca_over_iv > 0", NAMES)(dict(ca_over_iv=None))
    assert Rule("sd_cm < 1", NAMES).used == {"sd_cm"}


@pytest.mark.parametrize("text, message", [
    ("grip > 1", "unknown metric 'grip'"),
    ("hold == 6", "'hold' is true or false, it cannot be compared with a number"),
    ("hold == 6", "hold_passed == 6"),
    ("sd_cm", "is a number; compare it"),
    ("sd_cm == true", "'sd_cm' (Name) is a number; compare it with a number, not true/false"),
    ("6 == hold", "write `hold` or `hold_passed == 6`"),
    ("sd_cm + 1 < 2", "not allowed"),
    ("__import__('os').system('true')", "not allowed"),
    ("sd_cm.real < 1", "not allowed"),
    ("sd_cm in [1, 2]", "not allowed"),
    ("[x for x in ()]", "not allowed"),
    ("sd_cm < 'a'", "not allowed"),
    ("sd_cm <", "cannot parse the rule"),
    ("", "non-empty string"),
])
def test_rule_refuses(text, message):
    with pytest.raises(graspd.GraspdError) as e:
        Rule(text, NAMES)
    assert message in str(e.value)


def test_rule_in_spec_names_available_metrics(objdir):
    body = BASE + "[evaluation]\nmetrics = ['ca']\naccept = 'sd_cm < 1'\n"
    with pytest.raises(graspd.GraspdError, match="evaluation.accept: unknown metric 'sd_cm'.*ca_cm2"):
        load_spec(write_spec(objdir, body))


def test_objects_folder_glob_list_and_urdf(tmp_path):
    d = tmp_path / "objs"
    (d / "sub").mkdir(parents=True)
    (d / "b.obj").write_text(CUBE)
    (d / "a.stl.txt").write_text("not a mesh")
    (d / "sub" / "c.obj").write_text(CUBE)
    (d / "sub" / "c.urdf").write_text(
        "<robot name='c'><link name='l'><visual><geometry><box size='1 1 1'/></geometry></visual>"
        "<collision><geometry><mesh filename='c.obj' scale='0.5 0.5 0.5'/></geometry></collision></link></robot>")
    assert [i for i, _ in find_objects({"folder": "objs"}, str(tmp_path))] == ["objs/b.obj"]
    got = find_objects({"glob": "objs/**/*.*"}, str(tmp_path))
    assert [i for i, _ in got] == ["objs/a.stl.txt", "objs/b.obj", "objs/sub/c.obj", "objs/sub/c.urdf"]  # as matched
    (tmp_path / "list.txt").write_text("# two objects\nobjs/sub/c.urdf\n\nobjs/b.obj  # a cube\n")
    got = find_objects({"list": "list.txt"}, str(tmp_path))
    assert [i for i, _ in got] == ["objs/b.obj", "objs/sub/c.urdf"]
    assert urdf_mesh(str(d / "sub" / "c.urdf")) == (str(d / "sub" / "c.obj"), 0.5)
    (tmp_path / "bad.txt").write_text("objs/missing.obj\n")
    with pytest.raises(graspd.GraspdError, match=r"bad.txt:1: no such file 'objs/missing.obj'"):
        find_objects({"list": "bad.txt"}, str(tmp_path))
    with pytest.raises(graspd.GraspdError, match="matches no file"):
        find_objects({"glob": "objs/*.ply"}, str(tmp_path))


@pytest.mark.parametrize("geom, message", [
    ("<mesh filename='c.obj' scale='1 2 1'/>", "not one positive number thrice"),
    ("<box size='1 1 1'/>", "no mesh geometry"),
    ("<mesh filename='package://x/c.obj'/>", "package:// meshes are not supported"),
])
def test_urdf_object_errors(tmp_path, geom, message):
    p = tmp_path / "o.urdf"
    p.write_text(f"<robot name='o'><link name='l'><collision><geometry>{geom}</geometry></collision></link></robot>")
    with pytest.raises(graspd.GraspdError, match=message):
        urdf_mesh(str(p))


def test_urdf_origin_refused(tmp_path):
    p = tmp_path / "o.urdf"
    p.write_text("<robot name='o'><link name='l'><collision><origin xyz='0 0 0.1'/><geometry>"
                 "<mesh filename='c.obj'/></geometry></collision></link></robot>")
    with pytest.raises(graspd.GraspdError, match="origin is not the identity"):
        urdf_mesh(str(p))


def test_pybullet_urdf_objects_and_seeds(tmp_path):
    spec = write_spec(tmp_path, BASE.replace('paths = ["a.obj"]', 'glob = "pybullet_data:random_urdfs/00[01]/*.urdf"\n'
                                                                  'scales = [1.0, 2.0]'))
    s = load_spec(spec)
    units = plan_units(s)
    assert [u["key"] for u in units] == ["pybullet_data:random_urdfs/000/000.urdf@1.0",
                                         "pybullet_data:random_urdfs/000/000.urdf@2.0",
                                         "pybullet_data:random_urdfs/001/001.urdf@1.0",
                                         "pybullet_data:random_urdfs/001/001.urdf@2.0"]
    u = units[1]
    assert u["mesh"].endswith("random_urdfs/000/000.obj") and u["mesh_scale"] == pytest.approx(0.03)
    assert len(u["mesh_sha256"]) == 64 and u["error"] is None
    # Seeds from the dataset seed and the unit key only: a unit keeps its seeds when the object
    # list around it changes, and they all differ.
    assert u["seeds"] == [grasp_seed(0, u["key"], k) for k in range(2)]
    alone = plan_units(load_spec(write_spec(tmp_path, BASE.replace(
        'paths = ["a.obj"]', 'paths = ["pybullet_data:random_urdfs/000/000.urdf"]\nscales = [2.0]'), "b.toml")))
    assert alone[0]["seeds"] == u["seeds"]
    seeds = [x for v in units for x in v["seeds"]]
    assert len(set(seeds)) == len(seeds) and all(0 <= x < 2 ** 53 for x in seeds)
    assert grasp_seed(1, u["key"], 0) != grasp_seed(0, u["key"], 0)
    assert len({v["shard"] for v in units}) == len(units)


def test_hand_resolution(objdir):
    h = resolve_hand(load_spec(write_spec(objdir, BASE)))
    assert h["urdf"] == HAND and h["hand_spec"] is None and len(h["urdf_sha256"]) == 64
    with pytest.raises(graspd.GraspdError, match="hand.hand_spec: no such file"):
        resolve_hand(load_spec(write_spec(objdir, BASE.replace("[hand]", "[hand]\nhand_spec = 'x.xml'"))))
    with pytest.raises(graspd.GraspdError, match="hand.urdf: unknown asset 'shadow'"):
        resolve_hand(load_spec(write_spec(objdir, BASE.replace(f'urdf = "{HAND}"', 'urdf = "asset:shadow"'))))
    a = resolve_hand(load_spec(write_spec(objdir, BASE.replace(f'urdf = "{HAND}"', 'urdf = "asset:allegro_right_hand"'))))
    assert a["urdf"] == graspd.assets.allegro_right_hand_urdf() and a["hand_spec"].endswith("allegro_right_hand.xml")


def test_import_graspd_does_not_import_the_extras():
    import subprocess
    import sys

    code = ("import sys, graspd; bad = [m for m in ('pyarrow', 'distributed', 'dask', 'rich', 'tqdm', 'graspd.dataset') "
            "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
