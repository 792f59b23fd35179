"""Grasp synthesis (paper sec. 3.4-3.5; docs/method.md): the objective as a step-level API
(:class:`GraspEnergy`) and the full optimiser (:func:`synthesize`), both in the C++ core."""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading
import time
import warnings
from dataclasses import asdict, dataclass, fields

import numpy as np

from . import _capi
from ._arrays import as_array
from ._capi import GraspdError, GraspdWarning, call, lib
from .contact import ContactParams, SimParams, disturbance_set
from .approach import ApproachOptions, approach_poses, approach_record
from .grasps import Grasp


def _term_names():
    names = []
    while (name := lib.graspd_term_name(len(names))) is not None:
        names.append(name.decode())
    return tuple(names)


#: Loss terms, in the order of every terms array (the C++ table, graspd_term_name).
TERMS = _term_names()

#: Object mass [kg] the synthesis simulations assume (docs/method.md#object-mass); held here
#: once for Python (GraspEnergy, synthesize), as SynthArgs holds it for the CLI.
SYNTH_MASS = 2.0


def _disturbance_names():
    names = []
    while (name := lib.graspd_disturbance_name(len(names))) is not None:
        names.append(name.decode())
    return names



#: Initial object velocities (v_com [m/s], w [rad/s]) of the simulations, by name (the C++
#: table, graspd_disturbances): "axes" (default), "axes+spin", "paper", "diagonals".
#: "axes+spin" spins at |w| = 0.0173 m/s / length, length = the object's radius of gyration:
#: set per object by GraspEnergy, None here (disturbance_set("axes+spin", length) gives it).
DISTURBANCES = {name: None if name == "axes+spin" else disturbance_set(name) for name in _disturbance_names()}


@dataclass
class HandFrame:
    """The palm and open pose used to initialise synthesis.

    palm_link: link name; center (3) [m], normal (3), finger (3) in the palm link's frame
    (normal points out of the palm, finger from the palm toward the fingertips);
    open_q (num_dofs) [rad or m]: the open pose.
    """

    palm_link: str
    center: np.ndarray
    normal: np.ndarray
    finger: np.ndarray
    open_q: np.ndarray

    @classmethod
    def default(cls, hand):
        """Derived from the kinematics alone (docs/method.md#initialisation)."""
        return cls._get(hand, None)

    @classmethod
    def from_spec(cls, hand, path):
        """The defaults overridden by a hand-spec XML file (docs/method.md#hand-spec)."""
        return cls._get(hand, path)

    @classmethod
    def _get(cls, hand, path):
        c = _capi.HandFrameC()
        q = np.zeros(hand.num_dofs)
        if path is None:
            call(lib.graspd_hand_frame_default, hand._handle, ctypes.byref(c), q, q.size)
        else:
            call(lib.graspd_hand_frame_from_spec, hand._handle, _capi.encode(path), ctypes.byref(c), q, q.size)
        return cls(hand.link_names[c.palm_link], np.array(c.center[:]), np.array(c.normal[:]),
                   np.array(c.finger[:]), q)

    def _c(self, hand):
        if self.palm_link not in hand.link_names:
            raise GraspdError(f"palm link {self.palm_link!r} is not a link of the hand")
        c = _capi.HandFrameC()
        c.palm_link = hand.link_names.index(self.palm_link)
        for k in range(3):
            c.center[k], c.normal[k], c.finger[k] = float(self.center[k]), float(self.normal[k]), float(self.finger[k])
        return c, as_array(self.open_q, (hand.num_dofs,), "open_q")


#: Roles of a degree of freedom in the inferred hand model (GRASPD_DOF_*), by value.
DOF_ROLES = ("close", "spread", "oppose", "inactive")


@dataclass
class InferredHand:
    """The hand model graspd infers from the URDF alone (docs/method.md#hand-model).

    frame: the palm and open pre-shape (HandFrame.default); closed_q (num_dofs) [rad or m]:
    closing dofs at their closing limit; close_sign (num_dofs): +1 when closing raises the
    joint, -1 when it lowers it, 0 for no closing dof; roles (num_dofs): "close", "spread",
    "oppose" or "inactive" (DOF_ROLES); size [m]: palm centre to the farthest contact point at
    the open pose; gripper: True when the fingers close toward each other (approach along them).
    """

    frame: "HandFrame"
    closed_q: np.ndarray
    close_sign: np.ndarray
    roles: list
    size: float
    gripper: bool

    @classmethod
    def of(cls, hand):
        nd = hand.num_dofs
        sign, role = np.zeros(nd, dtype=np.int32), np.zeros(nd, dtype=np.int32)
        closed = np.zeros(nd)
        size, grip = ctypes.c_double(), ctypes.c_int32()
        call(lib.graspd_hand_inferred, hand._handle, sign, nd, role, nd, closed, nd, ctypes.byref(size),
             ctypes.byref(grip))
        return cls(HandFrame.default(hand), closed, sign, [DOF_ROLES[r] for r in role], float(size.value),
                   bool(grip.value))


def _synth_options_default():
    c = _capi.SynthOptionsC()
    lib.graspd_synth_options_default(ctypes.byref(c))
    return c


_SO = _synth_options_default()  # the defaults, from the library (graspd_synth_options_default)


@dataclass
class SynthOptions:
    """Optimiser settings (paper appendix A.2 and A.7; docs/method.md); the defaults are the
    library's (graspd_synth_options_default)."""

    steps: int = _SO.steps
    c2f_fraction: float = _SO.c2f_fraction  # share of the steps over which r falls to 0
    c2f_margin: float = _SO.c2f_margin  # [m] r0 = initial hand-object distance - margin
    coarse_to_fine: bool = bool(_SO.coarse_to_fine)  # the paper's schedule; off by default (docs/method.md)
    lr_pose: float = _SO.lr_pose  # Adamax learning rate of base pose and joints
    lr_force: float = _SO.lr_force  # Adamax learning rate of the prescribed forces [N]
    lr_multiplier: float = _SO.lr_multiplier  # MDMM multiplier ascent rate
    c_task: float = _SO.c_task  # [m/s]
    c_limit: float = _SO.c_limit  # [rad]
    damping: float = _SO.damping
    w_range: float = _SO.w_range
    w_inter: float = _SO.w_inter
    approach_distance: float = _SO.approach_distance  # [m]; 0: from the hand (docs/method.md#initialisation)
    history_every: int = _SO.history_every
    project_limits: bool = bool(_SO.project_limits)  # clamp joints into their limits after every step
    threads: int = _SO.threads  # OpenMP threads of the call (0: the calling thread's default, set_num_threads)
    candidates: int = _SO.candidates  # candidates started per returned grasp (docs/method.md#candidates)
    candidate_fraction: float = _SO.candidate_fraction  # share of the steps each candidate runs before the choice
    object_points: int = _SO.object_points  # object surface points L_inter keeps out of the links (0: none)
    object_margin: float = _SO.object_margin  # [m] depth inside a link an object point reaches without cost
    finalists: int = _SO.finalists  # screened candidates run to the end; the lowest final task term wins

    def _c(self):
        c = _capi.SynthOptionsC()
        ints = ("steps", "coarse_to_fine", "history_every", "project_limits", "threads", "candidates", "object_points",
                "finalists")
        for f in fields(self):
            v = getattr(self, f.name)
            setattr(c, f.name, int(v) if f.name in ints else float(v))
        return c


def candidate_seed(seed, c):
    """Seed of candidate c of the grasp started from `seed` (c = 0: the seed itself;
    docs/method.md#candidates)."""
    return int(lib.graspd_synth_candidate_seed(int(seed), int(c)))


def object_sim_params(obj, mass=SimParams.mass, **kw):
    """SimParams of `obj` at total `mass` [kg] (SimParams.from_object: the library's
    graspd_sim_params_of_object, as graspd_cli synth uses it); keyword arguments (dt,
    gravity, length) override."""
    return SimParams.from_object(obj, mass=mass, **kw)


def _disturbances(d, length):
    if isinstance(d, str):
        return disturbance_set(d, length)  # an unknown name: GraspdError listing the known ones
    return as_array(d, (None, 6), "disturbances")


class GraspEnergy:
    """The synthesis objective of a hand and an object, for batches of parameter vectors.

    Parameter layout of one grasp (``num_params`` = 7 + num_dofs [+ num_points when relaxed]):
    ``[0:3]`` base position [m] (object frame), ``[3:7]`` base quaternion (x, y, z, w; need
    not be unit), ``[7:7+nd]`` joint positions (``hand.joint_names``), ``[7+nd:]`` the
    prescribed normal-force magnitudes lambda_i >= 0 [N] of the hand's contact points.
    ``layout`` gives these slices. Scales: ``v_ref`` (largest initial speed [m/s]) and
    ``F_ref`` = mass v_ref / dt [N].

    Terms (``TERMS``): task (relaxed task loss / v_ref), phys (physics violation), range,
    limit, inter (self-collision), grasp (the paper's L_grasp / v_ref with real contact
    forces). ``value_and_grad`` returns the terms and the gradient of their weighted sum; the
    coarse-to-fine radius is the ``r`` argument.
    """

    def __init__(self, hand, obj, *, relaxed=True, disturbances="axes", contact: ContactParams | None = None,
                 sim: SimParams | None = None, mass=SYNTH_MASS):
        self.hand, self.obj = hand, obj
        self.relaxed = bool(relaxed)
        self.contact = contact or ContactParams()
        self.sim = sim or object_sim_params(obj, mass=mass)
        self.initial = np.ascontiguousarray(_disturbances(disturbances, self.sim.length), dtype=np.float64)
        s = self._setup()
        n = ctypes.c_int64()
        call(lib.graspd_energy_num_params, hand._handle, ctypes.byref(s), ctypes.byref(n))
        self.num_params = int(n.value)
        v, f = ctypes.c_double(), ctypes.c_double()
        call(lib.graspd_energy_scales, ctypes.byref(s), ctypes.byref(v), ctypes.byref(f))
        self.v_ref, self.F_ref = v.value, f.value
        nd = hand.num_dofs
        self.layout = dict(position=slice(0, 3), quaternion=slice(3, 7), joints=slice(7, 7 + nd))
        if self.relaxed:
            self.layout["forces"] = slice(7 + nd, self.num_params)

    def _setup(self, r=None):
        s = _capi.EnergySetupC()
        c = self.contact
        s.contact = ContactParams(c.k_n, c.k_f, c.mu, c.alpha, c.r if r is None else float(r))._c()
        s.sim = self.sim._c()
        s.num_sims = self.initial.shape[0]
        s.initial = self.initial.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        s.relaxed = int(self.relaxed)
        return s

    def initial_params(self, seeds, frame: HandFrame | None = None, approach_distance=_SO.approach_distance):
        """Parameter vectors (len(seeds), num_params) of the paper's initialisation: joints
        open, palm against a uniformly sampled surface point, random roll (a gripper: the best
        of 4, its jaws across the object's narrow side; docs/method.md#initialisation); lambda = 0."""
        frame = frame or HandFrame.default(self.hand)
        fc, q = frame._c(self.hand)
        seeds = np.ascontiguousarray(np.atleast_1d(seeds), dtype=np.uint64)
        nh = 7 + self.hand.num_dofs
        hp = np.empty((len(seeds), nh))
        call(lib.graspd_synth_initial, self.hand._handle, self.obj._handle, ctypes.byref(fc), q,
             float(approach_distance), len(seeds), seeds, hp, hp.size)
        out = np.zeros((len(seeds), self.num_params))
        out[:, :nh] = hp
        return out

    def value_and_grad(self, params, weights=None, r=None, grasp=False):
        """params (B, num_params) or (num_params,) -> (terms (B, len(TERMS)), total (B),
        grad (B, num_params)).

        weights (len(TERMS), in the order of TERMS) multiply the terms in the total (default:
        task 1, phys 1, range 1e-2, limit 1, inter 1, grasp 0 when relaxed; grasp 1 instead of
        task and phys otherwise); r [m] is the contact level set (None: the contact model's r;
        synthesis adds its coarse-to-fine radius to that); grasp=True computes the grasp term even
        at weight 0."""
        x = np.asarray(params, dtype=np.float64)
        single = x.ndim == 1
        x = as_array(x.reshape(1, -1) if single else x, (None, self.num_params), "params")
        if weights is None:
            w0 = (dict(task=1, phys=1, range=1e-2, limit=1, inter=1, grasp=0) if self.relaxed
                  else dict(task=0, phys=0, range=1e-2, limit=1, inter=1, grasp=1))
            weights = [w0[t] for t in TERMS]
        w = as_array(weights, (len(TERMS),), "weights")
        B = x.shape[0]
        terms = np.empty((B, len(TERMS)))
        grad = np.empty((B, self.num_params))
        s = self._setup(r)
        call(lib.graspd_energy, self.hand._handle, self.obj._handle, ctypes.byref(s), B, x, w, int(bool(grasp)),
             terms, grad)
        total = terms @ w
        return (terms[0], total[0], grad[0]) if single else (terms, total, grad)

    def terms(self, params, r=None):
        """The terms alone (B, len(TERMS)) (grasp included); r as in value_and_grad."""
        x = np.asarray(params, dtype=np.float64)
        single = x.ndim == 1
        x = as_array(x.reshape(1, -1) if single else x, (None, self.num_params), "params")
        terms = np.empty((x.shape[0], len(TERMS)))
        s = self._setup(r)
        call(lib.graspd_energy, self.hand._handle, self.obj._handle, ctypes.byref(s), x.shape[0], x, None, 1, terms,
             None)
        return terms[0] if single else terms


class _Progress:
    """A one-line progress display on a terminal (stderr), silent otherwise; the synthesis's
    progress callback. An exception raised while it runs is kept in ``error`` and cancels the
    synthesis, which then re-raises it. Ctrl-C: while a synthesis runs on the main thread,
    SIGINT (with Python's default handler in place) only records a KeyboardInterrupt in
    ``error`` (see ``cancel_on_sigint``): raised asynchronously it could land in ctypes' own
    code around the callback, which would print and swallow it."""

    def __init__(self, label, enabled):
        self.label, self.t0, self.last = label, time.time(), 0.0
        self.enabled = enabled is True or (enabled is None and sys.stderr.isatty())
        self.error = None

    def __call__(self, done, total, _user=None):
        """The C callback: nonzero cancels (ctypes would print and swallow an exception)."""
        if self.error is not None:
            return 1
        try:
            self.show(done, total)
        except BaseException as e:  # noqa: BLE001 - re-raised by synthesize
            self.error = e
            return 1
        return 0

    @contextlib.contextmanager
    def cancel_on_sigint(self):
        """Turns SIGINT into a cancellation while the block runs (main thread, default handler)."""
        if threading.current_thread() is not threading.main_thread() or \
                signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
            yield
            return

        def on_sigint(_signum, _frame):
            if self.error is None:
                self.error = KeyboardInterrupt()

        old = signal.signal(signal.SIGINT, on_sigint)
        try:
            yield
        finally:
            signal.signal(signal.SIGINT, old)

    def show(self, done, total):
        if self.enabled:
            now = time.time()
            if now - self.last > 0.2 or done >= total:
                self.last = now
                el = now - self.t0
                # An estimate only once 2% is done: the first steps include the set-up.
                left = (f"~{el * (total - done) / done:5.1f} s left" if done >= 0.02 * total and done
                        else "estimating   ")
                sys.stderr.write(f"\r{self.label}: {100.0 * done / max(total, 1):5.1f}%  {el:6.1f} s elapsed, "
                                 f"{left} ")
                if done >= total:
                    sys.stderr.write("\n")
                sys.stderr.flush()


def synthesize(hand, obj, num=10, steps=SynthOptions.steps, seed=0, *, seeds=None, relaxed=True,
               coarse_to_fine=SynthOptions.coarse_to_fine, leaky=True, hand_frame: HandFrame | None = None,
               hand_spec=None, disturbances="axes", mass=SYNTH_MASS, contact: ContactParams | None = None,
               threads=None, progress=None, history_every=SynthOptions.history_every, approach=None, **options):
    """Synthesise `num` grasps of `hand` on `obj` (graspd.Object) in parallel.

    Grasp k starts from seed ``seed + k`` (or ``seeds[k]``); its result depends only on that
    seed. relaxed=False optimises the paper's L_grasp directly (the "basic procedure"),
    leaky=False sets alpha = 0: the ablations; coarse_to_fine=True runs the paper's schedule
    (off by default: measured worse with the Allegro hand, docs/method.md#coarse-to-fine).
    hand_spec: a hand-spec XML file (or hand_frame: a HandFrame) for the palm and open pose.
    disturbances: the name of a set of initial object velocities, one of graspd.DISTURBANCES
    ("axes" (default), "axes+spin", "paper", "diagonals"; docs/method.md#disturbances), or an
    (M, 6) array of them (v_com [m/s], w [rad/s]).
    mass [kg]: object mass the simulations assume (SYNTH_MASS = 2 by default).
    options: SynthOptions fields (lr_pose, ...). approach: graspd.ApproachOptions of the
    pre-grasp and squeeze poses every grasp carries (default ApproachOptions()).
    progress: True/False, or None for a display only on a terminal; an exception raised in
    it (Ctrl-C's KeyboardInterrupt) stops the synthesis and is re-raised. threads: OpenMP
    threads of this call (None: the calling thread's default, graspd.set_num_threads).

    Returns a list of graspd.Grasp (base pose, joint positions by name; extra holds the seed,
    the final loss terms, whether each MDMM constraint was met (``constraints``, see
    constraint_status), and the history every `history_every` steps), which graspd.evaluate
    accepts. A GraspdWarning says how many grasps missed a constraint."""
    o = SynthOptions(steps=int(steps), coarse_to_fine=bool(coarse_to_fine), history_every=int(history_every),
                     threads=0 if threads is None else int(threads))
    for k, v in options.items():
        if not hasattr(o, k):
            raise GraspdError(f"unknown synthesis option {k!r}; known: {[f.name for f in fields(o)]}")
        setattr(o, k, v)
    c = contact or ContactParams()
    if not leaky:
        c = ContactParams(c.k_n, c.k_f, c.mu, 0.0, c.r)
    energy = GraspEnergy(hand, obj, relaxed=relaxed, disturbances=disturbances, contact=c, mass=mass)
    inferred = InferredHand.of(hand)
    if hand_frame is None:
        hand_frame = HandFrame.from_spec(hand, hand_spec) if hand_spec else inferred.frame
    warn_scale(hand, obj, inferred)
    warn_cannot_close(hand, inferred)
    fc, q = hand_frame._c(hand)
    if seeds is None:
        seeds = [int(seed) + k for k in range(int(num))]
    seeds = np.ascontiguousarray(seeds, dtype=np.uint64)
    N = len(seeds)
    params = np.empty((N, energy.num_params))
    terms = np.empty((N, len(TERMS)))
    r0 = np.empty(N)
    H = o.steps // o.history_every if o.history_every > 0 else 0
    nt = len(TERMS)
    history = np.empty((N, H, 1 + nt + 7 + hand.num_dofs)) if H else None
    prog = _Progress(f"synthesising {N} grasps", progress)
    cb = _capi.PROGRESS_FN(prog)
    t0 = time.time()
    try:
        with prog.cancel_on_sigint():
            call(lib.graspd_synthesize, hand._handle, obj._handle, ctypes.byref(fc), q,
                 ctypes.byref(energy._setup()), ctypes.byref(o._c()), N, seeds, params, params.size, terms, r0, history,
                 0 if history is None else history.size, cb, None)
    except GraspdError:
        if prog.error is not None:  # the callback's own exception cancelled it
            raise prog.error from None
        raise
    if prog.error is not None:  # raised in the final report
        raise prog.error
    wall = time.time() - t0
    approach = approach or ApproachOptions()
    app = approach_poses(hand, obj, params[:, :7], params[:, 7:7 + hand.num_dofs], approach)
    out = []
    obj_spec = None
    if isinstance(getattr(obj, "source", None), str):
        obj_spec = {"mesh": os.path.abspath(obj.source), "scale": obj.scale}  # a file resolves relative paths against its folder
    for k in range(N):
        extra = dict(seed=int(seeds[k]), losses={t: float(v) for t, v in zip(TERMS, terms[k])},
                     synthesis=dict(steps=o.steps, relaxed=bool(relaxed), coarse_to_fine=o.coarse_to_fine,
                                    leaky=bool(leaky), disturbances=disturbances if isinstance(disturbances, str)
                                    else "custom", r0=float(r0[k]), c2f_fraction=float(o.c2f_fraction),
                                    wall_s_batch=wall, candidates=o.candidates,
                                    candidate_fraction=o.candidate_fraction, finalists=o.finalists,
                                    object_points=o.object_points,
                                    object_margin=o.object_margin, contact_r=float(c.r)))
        extra["constraints"] = constraint_status(terms[k], relaxed, o.c_task, o.c_limit, energy.v_ref)
        if H:
            extra["history"] = dict(every=o.history_every, terms=list(("step",) + TERMS),
                                    values=history[k, :, :1 + nt].tolist(),
                                    base_pose=history[k, :, 1 + nt:8 + nt].tolist(),
                                    joint_positions=history[k, :, 8 + nt:].tolist())
        extra["approach"] = approach_record(app, k, approach)
        g = Grasp.from_config(hand, params[k, :7], params[k, 7:7 + hand.num_dofs], id=f"seed{int(seeds[k])}",
                              object=obj_spec, extra=extra)
        g.pregrasp_joint_positions = dict(zip(hand.joint_names, app.pregrasp[k].tolist()))
        g.squeeze_joint_positions = dict(zip(hand.joint_names, app.squeeze[k].tolist()))
        out.append(g)
    warn_constraints([g.extra["constraints"] for g in out])
    return out


def constraint_status(terms, relaxed, c_task, c_limit, v_ref):
    """The MDMM constraints of one grasp at its final terms (docs/method.md#optimisation):
    {"task": {term, value, bound, met}, "limit": {...}}. task: the relaxed task term (L_task /
    v_ref), or the grasp term (L_grasp / v_ref) when not relaxed, against C_task / v_ref;
    limit: L_limit (summed joint-limit violation [rad]) against C_limit [rad]. met: value <=
    bound (g = value - bound <= 0), the synthesis's own test (synthesize.cpp, mdmm_weigh).
    terms: (len(TERMS),) final terms; c_task [m/s], c_limit [rad], v_ref [m/s]."""
    task_term = "task" if relaxed else "grasp"
    out = {}
    for name, term, bound in (("task", task_term, c_task / v_ref), ("limit", "limit", c_limit)):
        value = float(terms[TERMS.index(term)])
        out[name] = dict(term=term, value=value, bound=float(bound), met=bool(value - bound <= 0))
    return out


#: What each missed constraint means and what to try (the warning's text; docs/method.md).
_MISSED = {
    "task": ("the object still moves in the synthesis simulations: the grasp may not hold",
             "more steps, a hand-spec (palm frame and open pose), more grasps to choose from, or a looser c_task"),
    "limit": ("joints end beyond their limits", "project_limits=True, or a looser c_limit"),
}


#: An object more than this many times the hand's size across, or less than the second, draws
#: a warning: its mesh is likely in other units than the hand's (graspd_cli synth's rule too).
SCALE_WARN_RATIO = (10.0, 0.02)


def scale_mismatch(hand_size, object_size):
    """The warning for an object of object_size [m] (its mesh's longest extent) and a hand of
    hand_size [m] (InferredHand.size) when their ratio is outside SCALE_WARN_RATIO, else None."""
    if not (hand_size > 0 and object_size > 0):
        return None
    ratio = object_size / hand_size
    big, small = SCALE_WARN_RATIO
    if small <= ratio <= big:
        return None
    return (f"the object is {object_size:.3g} m across and the hand {hand_size:.3g} m ({ratio:.3g} times its size): "
            "is the mesh in other units than metres (millimetres, centimetres)? Give the scale that makes it metres "
            "(--scale, Object.from_mesh(scale=)); graspd never rescales an object by itself")


def warn_scale(hand, obj, inferred=None):
    """GraspdWarning scale_mismatch's message, if any, for this hand (inferred: its
    InferredHand, when already at hand) and object."""
    msg = scale_mismatch((inferred or InferredHand.of(hand)).size, float(np.max(obj.bbox_max - obj.bbox_min)))
    if msg:
        warnings.warn(msg, GraspdWarning, stacklevel=3)


def cannot_close(hand, inferred=None):
    """The warning for a hand none of whose degrees of freedom closes it (InferredHand.roles
    has no "close": no joints, or none that brings a fingertip toward the others), else None;
    inferred: the hand's InferredHand, when already at hand."""
    if "close" in (inferred or InferredHand.of(hand)).roles:
        return None
    n = hand.num_dofs
    return (f"the hand has no joint that closes it ({n} degree{'' if n == 1 else 's'} of freedom, none bringing a "
            "fingertip toward the others): synthesis can only press its rigid links against the object; are its finger "
            "joints fixed in the URDF, or is the base link past the finger joints (a link of a finger, not the palm)?")


def warn_cannot_close(hand, inferred=None):
    """GraspdWarning cannot_close's message, if any."""
    msg = cannot_close(hand, inferred)
    if msg:
        warnings.warn(msg, GraspdWarning, stacklevel=3)


def warn_constraints(statuses):
    """One GraspdWarning naming how many of the grasps missed which constraint (none when all
    met both); statuses: constraint_status of each grasp."""
    n = len(statuses)
    parts = []
    for name, (meaning, remedy) in _MISSED.items():
        missed = [s[name] for s in statuses if not s[name]["met"]]
        if missed:
            best = min(missed, key=lambda c: c["value"] - c["bound"])
            parts.append(f"{name} constraint missed by {len(missed)} of {n} grasps (closest: {best['term']} "
                         f"{best['value']:.3g} against a bound of {best['bound']:.3g}; {meaning}; try {remedy})")
    if parts:
        warnings.warn("; ".join(parts), GraspdWarning, stacklevel=3)
