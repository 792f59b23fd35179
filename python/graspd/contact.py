"""Contact forces between hand points and an object (paper eqs. 3-6), and wrenches."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from . import _capi
from ._arrays import as_array
from ._capi import call, lib


def _c_default(struct, fill):
    c = struct()
    fill(ctypes.byref(c))
    return c


# The defaults, from the library (graspd_contact_params_default, graspd_sim_params_default).
_CP = _c_default(_capi.ContactParamsC, lib.graspd_contact_params_default)
_SP = _c_default(_capi.SimParamsC, lib.graspd_sim_params_default)


@dataclass
class ContactParams:
    """Contact model parameters (the library's defaults, graspd_contact_params_default: the
    paper's, appendix A.4).

    k_n: normal stiffness [N/m]; k_f: friction stiffness [N s/m]; mu: Coulomb
    friction coefficient; alpha: leaky-gradient factor in [0, 1] (share of the
    normal-force gradient passed through contacts not touching); r: level-set
    offset of the coarse-to-fine smoothing [m] (the surface is phi = r).
    """

    k_n: float = _CP.k_n
    k_f: float = _CP.k_f
    mu: float = _CP.mu
    alpha: float = _CP.alpha
    r: float = _CP.r

    def _c(self):
        return _capi.ContactParamsC(float(self.k_n), float(self.k_f), float(self.mu), float(self.alpha), float(self.r))


def disturbance_set(name, length=1.0):
    """The named set of initial object velocities (M, 6): rows (v_com [m/s], w [rad/s]), at
    rest first, from the C++ table (graspd_disturbances; docs/method.md#disturbances).
    length [m], the object's radius of gyration, scales the spins of "axes+spin" only."""
    n = ctypes.c_int64(0)
    call(lib.graspd_disturbances, _capi.encode(name), float(length), None, ctypes.byref(n))
    out = np.empty((n.value, 6))
    call(lib.graspd_disturbances, _capi.encode(name), float(length), out, ctypes.byref(n))
    return out


#: The paper's initial object velocities (v_com [m/s], w [rad/s]) for the simulation metric:
#: at rest and +-0.01 (1, 1, 1) m/s (the "paper" set of the C++ table).
PAPER_INITIAL_VELOCITIES = disturbance_set("paper")


@dataclass
class SimParams:
    """Object dynamics of the simulation metric: one semi-implicit Euler step of dt [s] for an
    object of `mass` [kg], centre of mass `com` (3) [m] and `inertia` (3, 3) [kg m^2] about it,
    under the contact forces and the external acceleration `gravity` (3) [m/s^2]. The final
    speed is sqrt(|v|^2 + length^2 |w|^2) (`length` [m]). SimParams.from_object fills the
    mass properties from the object's mesh. The defaults are the library's
    (graspd_sim_params_default)."""

    dt: float = _SP.dt
    mass: float = _SP.mass
    com: tuple = tuple(_SP.com)
    inertia: tuple = tuple(tuple(_SP.inertia[3 * i:3 * i + 3]) for i in range(3))
    gravity: tuple = tuple(_SP.gravity)
    length: float = _SP.length

    @classmethod
    def from_object(cls, obj, density=None, mass=_SP.mass, **kw):
        """The dynamics of obj as a uniform solid of total `mass` [kg] (or, with `density`
        [kg/m^3], of the mass its mesh encloses at that density): the mesh's mass properties
        scaled to the mass, or a solid box of its bounds (com at the box centre) where the
        mesh encloses no volume or there is none (a loaded grid); `length` is the radius of
        gyration. The library computes them (graspd_sim_params_of_object); keyword arguments
        (dt, gravity, length) override."""
        if density is not None:
            mass = obj.mass_properties(density)["mass"]  # refuses a mesh without volume
        c = _capi.SimParamsC()
        lib.graspd_sim_params_default(ctypes.byref(c))
        call(lib.graspd_sim_params_of_object, obj._handle, float(mass), ctypes.byref(c), None)
        params = dict(mass=c.mass, com=tuple(c.com), inertia=tuple(tuple(c.inertia[3 * i:3 * i + 3]) for i in range(3)),
                      length=c.length)
        params.update(kw)
        return cls(**params)

    def _c(self):
        from ._capi import SimParamsC

        c = SimParamsC()
        c.dt, c.mass, c.length = float(self.dt), float(self.mass), float(self.length)
        for i, v in enumerate(np.asarray(self.com, dtype=float)):
            c.com[i] = v
        for i, v in enumerate(np.asarray(self.inertia, dtype=float).ravel()):
            c.inertia[i] = v
        for i, v in enumerate(np.asarray(self.gravity, dtype=float)):
            c.gravity[i] = v
        return c


def contact_forces(obj, points, velocities=None, params: ContactParams | None = None):
    """Force on the object from each hand point.

    points (n, 3) [m] in the object frame; velocities (n, 3) [m/s] of the object
    relative to the hand at each point (None = zero). Returns (forces (n, 3) [N],
    phi (n,) [m], the signed distance minus r).
    """
    params = params or ContactParams()
    p = as_array(points, (None, 3), "points")
    v = None if velocities is None else as_array(velocities, (p.shape[0], 3), "velocities")
    f = np.empty_like(p)
    phi = np.empty(p.shape[0])
    call(lib.graspd_contact_forces, obj._handle, params._c(), p, v, p.shape[0], f, phi)
    return f, phi


def contact_forces_adj(obj, points, adj_forces, velocities=None, params: ContactParams | None = None):
    """Adjoint of contact_forces (leaky in the normal force): returns
    (adj_points (n, 3), adj_velocities (n, 3)) for the incoming adj_forces (n, 3)."""
    params = params or ContactParams()
    p = as_array(points, (None, 3), "points")
    v = None if velocities is None else as_array(velocities, (p.shape[0], 3), "velocities")
    g = as_array(adj_forces, (p.shape[0], 3), "adj_forces")
    ap = np.zeros_like(p)
    av = np.zeros_like(p)
    call(lib.graspd_contact_forces_adj, obj._handle, params._c(), p, v, p.shape[0], ap, av, g)
    return ap, av


def wrench(points, forces, center=(0.0, 0.0, 0.0)):
    """Net wrench (6,) about `center` [m]: (sum f [N], sum (x - c) x f [N m])."""
    p = as_array(points, (None, 3), "points")
    f = as_array(forces, (p.shape[0], 3), "forces")
    c = as_array(center, (3,), "center")
    out = np.empty(6)
    call(lib.graspd_wrench, p, f, p.shape[0], c, out)
    return out


def wrench_adj(points, forces, adj_wrench, center=(0.0, 0.0, 0.0)):
    """Adjoint of wrench: returns (adj_points (n, 3), adj_forces (n, 3))."""
    p = as_array(points, (None, 3), "points")
    f = as_array(forces, (p.shape[0], 3), "forces")
    c = as_array(center, (3,), "center")
    g = as_array(adj_wrench, (6,), "adj_wrench")
    ap = np.zeros_like(p)
    af = np.zeros_like(p)
    call(lib.graspd_wrench_adj, p, f, p.shape[0], c, ap, af, g)
    return ap, af
