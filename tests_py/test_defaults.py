"""The Python option classes take their defaults from the library: SynthOptions, ContactParams
and SimParams equal graspd_synth_options_default / graspd_contact_params_default /
graspd_sim_params_default field by field, and round-trip into the C structs unchanged."""

import ctypes
import inspect
from dataclasses import fields

import numpy as np

import graspd
from graspd import _capi
from graspd._capi import lib


def _c_default(struct, fill):
    c = struct()
    fill(ctypes.byref(c))
    return c


def _values(c):
    return {name: (list(v) if isinstance(v, ctypes.Array) else v) for name, v in
            ((name, getattr(c, name)) for name, _ in c._fields_)}


def test_synth_options_defaults_are_the_libraries():
    want = _values(_c_default(_capi.SynthOptionsC, lib.graspd_synth_options_default))
    o = graspd.SynthOptions()
    assert [f.name for f in fields(o)] == list(want)
    for name, v in want.items():
        assert getattr(o, name) == v, name
    assert _values(o._c()) == want
    # a sample of the values, so a library left at zero would fail
    assert o.steps == 7000 and o.lr_pose == 3e-3 and o.project_limits is True and o.coarse_to_fine is False


def test_contact_params_defaults_are_the_libraries():
    want = _values(_c_default(_capi.ContactParamsC, lib.graspd_contact_params_default))
    p = graspd.ContactParams()
    assert [f.name for f in fields(p)] == list(want)
    for name, v in want.items():
        assert getattr(p, name) == v, name
    assert _values(p._c()) == want
    assert (p.k_n, p.k_f, p.mu, p.alpha, p.r) == (1e6, 1e8, 0.8, 0.1, 0.0)


def test_sim_params_defaults_are_the_libraries():
    want = _values(_c_default(_capi.SimParamsC, lib.graspd_sim_params_default))
    s = graspd.SimParams()
    assert [f.name for f in fields(s)] == list(want)
    for name, v in want.items():
        assert np.array_equal(np.ravel(getattr(s, name)), np.ravel(v)), name
    assert _values(s._c()) == want
    assert s.mass == 0.1 and s.dt == 1e-5 and np.array_equal(s.inertia, 1e-4 * np.eye(3))


def test_synth_mass_is_one_fact():
    mass = graspd.synth.SYNTH_MASS
    assert inspect.signature(graspd.GraspEnergy).parameters["mass"].default is mass
    assert inspect.signature(graspd.synthesize).parameters["mass"].default is mass
    assert mass == 2.0


def test_cli_synth_help_prints_the_libraries_defaults():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "graspd", "synth", "--help"], capture_output=True, text=True,
                         check=True).stdout
    o, c = graspd.SynthOptions(), graspd.ContactParams()
    for flag, v in (("--steps K", o.steps), ("--alpha A", c.alpha), ("--lr-pose X", o.lr_pose),
                    ("--lr-force X", o.lr_force), ("--mass M", graspd.synth.SYNTH_MASS)):
        line = next(s for s in out.splitlines() if s.lstrip().startswith(flag))
        assert line.endswith(f"({v:g})"), line
    line = next(s for s in out.splitlines() if s.lstrip().startswith("--disturbances D"))
    assert line.endswith(f"({next(iter(graspd.DISTURBANCES))})"), line
