"""The shared library exports the C ABI and nothing else."""

import shutil
import subprocess

import pytest

import graspd


@pytest.mark.skipif(shutil.which("nm") is None, reason="needs nm (binutils)")
def test_only_the_c_abi_is_exported():
    out = subprocess.run(["nm", "-D", "--defined-only", str(graspd.library_path)], capture_output=True, text=True,
                         check=True).stdout
    names = [line.split()[-1] for line in out.splitlines() if line.strip()]
    assert len([n for n in names if n.startswith("graspd_")]) >= 40
    others = [n for n in names if not n.startswith("graspd_")]
    assert others == [], others[:10]


def test_version_handshake():
    from graspd import _capi

    assert _capi.lib.graspd_version() == _capi.ABI_VERSION
    assert graspd.__version__ == "0.8.0"
