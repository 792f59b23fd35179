"""Hands from URDF: kinematics, contact points, contact forces, self-collision."""

from __future__ import annotations

import ctypes
import os

import numpy as np

from ._arrays import as_array, batch, per_config
from ._capi import GEOMETRY_VALUES, JOINT_TYPE_VALUES, SHAPE_TYPE_VALUES, GraspdError, HandOptions, JointInfo, \
    LinkShapeC, call, capacity, encode, lib
from .assets import default_package_dirs
from .contact import PAPER_INITIAL_VELOCITIES, ContactParams, SimParams
from .object import _check_object

JOINT_TYPES = {v: k for k, v in JOINT_TYPE_VALUES.items()}  #: graspd_joint_type value -> name


class Hand:
    """A hand (any URDF, or a subtree of one) with surface contact points.

    A configuration is a base pose and joint values ``q``. The base pose is the pose
    of the hand's root link (``base_link``, or the URDF's root) in the object frame:
    position (3) [m] + quaternion (x, y, z, w). The quaternion need not be unit (it
    is normalised inside; gradients are with respect to the given values).
    ``q`` holds the values of :attr:`joint_names` [rad or m]; mimic joints follow.
    """

    def __init__(self, handle, urdf=None):
        self._handle = handle
        self.urdf = urdf
        self.spec = None
        nl, nd, nj, np_ = (ctypes.c_int64() for _ in range(4))
        call(lib.graspd_hand_get_sizes, handle, ctypes.byref(nl), ctypes.byref(nd), ctypes.byref(nj),
             ctypes.byref(np_))
        self.num_links, self.num_dofs, self.num_points = nl.value, nd.value, np_.value
        self.name = lib.graspd_hand_name(handle).decode()
        #: link names, root first, parents before children
        self.link_names = [lib.graspd_hand_link_name(handle, i).decode() for i in range(self.num_links)]
        parents = []
        for i in range(self.num_links):
            p = ctypes.c_int64()
            call(lib.graspd_hand_link_parent, handle, i, ctypes.byref(p))
            parents.append(p.value)
        self.link_parents = np.array(parents)  #: parent link index (-1 for the root)
        #: movable, non-mimic joints in URDF order (the entries of q)
        self.joint_names = [lib.graspd_hand_dof_name(handle, j).decode() for j in range(self.num_dofs)]
        lo, up = np.empty(self.num_dofs), np.empty(self.num_dofs)
        call(lib.graspd_hand_dof_limits, handle, lo, capacity(lo), up, capacity(up))
        self.lower, self.upper = lo, up  #: joint limits [rad or m] (+-inf for continuous joints)
        self.joints = []  #: every joint of the hand, as dicts
        for i in range(nj.value):
            ji = JointInfo()
            call(lib.graspd_hand_joint_info, handle, i, ctypes.byref(ji))
            self.joints.append(dict(name=ji.name.decode(), type=JOINT_TYPES[ji.type], child=int(ji.child_link),
                                    parent=int(ji.parent_link), dof=int(ji.dof), multiplier=ji.multiplier,
                                    offset=ji.offset, mimic=bool(ji.is_mimic), axis=np.array(ji.axis),
                                    lower=ji.lower, upper=ji.upper))
        pts, nrm = np.empty((self.num_points, 3)), np.empty((self.num_points, 3))
        links = np.empty(self.num_points, dtype=np.int32)
        call(lib.graspd_hand_contact_points, handle, pts, capacity(pts), nrm, capacity(nrm), links, capacity(links))
        self.contact_points = pts  #: (n, 3) [m] in link frames
        self.contact_normals = nrm  #: (n, 3) outward unit normals in link frames
        self.contact_links = links  #: (n,) link index of each point
        npairs = ctypes.c_int64()
        call(lib.graspd_hand_collision_pairs, handle, ctypes.byref(npairs), None, 0)
        pairs = np.empty((npairs.value, 2), dtype=np.int32)
        if npairs.value:
            call(lib.graspd_hand_collision_pairs, handle, ctypes.byref(npairs), pairs, capacity(pairs))
        self.collision_pairs = pairs  #: (m, 2): points of link a tested against the SDF of link b
        call(lib.graspd_hand_self_collision_link_pairs, handle, ctypes.byref(npairs), None, 0)
        upairs = np.empty((npairs.value, 2), dtype=np.int32)
        if npairs.value:
            call(lib.graspd_hand_self_collision_link_pairs, handle, ctypes.byref(npairs), upairs, capacity(upairs))
        #: the self-collision pairs as (link_a, link_b) names, each unordered pair once (a before b
        #: in link order; also with n_points=0); docs/kinematics.md gives the rule that picks them
        self.self_collision_pairs = [(self.link_names[a], self.link_names[b]) for a, b in upairs.tolist()]

    def __del__(self):
        h = getattr(self, "_handle", None)
        if h:
            lib.graspd_hand_destroy(h)
            self._handle = None

    def __repr__(self):
        return f"Hand({self.name!r}, {self.num_links} links, {self.num_dofs} dofs, {self.num_points} points)"

    # ---- construction ---------------------------------------------------
    @staticmethod
    def _pairs_string(pairs, what):
        """[(a, b), ...] of link names -> the C ABI's "a,b;c,d"."""
        items = []
        for pr in pairs or []:
            if isinstance(pr, str) or len(pr) != 2:
                raise GraspdError(f"{what}: expected (link_a, link_b) name pairs, got {pr!r}")
            for n in pr:
                if not isinstance(n, str) or not n.strip() or any(c in n for c in ",;\n"):
                    raise GraspdError(f"{what}: a link name must be a non-empty string without ',', ';' or a "
                                      f"newline, got {n!r}")
            items.append(f"{pr[0]},{pr[1]}")
        return ";".join(items) if items else None

    @staticmethod
    def _options(base_link, geometry, n_points, seed, package_dirs, link_sdf_resolution, extra_collision_pairs=None,
                 remove_collision_pairs=None, self_collision_margin=2e-3):
        if geometry not in GEOMETRY_VALUES:
            raise GraspdError(f"geometry must be 'collision' or 'visual', got {geometry!r}")
        dirs = [os.fspath(d) for d in (package_dirs or [])] + default_package_dirs()
        opts = HandOptions()
        lib.graspd_hand_options_default(ctypes.byref(opts))
        opts.base_link = encode(base_link)
        opts.geometry = GEOMETRY_VALUES[geometry]
        opts.n_points = int(n_points)
        opts.seed = int(seed)
        opts.package_dirs = encode(os.pathsep.join(dirs)) if dirs else None
        opts.link_sdf_resolution = int(link_sdf_resolution)
        opts.extra_collision_pairs = encode(Hand._pairs_string(extra_collision_pairs, "extra_collision_pairs"))
        opts.remove_collision_pairs = encode(Hand._pairs_string(remove_collision_pairs, "remove_collision_pairs"))
        opts.self_collision_margin = float(self_collision_margin)
        return opts

    @classmethod
    def from_urdf(cls, path, base_link=None, geometry="collision", n_points=3000, seed=0, package_dirs=None,
                  link_sdf_resolution=24, extra_collision_pairs=None, remove_collision_pairs=None,
                  self_collision_margin=2e-3):
        """Load a hand from a URDF file.

        base_link: take the subtree below this link (cut a hand out of a robot).
        geometry: "collision" or "visual" link geometry for contact points, link SDFs and
        the evaluation's bodies; with "collision", a link that has no <collision> element
        uses its <visual> ones (a link with both uses its collision elements).
        n_points: surface contact points over all links (area-weighted, even spread,
        deterministic for ``seed``). package_dirs: folders for package:// URIs, in
        addition to ROS_PACKAGE_PATH and installed description packages
        (example-robot-data). Relative mesh paths resolve against the URDF's folder.
        extra_collision_pairs / remove_collision_pairs: [(link_a, link_b), ...] link names whose
        self-collision is always / never checked, whatever the pruning rule says (an unknown
        name raises GraspdError). self_collision_margin [m]: self-collision acts on points
        closer than this to another link (docs/kinematics.md).
        """
        opts = cls._options(base_link, geometry, n_points, seed, package_dirs, link_sdf_resolution,
                            extra_collision_pairs, remove_collision_pairs, self_collision_margin)
        handle = ctypes.c_void_p()
        call(lib.graspd_hand_create_from_urdf, encode(os.fspath(path)), ctypes.byref(opts), ctypes.byref(handle))
        hand = cls(handle, urdf=os.fspath(path))
        #: how to load this hand again (used by process pools)
        hand.spec = dict(path=os.fspath(path), base_link=base_link, geometry=geometry, n_points=int(n_points),
                         seed=int(seed), package_dirs=[os.fspath(d) for d in (package_dirs or [])],
                         link_sdf_resolution=int(link_sdf_resolution),
                         extra_collision_pairs=[tuple(pr) for pr in (extra_collision_pairs or [])],
                         remove_collision_pairs=[tuple(pr) for pr in (remove_collision_pairs or [])],
                         self_collision_margin=float(self_collision_margin))
        return hand

    def file_entry(self):
        """The grasp file's "hand" entry (docs/grasp_format.md) that loads this hand again as it
        was loaded: urdf, base_link, geometry, package_dirs, the self-collision pair edits and
        margin. Only for a hand loaded from a file (from_urdf)."""
        if self.spec is None:
            raise GraspdError("this hand was not loaded from a URDF file (Hand.from_urdf): a grasp file "
                              "cannot name it; write the URDF to a file and load it from there")
        s = self.spec
        out = dict(urdf=os.path.abspath(s["path"]), base_link=s["base_link"], geometry=s["geometry"])
        if s["package_dirs"]:
            out["package_dirs"] = [os.path.abspath(d) for d in s["package_dirs"]]
        for k in ("extra_collision_pairs", "remove_collision_pairs"):
            if s[k]:
                out[k] = [list(pr) for pr in s[k]]
        out["self_collision_margin"] = s["self_collision_margin"]
        return out

    @classmethod
    def from_urdf_string(cls, xml: str, base_dir=None, base_link=None, geometry="collision", n_points=3000, seed=0,
                         package_dirs=None, link_sdf_resolution=24, extra_collision_pairs=None,
                         remove_collision_pairs=None, self_collision_margin=2e-3):
        """Load a hand from URDF text; relative mesh paths resolve against base_dir. The other
        arguments are from_urdf's."""
        opts = cls._options(base_link, geometry, n_points, seed, package_dirs, link_sdf_resolution,
                            extra_collision_pairs, remove_collision_pairs, self_collision_margin)
        handle = ctypes.c_void_p()
        call(lib.graspd_hand_create_from_urdf_string, xml.encode(), encode(base_dir), ctypes.byref(opts),
             ctypes.byref(handle))
        return cls(handle)

    # ---- configuration helpers ------------------------------------------
    def _config(self, base_pose, q):
        base, single = batch(base_pose, 7, "base_pose")
        B = base.shape[0]
        if self.num_dofs == 0:
            qq = None
        else:
            if q is None:
                raise GraspdError(f"q: expected {self.num_dofs} joint values, got None")
            qq = np.asarray(q, dtype=np.float64)
            if qq.ndim == 1 and single:
                qq = qq[None]
            qq = as_array(qq, (B, self.num_dofs), "q")
        return base, qq, B, single

    def neutral(self):
        """Joint values (num_dofs,) at the middle of each range, 0 for a joint with an unbounded
        side (the library's rest pose, graspd_hand_neutral: the range loss is centred there)."""
        q = np.empty(self.num_dofs)
        call(lib.graspd_hand_neutral, self._handle, q if self.num_dofs else None, capacity(q))
        return q

    def q_from_dict(self, values: dict, default=None):
        """q from {joint name: value}; unknown names raise, missing ones take `default` (neutral)."""
        q = self.neutral() if default is None else np.array(default, dtype=np.float64)
        index = {n: i for i, n in enumerate(self.joint_names)}
        for k, v in values.items():
            if k not in index:
                mimic = [j["name"] for j in self.joints if j["mimic"]]
                hint = " (it is a mimic joint, driven by another)" if k in mimic else ""
                raise GraspdError(f"unknown joint {k!r}{hint}; the hand's joints are {self.joint_names}")
            q[index[k]] = float(v)
        return q

    # ---- kinematics -----------------------------------------------------
    def link_poses(self, base_pose, q):
        """{link name: 4x4 transform (link frame -> object frame)} for one configuration."""
        T = self.link_poses_batch(base_pose, q)
        if T.ndim == 4:
            raise GraspdError("link_poses takes one configuration; use link_poses_batch for several")
        return {n: T[i] for i, n in enumerate(self.link_names)}

    def link_poses_batch(self, base_pose, q):
        """Link transforms (B, num_links, 4, 4) (or (num_links, 4, 4) for one configuration)."""
        base, qq, B, single = self._config(base_pose, q)
        out = np.empty((B, self.num_links, 4, 4))
        call(lib.graspd_hand_link_poses, self._handle, B, base, qq, out, capacity(out))
        return out[0] if single else out

    def link_poses_adj(self, base_pose, q, adj_poses):
        """Adjoint of link_poses_batch: (adj_base, adj_q) from dL/dposes (B, nl, 4, 4)."""
        base, qq, B, single = self._config(base_pose, q)
        g = per_config(adj_poses, B, (self.num_links, 4, 4), "adj_poses")
        ab, aq = np.zeros((B, 7)), np.zeros((B, self.num_dofs))
        call(lib.graspd_hand_link_poses_adj, self._handle, B, base, qq, ab, aq if self.num_dofs else None, g)
        return (ab[0], aq[0]) if single else (ab, aq)

    def points_world(self, base_pose, q, normals=False):
        """Contact points in the object frame (n, 3) [m] (or (B, n, 3)); with normals."""
        base, qq, B, single = self._config(base_pose, q)
        pts = np.empty((B, self.num_points, 3))
        nrm = np.empty((B, self.num_points, 3)) if normals else None
        call(lib.graspd_hand_points_world, self._handle, B, base, qq, pts, capacity(pts), nrm, capacity(nrm))
        if single:
            return (pts[0], nrm[0]) if normals else pts[0]
        return (pts, nrm) if normals else pts

    def points_world_adj(self, base_pose, q, adj_points, adj_normals=None):
        """Adjoint of points_world: (adj_base, adj_q) from dL/dpoints (and dL/dnormals)."""
        base, qq, B, single = self._config(base_pose, q)
        gp = per_config(adj_points, B, (self.num_points, 3), "adj_points")
        gn = per_config(adj_normals, B, (self.num_points, 3), "adj_normals")
        ab, aq = np.zeros((B, 7)), np.zeros((B, self.num_dofs))
        call(lib.graspd_hand_points_world_adj, self._handle, B, base, qq, ab, aq if self.num_dofs else None, gp, gn)
        return (ab[0], aq[0]) if single else (ab, aq)

    def link_mesh(self, link):
        """(vertices (nv, 3) [m], faces (nf, 3)) of a link's geometry in its own frame."""
        i = self.link_names.index(link) if isinstance(link, str) else int(link)
        nv, nf = ctypes.c_int64(0), ctypes.c_int64(0)
        call(lib.graspd_hand_link_mesh, self._handle, i, None, ctypes.byref(nv), None, ctypes.byref(nf))
        v, f = np.empty((nv.value, 3)), np.empty((nf.value, 3), dtype=np.int32)
        call(lib.graspd_hand_link_mesh, self._handle, i, v, ctypes.byref(nv), f, ctypes.byref(nf))
        return v, f

    def link_shapes(self, link):
        """The URDF geometry elements behind link_mesh(link), in URDF order: a list of dicts with
        type ("box", "cylinder", "sphere" or "mesh"), size (3, box edges [m]), radius [m],
        length [m] (cylinder, along its frame's z), scale (3, mesh), pose (4 x 4, the geometry
        frame in the link frame), and faces / vertices (slices of link_mesh(link)'s arrays)."""
        i = self.link_names.index(link) if isinstance(link, str) else int(link)
        n = ctypes.c_int64(0)
        call(lib.graspd_hand_link_shapes, self._handle, i, None, ctypes.byref(n))
        arr = (LinkShapeC * max(n.value, 1))()
        call(lib.graspd_hand_link_shapes, self._handle, i, arr, ctypes.byref(n))
        kinds = tuple(sorted(SHAPE_TYPE_VALUES, key=SHAPE_TYPE_VALUES.get))
        if any(not 0 <= s.type < len(kinds) for s in arr[:n.value]):
            raise GraspdError("the library reports a link shape type this package does not know", "INTERNAL")
        return [dict(type=kinds[s.type], size=np.array(s.size[:]), radius=s.radius, length=s.length,
                     scale=np.array(s.scale[:]), pose=np.array(s.pose[:]).reshape(4, 4),
                     faces=slice(s.face_begin, s.face_end), vertices=slice(s.vertex_begin, s.vertex_end))
                for s in arr[:n.value]]

    def mesh(self, base_pose, q):
        """All links at a configuration as one trimesh.Trimesh in the object frame."""
        import trimesh

        T = self.link_poses_batch(base_pose, q)
        if T.ndim == 4:
            raise GraspdError("mesh takes one configuration")
        parts = []
        for i in range(self.num_links):
            v, f = self.link_mesh(i)
            if len(f):
                parts.append(trimesh.Trimesh(v @ T[i, :3, :3].T + T[i, :3, 3], f, process=False))
        return trimesh.util.concatenate(parts)

    # ---- contact --------------------------------------------------------
    def contact(self, obj, base_pose, q, twist=None, params: ContactParams | None = None):
        """Forces of the hand on the object (paper eqs. 3-6) for one or B configurations.

        twist (6,) or (B, 6): the object's linear [m/s] and angular [rad/s] velocity
        about its origin, the hand static. Returns dict with forces (n, 3) [N],
        wrench (6,) [N, N m] about the object origin and phi (n,) [m] (distance - r)."""
        _check_object(obj)
        params = params or ContactParams()
        base, qq, B, single = self._config(base_pose, q)
        tw = per_config(twist, B, (6,), "twist")
        f = np.empty((B, self.num_points, 3))
        w = np.empty((B, 6))
        phi = np.empty((B, self.num_points))
        call(lib.graspd_hand_contact, self._handle, obj._handle, params._c(), B, base, qq, tw, f, capacity(f), w, phi,
             capacity(phi))
        if single:
            return dict(forces=f[0], wrench=w[0], phi=phi[0])
        return dict(forces=f, wrench=w, phi=phi)

    def contact_adj(self, obj, base_pose, q, adj_forces=None, adj_wrench=None, twist=None,
                    params: ContactParams | None = None):
        """Gradient of L with respect to (base_pose, q) given dL/dforces and/or dL/dwrench.

        Returns (adj_base (7,) or (B, 7), adj_q (nd,) or (B, nd), forces). The normal
        force uses the leaky gradient (params.alpha)."""
        _check_object(obj)
        params = params or ContactParams()
        base, qq, B, single = self._config(base_pose, q)
        tw = per_config(twist, B, (6,), "twist")
        gf = per_config(adj_forces, B, (self.num_points, 3), "adj_forces")
        gw = per_config(adj_wrench, B, (6,), "adj_wrench")
        ab, aq = np.zeros((B, 7)), np.zeros((B, self.num_dofs))
        f = np.empty((B, self.num_points, 3))
        call(lib.graspd_hand_contact_adj, self._handle, obj._handle, params._c(), B, base, qq, tw, ab,
             aq if self.num_dofs else None, gf, gw, f, capacity(f))
        return (ab[0], aq[0], f[0]) if single else (ab, aq, f)

    def grasp_metric(self, obj, base_pose, q, sim: SimParams, initial=PAPER_INITIAL_VELOCITIES,
                     params: ContactParams | None = None, per_sim=False):
        """The paper's simulation metric L_grasp (sec. 3.4): mean final object speed over the
        simulations started from `initial` (M, 6) object velocities (v_com, w). Returns a float
        (or (B,)), with per-simulation speeds (M,) or (B, M) if per_sim."""
        _check_object(obj)
        params = params or ContactParams()
        base, qq, B, single = self._config(base_pose, q)
        init = as_array(initial, (None, 6), "initial")
        L = np.empty(B)
        ps = np.empty((B, init.shape[0]))
        call(lib.graspd_grasp_metric, self._handle, obj._handle, params._c(), sim._c(), init.shape[0], init, B, base,
             qq, L, ps)
        if single:
            return (float(L[0]), ps[0]) if per_sim else float(L[0])
        return (L, ps) if per_sim else L

    def grasp_metric_adj(self, obj, base_pose, q, sim: SimParams, initial=PAPER_INITIAL_VELOCITIES,
                         params: ContactParams | None = None, adj_L=1.0):
        """Gradient of adj_L * L_grasp: (adj_base, adj_q) (leaky normal forces)."""
        _check_object(obj)
        params = params or ContactParams()
        base, qq, B, single = self._config(base_pose, q)
        init = as_array(initial, (None, 6), "initial")
        aL = as_array(np.broadcast_to(np.asarray(adj_L, dtype=np.float64), (B,)), (B,), "adj_L")
        ab, aq = np.zeros((B, 7)), np.zeros((B, self.num_dofs))
        call(lib.graspd_grasp_metric_adj, self._handle, obj._handle, params._c(), sim._c(), init.shape[0], init, B,
             base, qq, ab, aq if self.num_dofs else None, aL)
        return (ab[0], aq[0]) if single else (ab, aq)

    def self_collision(self, base_pose, q, k_n=1e6):
        """Self-collision energy sum (k_n min(phi_b, 0))^2 / 2 over non-neighbour link pairs."""
        base, qq, B, single = self._config(base_pose, q)
        e = np.empty(B)
        call(lib.graspd_hand_self_collision, self._handle, float(k_n), B, base, qq, e)
        return float(e[0]) if single else e

    def self_collision_adj(self, base_pose, q, k_n=1e6, adj_energy=1.0):
        """Gradient of adj_energy * self_collision: (adj_base, adj_q)."""
        base, qq, B, single = self._config(base_pose, q)
        ae = as_array(np.broadcast_to(np.asarray(adj_energy, dtype=np.float64), (B,)), (B,), "adj_energy")
        ab, aq = np.zeros((B, 7)), np.zeros((B, self.num_dofs))
        call(lib.graspd_hand_self_collision_adj, self._handle, float(k_n), B, base, qq, ab,
             aq if self.num_dofs else None, ae)
        return (ab[0], aq[0]) if single else (ab, aq)
