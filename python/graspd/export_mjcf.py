"""The hand as a MuJoCo MJCF for DexGraspBench (graspd.export): writing one from any
graspd.Hand (the judge's builder, graspd.mj_scene.add_hand, with the URDF's link and joint
names), and reading one, ours or the user's, to turn graspd configurations into MuJoCo qpos
and back (docs/grasp_format.md#export-to-dexgraspbench)."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ._capi import GraspdError
from .mj_scene import _mj, add_hand, hand_meshes_fn, joint_values


def _num(x):
    """Numbers as the shortest text that reads back to the same doubles (MjSpec.to_xml writes 6 digits)."""
    return " ".join(repr(float(v)) for v in np.atleast_1d(x))


def _write_obj(path, v, f):
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in np.asarray(v, dtype=np.float64).tolist()]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in np.asarray(f, dtype=np.int64).tolist()]
    Path(path).write_text("\n".join(lines) + "\n")


def write_hand_mjcf(hand, path, hand_meshes="coacd", model="hand"):
    """Write `hand` (graspd.Hand) as an MJCF file of the hand alone: bodies and joints named as
    the URDF's links and joints, the root link's body at the world origin without a free joint
    (DexGraspBench's MjHO adds one), the judge's joints, actuators, mimic equalities, contact
    parameters and convex link meshes (hand_meshes "coacd" or "hull") as OBJ files in
    <folder of path>/meshes/. Returns the path."""
    mujoco = _mj()
    path = Path(path)
    mesh_dir = path.parent / "meshes"
    mesh_dir.mkdir(parents=True, exist_ok=True)
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    add_hand(spec, hand, hand_meshes_fn(hand_meshes), names="urdf")
    J, G = mujoco.mjtJoint, mujoco.mjtGeom

    root = ET.Element("mujoco", model=model)
    ET.SubElement(root, "compiler", angle="radian", meshdir="meshes")
    if spec.meshes:
        asset = ET.SubElement(root, "asset")
        for m in spec.meshes:
            v = np.asarray(m.uservert, dtype=np.float64).reshape(-1, 3)
            f = np.asarray(m.userface, dtype=np.int64).reshape(-1, 3)
            _write_obj(mesh_dir / f"{m.name}.obj", v, f)
            ET.SubElement(asset, "mesh", name=m.name, file=f"{m.name}.obj")
    world = ET.SubElement(root, "worldbody")

    def body_xml(parent_el, b):
        el = ET.SubElement(parent_el, "body", name=b.name, pos=_num(b.pos), quat=_num(b.quat))
        if b.explicitinertial:
            ET.SubElement(el, "inertial", pos="0 0 0", mass=_num(b.mass), diaginertia=_num(b.inertia))
        for j in b.joints:
            a = dict(name=j.name, type="slide" if j.type == J.mjJNT_SLIDE else "hinge", axis=_num(j.axis),
                     damping=_num(j.damping[0]))
            if j.limited == mujoco.mjtLimited.mjLIMITED_TRUE:
                a.update(limited="true", range=_num(j.range))
            else:
                a["limited"] = "false"
            ET.SubElement(el, "joint", **a)
        for g in b.geoms:
            a = dict(name=g.name, pos=_num(g.pos), quat=_num(g.quat), friction=_num(g.friction), condim=str(g.condim),
                     contype=str(g.contype), conaffinity=str(g.conaffinity), solref=_num(g.solref[:2]),
                     solimp=_num(g.solimp[:3]), density=_num(g.density))
            if g.type == G.mjGEOM_MESH:
                a.update(type="mesh", mesh=g.meshname)
            else:
                n = {G.mjGEOM_BOX: 3, G.mjGEOM_CYLINDER: 2, G.mjGEOM_SPHERE: 1}[g.type]
                a.update(type={3: "box", 2: "cylinder", 1: "sphere"}[n], size=_num(g.size[:n]))
            ET.SubElement(el, "geom", **a)
        for c in b.bodies:
            body_xml(el, c)

    for b in spec.worldbody.bodies:  # the root link's body (add_hand adds nothing else there)
        body_xml(world, b)
    if spec.actuators:
        act = ET.SubElement(root, "actuator")
        for a in spec.actuators:
            ET.SubElement(act, "general", name=a.name, joint=a.target, gaintype="fixed", biastype="affine",
                          gainprm=_num(a.gainprm[:1]), biasprm=_num(a.biasprm[:3]))
    if spec.equalities:
        eq = ET.SubElement(root, "equality")
        for e in spec.equalities:
            ET.SubElement(eq, "joint", joint1=e.name1, joint2=e.name2, polycoef=_num(e.data[:5]),
                          solref=_num(e.solref[:2]))
    ET.indent(root)
    path.write_text(ET.tostring(root, encoding="unicode") + "\n")
    return path


def _qmul(a, b):
    """Quaternion product a b, both (w, x, y, z)."""
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def _rotate(q, v):
    """v (3) rotated by the unit quaternion q (w, x, y, z)."""
    return _qmul(_qmul(q, np.r_[0.0, v]), q * [1, -1, -1, -1])[1:]


class HandMjcf:
    """A hand MJCF read for DexGraspBench's mocap mode, checked against `hand` (graspd.Hand).

    Their MjHO attaches the MJCF's world under a free joint, so a qpos is the pose of the
    MJCF's world frame (position [m] + quaternion w, x, y, z) then one value per MJCF joint in
    the MJCF's order. Every moving URDF joint and the URDF's root link must be in the MJCF by
    name; every MJCF joint must be a hinge or slide joint named after a URDF joint. The root
    link's body frame in the MJCF world at qpos0 (`root_offset`: position + quaternion w, x, y,
    z) is compensated, so the root link sits where graspd's base pose puts it."""

    def __init__(self, path, hand):
        mujoco = _mj()
        self.path, self.hand = os.fspath(path), hand
        try:
            self.model = m = mujoco.MjModel.from_xml_path(self.path)
        except Exception as e:  # noqa: BLE001  (mujoco raises ValueError with the parser's message)
            raise GraspdError(f"cannot load the hand MJCF '{self.path}': {e}", "PARSE") from None
        self.data = mujoco.MjData(m)
        J = mujoco.mjtJoint
        urdf = {j["name"]: i for i, j in enumerate(hand.joints)}
        bad = [m.joint(k).name or f"#{k}" for k in range(m.njnt) if int(m.jnt_type[k]) not in (int(J.mjJNT_HINGE), int(J.mjJNT_SLIDE))]
        if bad:
            raise GraspdError(f"hand MJCF '{self.path}': joint(s) {', '.join(bad)} are free or ball joints; "
                              "DexGraspBench's mocap mode adds the root's free joint itself and needs hinge/slide "
                              "joints only")
        names = [m.joint(k).name for k in range(m.njnt)]
        missing = [j["name"] for j in hand.joints if j["type"] != "fixed" and j["name"] not in names]
        if missing:
            raise GraspdError(f"hand MJCF '{self.path}' has no joint named {', '.join(map(repr, missing))} "
                              "(every moving URDF joint must be an MJCF joint of the same name)")
        extra = [n for n in names if n not in urdf or hand.joints[urdf[n]]["type"] == "fixed"]
        if extra:
            raise GraspdError(f"hand MJCF '{self.path}': joint(s) {', '.join(map(repr, extra))} are not moving "
                              "joints of the URDF, so graspd has no value for them")
        #: the MJCF's joint names in qpos order, and for each the URDF joint index
        self.joint_names = [names[k] for k in np.argsort(m.jnt_qposadr, kind="stable")]
        self.urdf_joint = np.array([urdf[n] for n in self.joint_names], dtype=np.int64)
        self.qpos0 = np.array([m.qpos0[m.jnt_qposadr[m.joint(n).id]] for n in self.joint_names])
        root = next(li for li in range(hand.num_links) if hand.link_parents[li] < 0)
        self.root_name = hand.link_names[root]
        try:
            b = m.body(self.root_name).id
        except KeyError:
            raise GraspdError(f"hand MJCF '{self.path}' has no body named {self.root_name!r} "
                              "(the URDF's root link)") from None
        k = b
        while k > 0:
            if m.body_jntnum[k]:
                raise GraspdError(f"hand MJCF '{self.path}': the root link's body {self.root_name!r} moves on "
                                  f"joint(s) of body {m.body(k).name!r}; it must be fixed to the MJCF's world")
            k = m.body_parentid[k]
        self.root_body = b
        mujoco.mj_kinematics(m, self.data)
        self.root_offset = np.r_[self.data.xpos[b], self.data.xquat[b]].copy()
        #: (body id or -1) per URDF link: the MJCF body of the same name
        self.link_body = np.array([_body_id(m, n) for n in hand.link_names], dtype=np.int64)

    def qpos(self, base, q):
        """DexGraspBench hand qpos (7 + len(joint_names)) of graspd's base (7: position [m] +
        quaternion x, y, z, w, the root link in the object frame) and dof values q (num_dofs)."""
        base = np.asarray(base, dtype=np.float64)
        qb = np.r_[base[6], base[3:6]]
        qb = qb / np.linalg.norm(qb)
        p0, q0 = self.root_offset[:3], self.root_offset[3:]
        qr = _qmul(qb, q0 * [1, -1, -1, -1])  # world frame = root pose * inverse(root offset)
        pr = base[:3] - _rotate(qr, p0)
        return np.r_[pr, qr, joint_values(self.hand, q)[self.urdf_joint] + self.qpos0]

    def base_and_joints(self, qpos):
        """The inverse of qpos(): (base (7): position + quaternion x, y, z, w, {MJCF joint name:
        value [rad or m]})."""
        qpos = np.asarray(qpos, dtype=np.float64)
        qr, p0, q0 = qpos[3:7], self.root_offset[:3], self.root_offset[3:]
        qb = _qmul(qr, q0)
        pb = qpos[:3] + _rotate(qr, p0)
        return np.r_[pb, qb[1:], qb[0]], dict(zip(self.joint_names, (qpos[7:] - self.qpos0).tolist()))

    def link_poses(self, qpos):
        """(num_links, 4, 4) world poses of the MJCF bodies named as the URDF's links at a hand
        qpos (NaN for a link with no body of its name)."""
        mujoco = _mj()
        m, d = self.model, self.data
        qpos = np.asarray(qpos, dtype=np.float64)
        for n, v in zip(self.joint_names, qpos[7:]):
            d.qpos[m.jnt_qposadr[m.joint(n).id]] = v
        mujoco.mj_kinematics(m, d)
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, qpos[3:7] / np.linalg.norm(qpos[3:7]))
        W = np.eye(4)
        W[:3, :3], W[:3, 3] = R.reshape(3, 3), qpos[:3]
        out = np.full((len(self.link_body), 4, 4), np.nan)
        for i, b in enumerate(self.link_body):
            if b >= 0:
                T = np.eye(4)
                T[:3, :3], T[:3, 3] = d.xmat[b].reshape(3, 3), d.xpos[b]
                out[i] = W @ T
        return out

    def link_frame_error(self, base, q):
        """The largest distance [m] between a link's origin in the MJCF posed at qpos(base, q) and
        in graspd's forward kinematics, and the largest rotation difference [rad], over the links
        the MJCF has by name: 0 up to rounding when the MJCF's body frames are the URDF's."""
        T = self.link_poses(self.qpos(base, q))
        G = self.hand.link_poses_batch(np.asarray(base, dtype=np.float64), np.asarray(q, dtype=np.float64))
        ok = self.link_body >= 0
        dp = np.linalg.norm(T[ok, :3, 3] - G[ok, :3, 3], axis=1)
        # the angle between two rotations from their Frobenius distance, 2 sqrt(2) sin(angle / 2)
        fro = np.linalg.norm(T[ok, :3, :3] - G[ok, :3, :3], axis=(1, 2))
        return float(dp.max()), float((2 * np.arcsin(np.clip(fro / (2 * np.sqrt(2)), 0, 1))).max())


def _body_id(m, name):
    try:
        return m.body(name).id
    except KeyError:
        return -1
