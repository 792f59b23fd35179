"""graspd_cli (the bundled C++ binary, through the package's entry point)."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import graspd


def cli(*args):
    return subprocess.run([sys.executable, "-m", "graspd", *map(str, args)], capture_output=True, text=True)


def test_help_and_version():
    r = cli("--help")
    assert r.returncode == 0 and "commands:" in r.stdout and "sdf build" in r.stdout and "eval FILE" in r.stdout
    r = cli("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"graspd {graspd.__version__}"
    r = cli("frobnicate")
    assert r.returncode == 2 and "unknown command" in r.stderr


def test_hand_command():
    share = graspd.assets.example_robot_data_share()
    r = cli("hand", graspd.assets.allegro_right_hand_urdf(), "--package-dir", share, "--points", "500")
    assert r.returncode == 0, r.stderr
    assert "21 links, 16 dofs, 500 contact points" in r.stdout
    assert "joint_12.0" in r.stdout and "[0.2630, 1.3960]" in r.stdout
    r = cli("hand", "/no/such.urdf")
    assert r.returncode == 1 and "cannot open URDF file" in r.stderr


def test_hand_command_prints_the_inferred_model(tmp_path, plates_urdf):
    """`graspd_cli hand` ends with the hand model synthesis infers, the values of
    graspd.InferredHand to the printed digits; a hand that cannot close gets synth's warning."""
    urdf = Path(__file__).resolve().parent / "data" / "three_jaw_gripper.urdf"
    r = cli("hand", urdf, "--points", "500")
    assert r.returncode == 0, r.stderr
    text = r.stdout.split("inferred hand model")[1]
    m = graspd.InferredHand.of(graspd.Hand.from_urdf(urdf, n_points=500))
    assert "a gripper" in text.splitlines()[0] and m.gripper
    rows = {ln.split()[0]: ln.split()[1:] for ln in text.splitlines()[1:] if ln.strip()}
    assert rows["palm"] == ["link", m.frame.palm_link]
    np.testing.assert_allclose([float(x) for x in rows["normal"]], m.frame.normal, atol=6e-5)
    np.testing.assert_allclose([float(x) for x in rows["finger"]], m.frame.finger, atol=6e-5)
    np.testing.assert_allclose([float(x) for x in rows["centre"][1:4]], m.frame.center, atol=6e-5)
    assert abs(float(rows["size"][1]) - m.size) < 6e-5
    assert rows["close"][:2] == ["close", "down"] and m.close_sign[0] == -1
    np.testing.assert_allclose([float(x) for x in rows["close"][2:]], [m.frame.open_q[0], m.closed_q[0]], atol=6e-5)
    assert "warning" not in r.stderr
    # A hand with every role: each dof's row says what graspd.InferredHand says.
    urdf = Path(__file__).resolve().parent / "data" / "three_finger_hand.urdf"
    r = cli("hand", urdf, "--points", "500")
    assert r.returncode == 0, r.stderr
    text = r.stdout.split("inferred hand model")[1]
    hand = graspd.Hand.from_urdf(urdf, n_points=500)
    m = graspd.InferredHand.of(hand)
    assert "a hand (its fingers close over the palm)" in text.splitlines()[0] and not m.gripper
    rows = {ln.split()[0]: ln.split()[1:] for ln in text.splitlines()[1:] if ln.strip()}
    for j, name in enumerate(hand.joint_names):
        role, way = rows[name][:2]
        assert role == m.roles[j]
        assert way == ("-" if role != "close" else {1: "up", -1: "down"}[int(m.close_sign[j])]), (name, way)
    assert {"close", "spread", "oppose"} <= set(m.roles)
    fixed = tmp_path / "fixed.urdf"
    fixed.write_text(plates_urdf.read_text().replace("type='prismatic'", "type='fixed'"))
    r = cli("hand", fixed, "--points", "100")
    assert r.returncode == 0, r.stderr
    assert "inferred hand model (docs/method.md#hand-model): rigid (no joint closes it)" in r.stdout
    msg = graspd.synth.cannot_close(graspd.Hand.from_urdf(fixed, n_points=100))
    assert r.stderr.strip() == "graspd_cli hand: warning: " + msg


def test_sdf_build_info_query(tmp_path):
    out = tmp_path / "mug.sdf"
    r = cli("sdf", "build", graspd.assets.pybullet_data_path("objects/mug.obj"), "-o", out, "--resolution", "64")
    assert r.returncode == 0, r.stderr
    assert out.exists() and "spacing" in r.stdout
    r = cli("sdf", "info", out)
    assert r.returncode == 0 and "grid" in r.stdout
    r = cli("sdf", "query", out, 0.0, 0.0, 0.5)
    assert r.returncode == 0
    phi = float(r.stdout.split()[1])
    obj = graspd.Object.load(out)
    assert phi == pytest.approx(float(obj.sdf([[0.0, 0.0, 0.5]])[0][0]), abs=1e-8)
    r = cli("sdf", "build", tmp_path / "missing.obj", "-o", out)
    assert r.returncode == 1 and "cannot open mesh file" in r.stderr


def test_help_is_the_readme_block_and_lists_the_abi_names():
    import re
    from pathlib import Path

    from graspd._capi import lib

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = re.search(r"## CLI\n\n```\n(.*?)```", readme, re.S).group(1)
    assert cli("--help").stdout == block
    names = []
    while (n := lib.graspd_disturbance_name(len(names))) is not None:
        names.append(n.decode())
    assert "axes+spin" in names
    assert " | ".join(names) in cli("synth", "--help").stdout
    r = cli("synth", "--hand", "h", "--object", "o", "--out", "g", "--disturbances", "spin")
    assert r.returncode == 2 and "known: " + ", ".join(names) in r.stderr
    for opt, v in (("--scale", "nan"), ("--alpha", "inf"), ("--mass", "1e999"), ("--num", "0"), ("--steps", "1.5"),
                   ("--object-points", "-1"), ("--object-margin", "-0.001"), ("--finalists", "0")):
        r = cli("synth", "--hand", "h", "--object", "o", "--out", "g", opt, v)
        assert r.returncode == 2 and f"bad or missing value for {opt}" in r.stderr


def _compare_grasp_files(a, b):
    """The same grasps: pose, joints, pre-grasp and squeeze, losses, seeds and r0 equal to the last bit."""
    assert [g.id for g in a.grasps] == [g.id for g in b.grasps]
    for ga, gb in zip(a.grasps, b.grasps):
        assert ga.base_position == gb.base_position and ga.base_quaternion_xyzw == gb.base_quaternion_xyzw
        assert ga.joint_positions == gb.joint_positions and list(ga.joint_positions) == list(gb.joint_positions)
        assert ga.pregrasp_joint_positions == gb.pregrasp_joint_positions is not None
        assert ga.squeeze_joint_positions == gb.squeeze_joint_positions is not None
        assert ga.extra["approach"] == gb.extra["approach"]
        assert ga.extra["losses"] == gb.extra["losses"]
        assert ga.extra["constraints"] == gb.extra["constraints"]
        assert ga.extra["seed"] == gb.extra["seed"]
        assert ga.extra["synthesis"]["r0"] == gb.extra["synthesis"]["r0"]
        for k in ("steps", "relaxed", "coarse_to_fine", "leaky", "disturbances", "c2f_fraction", "candidates",
                  "candidate_fraction", "finalists", "object_points", "object_margin", "contact_r"):
            assert ga.extra["synthesis"][k] == gb.extra["synthesis"][k], k
        for k in ("every", "terms", "values", "base_pose", "joint_positions"):
            assert ga.extra["history"][k] == gb.extra["history"][k], k


def test_cli_synth_writes_what_the_python_api_writes(tmp_path):
    import trimesh

    from graspd import assets

    mesh = tmp_path / "ball.stl"
    trimesh.creation.icosphere(2, 0.04).export(mesh)
    urdf, spec = assets.allegro_right_hand_urdf(), assets.allegro_right_hand_spec()
    out = tmp_path / "cli.json"
    r = cli("synth", "--hand", urdf, "--hand-spec", spec, "--object", mesh, "--num", "2", "--seed", "5", "--steps",
            "40", "--points", "400", "--resolution", "40", "--history-every", "20", "--disturbances", "axes+spin",
            "--threads", "2", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    hand = graspd.Hand.from_urdf(urdf, n_points=400)
    obj = graspd.Object.from_mesh(str(mesh), resolution=40)
    gs = graspd.synthesize(hand, obj, num=2, seed=5, steps=40, hand_spec=spec, disturbances="axes+spin",
                           history_every=20, progress=False)
    py = tmp_path / "py.json"
    graspd.save_grasps(py, {"urdf": urdf, "base_link": None, "geometry": "collision"},
                       {"mesh": str(mesh), "scale": 1.0}, gs)
    a, b = graspd.load_grasps(out), graspd.load_grasps(py)
    assert a.hand["urdf"] == b.hand["urdf"] and a.object["mesh"] == b.object["mesh"]
    _compare_grasp_files(a, b)
    assert a.grasps[0].extra["losses"]["grasp"] > 0  # something was computed
    # Constraint status: the final terms against the run's bounds; the stderr count agrees.
    v_ref = graspd.GraspEnergy(hand, obj, disturbances="axes+spin").v_ref
    so = graspd.SynthOptions()
    for g in a.grasps:
        c, losses = g.extra["constraints"], g.extra["losses"]
        assert c["task"] == {"term": "task", "value": losses["task"], "bound": so.c_task / v_ref,
                             "met": losses["task"] <= so.c_task / v_ref}
        assert c["limit"] == {"term": "limit", "value": losses["limit"], "bound": so.c_limit,
                              "met": losses["limit"] <= so.c_limit}
    met = sum(g.extra["constraints"]["task"]["met"] for g in a.grasps)
    assert f"task constraint met by {met} of 2 grasps, limit constraint by 2 of 2" in r.stderr
    assert ("task constraint missed by" in r.stderr) == (met < 2)
    # The CLI's run facts: the top-level synthesis record.
    top = a.extra["synthesis"]
    assert top["disturbances"] == "axes+spin" and top["mass"] == 2.0 and top["contact_points"] == 400
    # Full precision: the text holds the shortest round-trip form of each double.
    import json

    raw = json.loads(out.read_text())
    assert raw["grasps"][1]["base_position"] == gs[1].base_position
    # A grasp file written by Python and read back and written again: identical text.
    again = tmp_path / "again.json"
    graspd.save_grasps(again, a.hand, {"mesh": a.object["mesh"], "scale": a.object["scale"]}, a.grasps)
    _compare_grasp_files(graspd.load_grasps(again), a)


def test_cli_synth_reports_an_impossible_task_bound(tmp_path, plates_urdf):
    import trimesh

    mesh = tmp_path / "ball.stl"
    trimesh.creation.icosphere(1, 0.04).export(mesh)
    out = tmp_path / "g.json"
    urdf = plates_urdf  # two box plates on a slide: quick to load
    r = cli("synth", "--hand", urdf, "--object", mesh, "--num", "3", "--steps", "5",
            "--points", "200", "--resolution", "24", "--c-task", "1e-12", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    warning = [ln for ln in r.stderr.splitlines() if "warning" in ln]
    assert len(warning) == 1 and warning[0].startswith("graspd_cli synth: warning: task constraint missed by 3 of 3")
    assert "limit constraint missed" not in r.stderr
    assert "task constraint met by 0 of 3 grasps, limit constraint by 3 of 3" in r.stderr
    gf = graspd.load_grasps(out)
    obj = graspd.Object.from_mesh(str(mesh), resolution=24)
    v_ref = graspd.GraspEnergy(graspd.Hand.from_urdf(urdf, n_points=0), obj).v_ref
    for g in gf.grasps:
        t = g.extra["constraints"]["task"]
        assert t == {"term": "task", "value": g.extra["losses"]["task"], "bound": 1e-12 / v_ref, "met": False}
    # An evaluation of the file counts the status in its table.
    recs = graspd.evaluate_file(out, metrics=("iv",))
    assert [rec["task_met"] for rec in recs] == [False] * 3 and all(rec["limit_met"] for rec in recs)
    row = graspd.summarize(recs)[-1]
    assert row["task met"] == 0 and row["limit met"] == 3 and row["task met of"] == 3
    assert "| task met | limit met |" in graspd.table_markdown(graspd.summarize(recs))
    for bad in ("-1", "nan"):
        r = cli("synth", "--hand", "h", "--object", "o", "--out", "g", "--c-task", bad)
        assert r.returncode == 2 and "bad or missing value for --c-task" in r.stderr


def _grasp_dict():
    return {"id": "g", "seed": 3, "base_position": [0.1, 0.2, 0.3], "base_quaternion_xyzw": [0, 0, 0, 1.0],
            "joint_positions": {"j0": 0.5}, "losses": {"task": 0.1, "grasp": 0.2},
            "synthesis": {"r0": 0.01}, "history": {"values": [[0, 1.0], [10, 2.0]]}}


SPOILERS = [  # (field as named in the error, how to put a value there)
    ("grasps[0].base_position[1]", lambda d, v: d["grasps"][0]["base_position"].__setitem__(1, v)),
    ("grasps[0].base_quaternion_xyzw[3]", lambda d, v: d["grasps"][0]["base_quaternion_xyzw"].__setitem__(3, v)),
    ("grasps[0].joint_positions.j0", lambda d, v: d["grasps"][0]["joint_positions"].__setitem__("j0", v)),
    ("grasps[0].losses.grasp", lambda d, v: d["grasps"][0]["losses"].__setitem__("grasp", v)),
    ("grasps[0].synthesis.r0", lambda d, v: d["grasps"][0]["synthesis"].__setitem__("r0", v)),
    ("grasps[0].history.values[1][1]", lambda d, v: d["grasps"][0]["history"]["values"][1].__setitem__(1, v)),
    ("object.scale", lambda d, v: d["object"].__setitem__("scale", v)),
]


@pytest.mark.parametrize("field,spoil", SPOILERS, ids=[f for f, _ in SPOILERS])
@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")], ids=["nan", "inf", "-inf"])
def test_writer_and_reader_refuse_non_finite_values(tmp_path, field, spoil, value):
    import json

    d = {"hand": {"urdf": "/h.urdf", "base_link": None, "geometry": "collision"},
         "object": {"mesh": "/o.obj", "scale": 1.0}, "grasps": [_grasp_dict()]}
    spoil(d, value)
    want = f"{field} is not finite ({value})"
    g = d["grasps"][0]
    rest = {k: v for k, v in g.items() if k not in ("base_position", "base_quaternion_xyzw", "joint_positions", "id")}
    grasp = graspd.Grasp(g["base_position"], g["base_quaternion_xyzw"], g["joint_positions"], g["id"], extra=rest)
    path = tmp_path / "g.json"
    with pytest.raises(graspd.GraspdError, match=re.escape(want)) as e:
        graspd.save_grasps(path, d["hand"], d["object"], [grasp])
    assert e.value.status == "NON_FINITE" and not path.exists()
    # A file that holds one: Python's json writes NaN / Infinity, and reads 1e999 as inf.
    text = json.dumps(dict(format="graspd-grasps", version=1, **d))
    path.write_text(text.replace("-Infinity", "-1e999").replace("Infinity", "1e999"))
    with pytest.raises(graspd.GraspdError, match=re.escape(f"{path}: {want}")) as e:
        graspd.load_grasps(path)
    assert e.value.status == "NON_FINITE"


# ---- eval and fuse started from outside the environment -------------------------------------
# The binary is run directly with nothing of the environment in reach (env -i, PATH without
# its Python): it finds the interpreter that owns its package, or says what to do.
CLEAN = ["env", "-i", "PATH=/usr/bin:/bin"]


def _copy_package(dest):
    import shutil
    from pathlib import Path

    src = Path(graspd.__file__).resolve().parent
    shutil.copytree(src, dest, symlinks=True, ignore=shutil.ignore_patterns("__pycache__", "graspd_cli.python"))
    assert (dest / "graspd_cli").exists(), "the package has no graspd_cli binary (copy build/graspd_cli there)"
    return dest / "graspd_cli"


def _run_clean(exe, *args):
    return subprocess.run(CLEAN + [str(exe), *args], capture_output=True, text=True, timeout=120)


def _assert_python_commands_run(exe):
    r = _run_clean(exe, "eval", "--help")
    assert r.returncode == 0 and r.stdout.startswith("usage: graspd_cli eval"), r.stderr
    r = _run_clean(exe, "fuse", "--help")
    assert r.returncode == 0 and r.stdout.startswith("usage: graspd_cli fuse"), r.stderr


def test_python_commands_from_an_installed_package_in_a_venv(tmp_path):
    """The wheel layout <venv>/lib/pythonX.Y/site-packages/graspd/graspd_cli: the venv's Python."""
    import sysconfig
    from pathlib import Path

    import numpy

    env = tmp_path / "env"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(env)], check=True)
    site = Path(subprocess.run([str(env / "bin" / "python"), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                               capture_output=True, text=True, check=True).stdout.strip())
    exe = _copy_package(site / "graspd")
    # The dependencies (numpy, trimesh, ...) from this environment, after the venv's own graspd.
    (site / "deps.pth").write_text(str(Path(numpy.__file__).resolve().parents[1]) + "\n")
    assert sysconfig.get_python_version() in site.parent.name
    _assert_python_commands_run(exe)


def test_python_commands_with_the_recorded_interpreter(tmp_path):
    """A package outside site-packages with graspd_cli.python (written at install): that Python,
    importing this package."""
    exe = _copy_package(tmp_path / "pkg" / "graspd")
    r = _run_clean(exe, "eval", "--help")
    assert r.returncode == 1 and "no interpreter is recorded" in r.stderr
    assert "python -m graspd eval" in r.stderr and "GRASPD_PYTHON=" in r.stderr
    record = exe.parent / "graspd_cli.python"
    record.write_text(sys.executable + "\n")
    _assert_python_commands_run(exe)
    record.write_text(str(tmp_path / "gone" / "python3") + "\n")
    r = _run_clean(exe, "fuse", "--help")
    assert r.returncode == 1 and "is not there any more" in r.stderr and "GRASPD_PYTHON" in r.stderr
    # GRASPD_PYTHON (what the Python front door sets) comes first.
    r = subprocess.run(CLEAN + [f"GRASPD_PYTHON={sys.executable}", str(exe), "fuse", "--help"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.startswith("usage: graspd_cli fuse"), r.stderr


def test_python_commands_from_a_cpp_install_say_what_to_install(tmp_path):
    """A binary outside any Python package (cmake --install): exactly what to install and run."""
    import shutil

    src = _copy_package(tmp_path / "pkg" / "graspd")
    (tmp_path / "bin").mkdir()
    exe = tmp_path / "bin" / "graspd_cli"
    shutil.copy2(src, exe)
    for lib in src.parent.glob("libgraspd.so*"):
        shutil.copy2(lib, tmp_path / "bin", follow_symlinks=False)
    for cmd in ("eval", "fuse"):
        r = _run_clean(exe, cmd, "--help")
        assert r.returncode == 1, r.stdout
        assert f"{cmd} is implemented in the graspd Python package" in r.stderr
        assert "python3 -m pip install " in r.stderr and f"python3 -m graspd {cmd}" in r.stderr
        assert "GRASPD_PYTHON=/path/to/python" in r.stderr
    r = _run_clean(exe, "--version")  # the native commands need no Python
    assert r.returncode == 0 and r.stdout.startswith("graspd ")


def test_the_python_commands_are_the_binary_tables():
    """The binary's table marks the commands the Python package runs; graspd._commands holds
    exactly those, and `python -m graspd NAME --help` reaches each of them."""
    from graspd._commands import COMMANDS

    help_text = cli("--help").stdout
    blocks = re.findall(r"^  (\w+) .*?(?=^  \w|\n\n)", help_text, re.S | re.M)
    python_side = {m.group(1) for m in re.finditer(r"^  (\w+) (?:(?!^  \w).)*?\(runs in the Python package\)",
                                                   help_text, re.S | re.M)}
    assert python_side == set(COMMANDS) and {"hand", "sdf", "synth"} <= set(blocks)
    for name in COMMANDS:
        r = cli(name, "--help")
        assert r.returncode == 0 and r.stdout.startswith(f"usage: graspd_cli {name}"), r.stderr
    r = subprocess.run([sys.executable, "-m", "graspd._commands", "synth"], capture_output=True, text=True)
    assert r.returncode == 2 and "not a command of the Python package" in r.stderr


def test_cli_synth_self_collision_pairs_reach_the_grasp_file(tmp_path, plates_urdf):
    import trimesh

    from graspd.evaluate import _hand_kwargs

    mesh = tmp_path / "ball.stl"
    trimesh.creation.icosphere(1, 0.02).export(mesh)
    out = tmp_path / "g.json"
    base = ["synth", "--hand", plates_urdf, "--object", mesh, "--num", "1", "--steps", "3", "--points", "100",
            "--resolution", "16", "--quiet", "--out", out]
    # The two plates are adjacent: the rule never pairs them; --collision-pair does.
    assert graspd.Hand.from_urdf(plates_urdf, n_points=0).self_collision_pairs == []
    r = cli(*base, "--collision-pair", "a,b", "--self-collision-margin", "0.003", "--package-dir", tmp_path)
    assert r.returncode == 0, r.stderr
    gf = graspd.load_grasps(out)
    assert gf.hand["extra_collision_pairs"] == [["a", "b"]] and gf.hand["self_collision_margin"] == 0.003
    assert gf.hand["package_dirs"] == [str(tmp_path)] and "remove_collision_pairs" not in gf.hand
    hand = graspd.Hand.from_urdf(**_hand_kwargs(gf.hand))
    assert hand.self_collision_pairs == [("a", "b")] and hand.spec["self_collision_margin"] == 0.003
    # In both lists: the added pair is checked (docs/kinematics.md), and the file keeps both.
    r = cli(*base, "--collision-pair", "a,b", "--no-collision-pair", "b,a")
    assert r.returncode == 0, r.stderr
    gf = graspd.load_grasps(out)
    assert gf.hand["remove_collision_pairs"] == [["b", "a"]] and gf.hand["extra_collision_pairs"] == [["a", "b"]]
    assert graspd.Hand.from_urdf(**_hand_kwargs(gf.hand)).self_collision_pairs == [("a", "b")]
    # Malformed pairs are usage errors; an unknown link is the library's error, naming it.
    for bad in ("a", "a,", ",b", "a,b,c"):
        r = cli(*base, "--collision-pair", bad)
        assert r.returncode == 2 and "expected two link names as A,B" in r.stderr
    r = cli(*base, "--collision-pair", "a,nosuchlink")
    assert r.returncode == 1 and "nosuchlink" in r.stderr
    r = cli(*base, "--self-collision-margin", "-1")
    assert r.returncode == 2 and "--self-collision-margin" in r.stderr


def test_save_grasps_takes_a_hand_and_writes_what_loads_it_again(tmp_path, plates_urdf):
    from graspd.evaluate import _hand_kwargs

    hand = graspd.Hand.from_urdf(plates_urdf, n_points=0, extra_collision_pairs=[("b", "a")],
                                 self_collision_margin=1e-3, package_dirs=[tmp_path])
    g = graspd.Grasp.from_config(hand, [0, 0, 0.1, 0, 0, 0, 1], [0.01])
    path = tmp_path / "h.json"
    graspd.save_grasps(path, hand, {"mesh": str(tmp_path / "m.stl"), "scale": 1.0}, [g])
    gf = graspd.load_grasps(path)
    assert gf.hand == dict(urdf=str(plates_urdf), base_link=None, geometry="collision", package_dirs=[str(tmp_path)],
                           extra_collision_pairs=[["b", "a"]], self_collision_margin=1e-3)
    again = graspd.Hand.from_urdf(**_hand_kwargs(gf.hand))
    assert again.self_collision_pairs == hand.self_collision_pairs == [("a", "b")]
    with pytest.raises(graspd.GraspdError, match="not loaded from a URDF file"):
        graspd.Hand.from_urdf_string(plates_urdf.read_text(), n_points=0).file_entry()


def test_synth_warns_when_the_object_is_in_other_units(tmp_path, plates_urdf):
    import warnings

    import trimesh

    hand = graspd.Hand.from_urdf(plates_urdf, n_points=100)
    for radius, expect in ((4.0, True), (0.03, False), (1e-4, True)):
        mesh = tmp_path / f"ball{radius}.stl"
        trimesh.creation.icosphere(1, radius).export(mesh)
        r = cli("synth", "--hand", plates_urdf, "--object", mesh, "--num", "1", "--steps", "1", "--points", "100",
                "--resolution", "16", "--quiet", "--out", tmp_path / "g.json")
        assert r.returncode == 0, r.stderr
        lines = [ln for ln in r.stderr.splitlines() if "times its size" in ln]
        assert len(lines) == int(expect), r.stderr
        obj = graspd.Object.from_mesh(str(mesh), resolution=16)
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            graspd.synthesize(hand, obj, num=1, steps=1, progress=False)
        py = [str(x.message) for x in w if "times its size" in str(x.message)]
        assert len(py) == int(expect)
        if expect:  # the same rule and words on both front ends
            assert lines[0] == "graspd_cli synth: warning: " + py[0]
            assert "--scale" in py[0] and "never rescales" in py[0]


def test_synth_warns_when_the_hand_cannot_close(tmp_path, plates_urdf):
    """A hand whose fingers are fixed (0 degrees of freedom), or whose only joint moves no tip
    toward another, draws one warning on both front ends, in the same words; the plates (a
    slide that closes them) draw none."""
    import warnings

    import trimesh

    fixed = tmp_path / "fixed.urdf"
    fixed.write_text(plates_urdf.read_text().replace("type='prismatic'", "type='fixed'"))
    turning = tmp_path / "turning.urdf"  # the second plate turns about the line joining the two
    turning.write_text(plates_urdf.read_text().replace("type='prismatic'", "type='continuous'")
                       .replace("<axis xyz='1 0 0'/><limit lower='0' upper='0.02'/>", "<axis xyz='1 0 0'/>"))
    mesh = tmp_path / "ball.stl"
    trimesh.creation.icosphere(1, 0.03).export(mesh)
    obj = graspd.Object.from_mesh(str(mesh), resolution=16)
    for urdf, expect in ((fixed, True), (turning, True), (plates_urdf, False)):
        r = cli("synth", "--hand", urdf, "--object", mesh, "--num", "1", "--steps", "1", "--points", "100",
                "--resolution", "16", "--quiet", "--out", tmp_path / "g.json")
        assert r.returncode == 0, r.stderr
        lines = [ln for ln in r.stderr.splitlines() if "no joint that closes it" in ln]
        assert len(lines) == int(expect), (urdf.name, r.stderr)
        hand = graspd.Hand.from_urdf(urdf, n_points=100)
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            graspd.synthesize(hand, obj, num=1, steps=1, progress=False)
        py = [str(x.message) for x in w if "no joint that closes it" in str(x.message)]
        assert len(py) == int(expect), urdf.name
        if expect:
            assert lines[0] == "graspd_cli synth: warning: " + py[0]
            n = hand.num_dofs
            assert f"({n} degree{'' if n == 1 else 's'} of freedom, none" in py[0]


def _plates_on_box(tmp_path, plates_urdf):
    """A grasp file: the two plates 0.3 mm into a 4 cm box on both sides."""
    import trimesh

    trimesh.creation.box(extents=[0.04, 0.04, 0.04]).export(tmp_path / "box.obj")
    off = 0.02 + 0.0025 - 0.0003
    path = tmp_path / "grasps.json"
    graspd.save_grasps(path, {"urdf": str(plates_urdf)}, {"mesh": "box.obj", "scale": 1.0},
                       [graspd.Grasp([off, 0, 0], [0, 0, 0, 1.0], {"slide": 0.06 - 2 * off}, id="squeeze")])
    return path


@pytest.mark.parametrize("flag, values, recorded", [
    ("--hold-hand", ("convex", "mesh"),
     lambda rec, how: rec["hold_params"]["hand_bodies"] == graspd.metrics.HOLD_BODIES[how]
     and rec["params"]["hold_hand"] == how),
    ("--hold-object", ("coacd", "vhacd"),
     lambda rec, how: rec["hold_params"]["object_shape"] == how and rec["params"]["hold_object"] == how)])
def test_cli_eval_hold_options(tmp_path, plates_urdf, flag, values, recorded):
    import json

    path = _plates_on_box(tmp_path, plates_urdf)
    for how in values:
        out = tmp_path / how
        r = cli("eval", path, "--metrics", "hold", flag, how, "-o", out, "-q", "-j", "1")
        assert r.returncode == 0, r.stderr
        (rec,) = json.loads((out / "records.json").read_text())
        assert recorded(rec, how)
    r = cli("eval", path, "--metrics", "hold", flag, "hulls")
    assert r.returncode == 2 and "invalid choice" in r.stderr
