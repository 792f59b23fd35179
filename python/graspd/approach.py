"""Pre-grasp and squeeze poses: how a position-controlled hand closes onto the object
(docs/method.md#pre-grasp-and-squeeze). The rule lives in the C core
(graspd_grasp_approach); synthesis, the CLI and the judges all use it."""

from __future__ import annotations

import ctypes
from dataclasses import asdict, dataclass

import numpy as np

from . import _capi
from ._arrays import as_array
from ._capi import call, lib


def _defaults():
    c = _capi.ApproachOptionsC()
    lib.graspd_approach_options_default(ctypes.byref(c))
    return c


_D = _defaults()


@dataclass
class ApproachOptions:
    """The rule of graspd_grasp_approach (docs/method.md#pre-grasp-and-squeeze). A closing dof's
    way: from the grasp to its opening limit; a finger: the closing dofs moving a common link.
    open_min: smallest share of its way a finger opens for the pre-grasp; open_step: the shares
    tried (open_min, open_min + step, ..., 1) until none of the finger's contact points is
    inside the object (signed distance >= clearance [m]); squeeze: share of the way every
    closing dof moves past the grasp the other way (clamped into the limits); squeeze_travel
    [m]: a finger whose contact points that squeeze moves less than this far closes instead
    toward its closing limits until they travel it (or reach them); 0 turns that off, and so
    does squeeze 0 (no squeeze at all)."""

    open_min: float = _D.open_min
    open_step: float = _D.open_step
    clearance: float = _D.clearance
    squeeze: float = _D.squeeze
    squeeze_travel: float = _D.squeeze_travel

    def _c(self):
        return _capi.ApproachOptionsC(float(self.open_min), float(self.open_step), float(self.clearance),
                                      float(self.squeeze), float(self.squeeze_travel))

    def as_dict(self):
        return asdict(self)

    @classmethod
    def of_evaluation(cls, params):
        """The rule's options an evaluation's parameters name (graspd.metrics.DEFAULTS:
        pregrasp_open, squeeze, squeeze_travel)."""
        return cls(open_min=params["pregrasp_open"], squeeze=params["squeeze"], squeeze_travel=params["squeeze_travel"])


@dataclass
class Approach:
    """pregrasp, squeeze (B, num_dofs) [rad or m]; open_fraction (B): the largest share a finger
    opened; depth (B, 2) [m]: the deepest finger contact point inside the object at the
    pre-grasp and at the grasp (SDF grid values)."""

    pregrasp: np.ndarray
    squeeze: np.ndarray
    open_fraction: np.ndarray
    depth: np.ndarray


def approach_poses(hand, obj, base, q, options: ApproachOptions | None = None) -> Approach:
    """Pre-grasp and squeeze of B grasps of `hand` on `obj` (graspd.Object): base (B, 7) or (7,)
    root poses in the object frame (position [m], quaternion x, y, z, w), q (B, num_dofs) or
    (num_dofs,)."""
    base = np.atleast_2d(np.asarray(base, dtype=np.float64))
    B, nd = base.shape[0], hand.num_dofs
    base = as_array(base, (B, 7), "base")
    q = np.asarray(q, dtype=np.float64)
    q = as_array(q[None] if q.ndim == 1 else q, (B, nd), "q")
    pre, sq = np.empty((B, nd)), np.empty((B, nd))
    frac, depth = np.empty(B), np.empty((B, 2))
    opts = (options or ApproachOptions())._c()
    call(lib.graspd_grasp_approach, hand._handle, obj._handle, ctypes.byref(opts), B, base, q, pre, pre.size,
         sq, sq.size, frac, depth)
    return Approach(pre, sq, frac, depth)


def hand_with_points(hand):
    """`hand` when it has contact points, else the same hand loaded again from its URDF with the
    default points (the rule needs them; evaluation loads hands without); None when the hand
    was not loaded from a file (Hand.spec is None)."""
    if hand.num_points > 0:
        return hand
    if getattr(hand, "spec", None) is None:
        return None
    from .hand import Hand

    kw = dict(hand.spec)
    kw.pop("n_points", None)
    return Hand.from_urdf(**kw)


def approach_record(a: Approach, k: int, options: ApproachOptions | None = None) -> dict:
    """The `approach` field synthesis writes for grasp k (docs/grasp_format.md)."""
    o = options or ApproachOptions()
    return dict(open_fraction=float(a.open_fraction[k]), depth_pregrasp_m=float(a.depth[k, 0]),
                depth_grasp_m=float(a.depth[k, 1]), open_min=float(o.open_min), open_step=float(o.open_step),
                clearance=float(o.clearance), squeeze=float(o.squeeze), squeeze_travel=float(o.squeeze_travel))
