"""graspd_cli (the bundled C++ binary, through the package's entry point)."""

import subprocess
import sys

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
