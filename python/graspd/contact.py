"""Contact forces between hand points and an object (paper eqs. 3-6), and wrenches."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _capi
from ._arrays import as_array
from ._capi import call, lib


@dataclass
class ContactParams:
    """Contact model parameters (defaults from the paper, appendix A.4).

    k_n: normal stiffness [N/m]; k_f: friction stiffness [N s/m]; mu: Coulomb
    friction coefficient; alpha: leaky-gradient factor in [0, 1] (share of the
    normal-force gradient passed through contacts not touching); r: level-set
    offset of the coarse-to-fine smoothing [m] (the surface is phi = r).
    """

    k_n: float = 1e6
    k_f: float = 1e8
    mu: float = 0.8
    alpha: float = 0.1
    r: float = 0.0

    def _c(self):
        return _capi.ContactParamsC(float(self.k_n), float(self.k_f), float(self.mu), float(self.alpha), float(self.r))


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
