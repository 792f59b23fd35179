"""The MuJoCo judge's scene (graspd.mj): any graspd.Hand and an object mesh as one mujoco.MjSpec.

The hand: one body per link (the link frame is the body frame), hinge / slide joints with the
URDF's limits, mimic joints as joint equalities (polycoef = offset, multiplier), a position
actuator on each driven dof, the root on a free joint welded to a mocap body (DexGraspBench's
src/util/hand_util.py, MjHO._add_hand). Collision geometry from hand.link_shapes: boxes,
cylinders and spheres as MuJoCo primitives; mesh elements as convex meshes (one hull when the
element is convex, else its CoACD decomposition, cached on disk). The object: its CoACD
decomposition on a free joint, 0.1 kg. Everything is in the object frame of the grasps.
"""

from __future__ import annotations

import numpy as np

from ._capi import GraspdError
from .convex import COACD_PARAMS, CONVEX_TOLERANCE, convex_parts  # noqa: F401 (re-exported)

#: DexGraspBench's fc_mocap settings (src/util/hand_util.py) and ours where they give none.
SCENE_PARAMS = dict(
    timestep=0.004, integrator="implicitfast", gravity=False, cone="elliptic", impratio=10.0,
    noslip_iterations=2, friction=(0.6, 0.02), condim=4,
    hand_solref=(0.005, 1.0), hand_solimp=(0.5, 0.99, 1e-4),  # Shadow-hand values on hand geoms
    weld_solimp=(0.9, 0.95, 0.001, 0.5, 2.0),
    object_mass=0.1,  # [kg]
    hand_density=800.0,  # [kg/m^3] DexGraspBench's Allegro MJCF (<geom density="800"/>)
    # Position gains: a revolute joint gets kp = tip_stiffness * L^2 [N m/rad] (L [m]: the
    # farthest point of the links it moves from its axis), a prismatic one kp = tip_stiffness
    # [N/m]: the same force per metre of position error at the fingertip on any hand. 120 N/m
    # gives DexGraspBench's Allegro kp of 2 N m/rad on the flexion joints next to the palm.
    tip_stiffness=120.0,  # [N/m]
    damping_time=0.05,  # [s] joint damping = damping_time * kp (their Allegro: 0.1 / 2)
    # A mimic joint's equality (q_mimic = offset + multiplier q_driver): a time constant of two
    # time steps, the stiffest MuJoCo's refsafe allows (its default 0.02 s let Romeo's coupled
    # fingers lag their driver by 0.3-0.6 rad while closing; docs/evaluation.md#coupled-joints).
    mimic_solref=(0.008, 1.0),
    convex_tolerance=CONVEX_TOLERANCE,  # a mesh element within 1% of its hull's volume is used as its hull
    # [bytes] MuJoCo's arena (constraints and contacts; its own default is sized from the model,
    # 15 MB on Romeo's hand, too small for a penetrating grasp of many CoACD pieces: "Insufficient
    # arena memory", and the step is not taken). Capacity only: results are unchanged below it.
    arena_bytes=128 * 2 ** 20,
    coacd=dict(COACD_PARAMS),  # graspd.convex: the object's and concave hand meshes' pieces
)

def _mj():
    try:
        import mujoco
    except ImportError:
        raise GraspdError("the MuJoCo judge (metric 'mj_hold') needs the mujoco and coacd packages: "
                          "pip install 'graspd[mujoco]' (or: pip install mujoco coacd)", "INVALID_ARGUMENT") from None
    return mujoco


def _quat_wxyz(R):
    """Unit quaternion (w, x, y, z) of a rotation matrix (3, 3)."""
    import mujoco

    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=np.float64).ravel())
    return q


def _motion(joint, value):
    """The joint's own motion (4, 4) at `value` [rad or m] (about / along its axis, child frame)."""
    T = np.eye(4)
    a = np.asarray(joint["axis"], dtype=np.float64)
    if joint["type"] in ("revolute", "continuous"):
        K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        T[:3, :3] = np.eye(3) + np.sin(value) * K + (1 - np.cos(value)) * K @ K
    elif joint["type"] == "prismatic":
        T[:3, 3] = a * value
    return T


def joint_values(hand, q):
    """Every joint's value (len(hand.joints)) at dof values q (num_dofs) [rad or m]: dofs their
    entry of q, mimic joints multiplier * q[driver] + offset, fixed joints 0."""
    q = np.asarray(q, dtype=np.float64)
    out = np.zeros(len(hand.joints))
    for i, j in enumerate(hand.joints):
        if j["type"] == "fixed" or j["dof"] < 0:
            continue
        out[i] = j["multiplier"] * q[j["dof"]] + j["offset"] if j["mimic"] else q[j["dof"]]
    return out


def _origins(hand):
    """Each joint's origin (4, 4): the child link's frame in its parent's at joint value 0, from
    graspd's own forward kinematics (the C library holds the URDF origins)."""
    q0 = np.zeros(hand.num_dofs)
    T = hand.link_poses_batch(np.array([0, 0, 0, 0, 0, 0, 1.0]), q0)
    vals = joint_values(hand, q0)
    return [np.linalg.inv(T[j["parent"]]) @ T[j["child"]] @ np.linalg.inv(_motion(j, vals[i]))
            for i, j in enumerate(hand.joints)]


def _levers(hand, origins):
    """Per joint: the farthest vertex of the links it moves from its origin [m] (at q = 0)."""
    T = hand.link_poses_batch(np.array([0, 0, 0, 0, 0, 0, 1.0]), np.zeros(hand.num_dofs))
    children = {i: [] for i in range(hand.num_links)}
    for i, p in enumerate(hand.link_parents):
        if p >= 0:
            children[p].append(i)
    verts = {i: hand.link_mesh(i)[0] @ T[i, :3, :3].T + T[i, :3, 3] for i in range(hand.num_links)}
    out = []
    for ji, j in enumerate(hand.joints):
        stack, pts = [j["child"]], []
        while stack:
            k = stack.pop()
            pts.append(verts[k])
            stack += children[k]
        pts = np.concatenate(pts) if pts else np.zeros((0, 3))
        o = (T[j["parent"]] @ origins[ji])[:3, 3]
        out.append(float(np.max(np.linalg.norm(pts - o, axis=1))) if len(pts) else 0.0)
    return out


def _set_contact(geom, mujoco, hand):
    p = SCENE_PARAMS
    geom.friction[:2] = p["friction"]
    geom.condim = p["condim"]
    # Hand geoms collide with the object only (contype 1 / conaffinity 2 against 2 / 1):
    # graspd measures self-penetration itself (metric self_penetration).
    geom.contype, geom.conaffinity = (1, 2) if hand else (2, 1)
    if hand:
        geom.solref[:2] = p["hand_solref"]
        geom.solimp[:3] = p["hand_solimp"]
        geom.density = p["hand_density"]


def _add_link_geoms(spec, body, hand, link, mujoco, meshes, name):
    """The link's URDF geometry elements as geoms of `body` (the link frame)."""
    v, f = hand.link_mesh(link)
    for k, s in enumerate(hand.link_shapes(link)):
        pos, quat = s["pose"][:3, 3], _quat_wxyz(s["pose"][:3, :3])
        if s["type"] in ("box", "cylinder", "sphere"):
            g = body.add_geom(name=f"{name}_{k}", pos=pos, quat=quat)
            if s["type"] == "box":
                g.type, g.size = mujoco.mjtGeom.mjGEOM_BOX, np.asarray(s["size"]) / 2
            elif s["type"] == "cylinder":
                g.type, g.size = mujoco.mjtGeom.mjGEOM_CYLINDER, [s["radius"], s["length"] / 2, 0]
            else:
                g.type, g.size = mujoco.mjtGeom.mjGEOM_SPHERE, [s["radius"], 0, 0]
            _set_contact(g, mujoco, True)
            continue
        if s["faces"].stop <= s["faces"].start:
            continue
        # A mesh element: its triangles already in the link frame (scale and pose applied).
        ev, ef = v[s["vertices"]], f[s["faces"]] - s["vertices"].start
        parts = meshes(ev, ef)
        for c, (pv, pf) in enumerate(parts):
            mname = f"{name}_{k}_{c}"
            spec.add_mesh(name=mname, uservert=np.asarray(pv, dtype=np.float64).ravel(),
                          userface=np.asarray(pf, dtype=np.int32).ravel())
            g = body.add_geom(name=f"{name}_{k}_{c}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mname)
            _set_contact(g, mujoco, True)


def object_parts(vertices, faces):
    """The object's convex pieces (convex_parts, cached) and their summed hull volume [m^3]
    (overlaps counted twice, as MuJoCo's mass sum does)."""
    import trimesh

    parts = convex_parts(vertices, faces)
    volume = sum(float(trimesh.Trimesh(pv, pf, process=True).convex_hull.volume) for pv, pf in parts)
    if not volume > 0:
        raise GraspdError("the object's convex decomposition has no volume", "INVALID_MESH")
    return parts, volume


def hand_meshes_fn(hand_meshes):
    """The convex pieces of a link's mesh element: "coacd" (concave elements decomposed, cached)
    or "hull" (each element as its one convex hull, MuJoCo's own treatment of a mesh)."""
    if hand_meshes == "coacd":
        return convex_parts
    if hand_meshes == "hull":
        def hull(v, f):
            import trimesh
            h = trimesh.Trimesh(v, f, process=True).convex_hull
            return [(np.asarray(h.vertices), np.asarray(h.faces))]
        return hull
    raise GraspdError(f"hand_meshes must be 'coacd' or 'hull', got {hand_meshes!r}")


def _tip_stiffness(value):
    v = SCENE_PARAMS["tip_stiffness"] if value is None else value
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise GraspdError(f"mj_tip_stiffness must be a number [N/m], got {value!r}", "INVALID_ARGUMENT") from None
    if not (np.isfinite(v) and v > 0):
        raise GraspdError(f"mj_tip_stiffness must be a positive finite stiffness [N/m], got {value!r}",
                          "INVALID_ARGUMENT")
    return v


def servo_gains(hand, levers, tip):
    """Position gains: (joint_kp (num_joints), dof_kp (num_dofs)). A moving joint's own gain is
    tip * L^2 [N m/rad] (L = levers[joint] [m]), a prismatic one's tip [N/m]; fixed joints 0.
    A dof's servo drives its joint and every joint that mimics it, so its gain is the sum of
    multiplier^2 * joint_kp over them: an error e of the dof is an error multiplier * e at each
    coupled joint, and the servo's restoring energy equals the sum of each joint's with a servo
    of its own. (One joint's gain on a dof that moves Romeo's 12 finger joints closes them 8x
    too weakly and with a 0.4 s lag, docs/evaluation.md#coupled-joints.)"""
    joint_kp = np.zeros(len(hand.joints))
    dof_kp = np.zeros(hand.num_dofs)
    for ji, j in enumerate(hand.joints):
        if j["type"] == "fixed":
            continue
        joint_kp[ji] = tip * (1.0 if j["type"] == "prismatic" else max(levers[ji], 1e-3) ** 2)
        mult = j["multiplier"] if j["mimic"] else 1.0
        dof_kp[j["dof"]] += mult ** 2 * joint_kp[ji]
    return joint_kp, dof_kp


def add_hand(spec, hand, meshes, names="index", tip_stiffness=None):
    """Add the hand to `spec` under its worldbody (the root link's body at the world origin, no
    free joint): one body per link, hinge / slide joints with limits and damping, a position
    actuator per driven dof, joint equalities for mimic joints. meshes: hand_meshes_fn(...).
    names "index": bodies link_<i>, joints joint_<i>, actuators act_<dof> (the judge's);
    "urdf": the URDF's link and joint names, each actuator named after the joint it drives.
    tip_stiffness [N/m]: the position gains' fingertip stiffness (None: SCENE_PARAMS').
    Returns (bodies {link index: MjsBody}, levers (per joint) [m])."""
    mujoco = _mj()
    p = SCENE_PARAMS
    tip = _tip_stiffness(tip_stiffness)
    origins = _origins(hand)
    levers = _levers(hand, origins)
    joint_kp, dof_kp = servo_gains(hand, levers, tip)
    by_child = {j["child"]: (i, j) for i, j in enumerate(hand.joints)}
    if names == "urdf":
        link_name, joint_name = (lambda li: hand.link_names[li]), (lambda ji: hand.joints[ji]["name"])
        act_name = lambda ji, j: j["name"]  # noqa: E731
    elif names == "index":
        link_name, joint_name = (lambda li: f"link_{li}"), (lambda ji: f"joint_{ji}")
        act_name = lambda ji, j: f"act_{j['dof']}"  # noqa: E731
    else:
        raise GraspdError(f"names must be 'index' or 'urdf', got {names!r}")
    bodies = {}
    for li in range(hand.num_links):
        parent = hand.link_parents[li]
        if parent < 0:
            b = spec.worldbody.add_body(name=link_name(li))
        else:
            ji, j = by_child[li]
            b = bodies[parent].add_body(name=link_name(li), pos=origins[ji][:3, 3], quat=_quat_wxyz(origins[ji][:3, :3]))
            if j["type"] != "fixed":
                kind = mujoco.mjtJoint.mjJNT_SLIDE if j["type"] == "prismatic" else mujoco.mjtJoint.mjJNT_HINGE
                jt = b.add_joint(name=joint_name(ji), type=kind, axis=np.asarray(j["axis"], dtype=np.float64))
                if j["type"] != "continuous" and np.isfinite(j["lower"]) and np.isfinite(j["upper"]):
                    jt.limited = mujoco.mjtLimited.mjLIMITED_TRUE
                    jt.range = [j["lower"], j["upper"]]
                else:
                    jt.limited = mujoco.mjtLimited.mjLIMITED_FALSE
                jt.damping[0] = p["damping_time"] * joint_kp[ji]
                if not j["mimic"]:
                    kp = dof_kp[j["dof"]]
                    a = spec.add_actuator(name=act_name(ji, j), target=joint_name(ji),
                                          trntype=mujoco.mjtTrn.mjTRN_JOINT)
                    a.gaintype, a.biastype = mujoco.mjtGain.mjGAIN_FIXED, mujoco.mjtBias.mjBIAS_AFFINE
                    a.gainprm[0] = kp
                    a.biasprm[:3] = [0.0, -kp, 0.0]
        bodies[li] = b
        _add_link_geoms(spec, b, hand, li, mujoco, meshes, f"g{li}")
        if not b.geoms:  # a link with no geometry still needs a mass to move
            b.explicitinertial = True
            b.mass, b.inertia = 1e-3, [1e-8, 1e-8, 1e-8]
    for i, j in enumerate(hand.joints):
        if j["mimic"] and j["type"] != "fixed":
            driver = next(k for k, d in enumerate(hand.joints) if d["dof"] == j["dof"] and not d["mimic"])
            e = spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=joint_name(i), name2=joint_name(driver),
                                  objtype=mujoco.mjtObj.mjOBJ_JOINT)
            e.data[:5] = [j["offset"], j["multiplier"], 0, 0, 0]
            e.solref[:2] = p["mimic_solref"]
    return bodies, levers


def build_spec(hand, object_vertices, object_faces, hand_meshes="coacd", tip_stiffness=None):
    """The MjSpec of hand + object and its bookkeeping (a dict): hand_meshes "coacd" (concave
    link meshes decomposed) or "hull" (each mesh element as its one convex hull, MuJoCo's own
    treatment of a mesh); tip_stiffness [N/m] (None: SCENE_PARAMS'), see add_hand. Bodies: world, mocap, the links (link i is body link_body[i]), object."""
    mujoco = _mj()
    p = SCENE_PARAMS
    spec = mujoco.MjSpec()
    spec.modelname = "graspd_mj"
    spec.compiler.degree = False  # joint ranges in radians (the URDF's units)
    spec.memory = int(p["arena_bytes"])
    o = spec.option
    o.timestep = p["timestep"]
    o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    o.disableflags = int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
    o.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    o.impratio = p["impratio"]
    o.noslip_iterations = p["noslip_iterations"]
    meshes = hand_meshes_fn(hand_meshes)

    spec.worldbody.add_body(name="mocap", mocap=True)
    bodies, levers = add_hand(spec, hand, meshes, names="index", tip_stiffness=tip_stiffness)
    root = next(li for li in range(hand.num_links) if hand.link_parents[li] < 0)
    bodies[root].add_freejoint(name="hand_root")
    # Root welded to the mocap body (identity relative pose; torquescale 1), their solimp.
    w = spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1="mocap", name2="link_0", objtype=mujoco.mjtObj.mjOBJ_BODY)
    w.solimp = list(p["weld_solimp"])
    w.data[:11] = [0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1]

    obj = spec.worldbody.add_body(name="object")
    obj.add_freejoint(name="object_root")
    parts, volume = object_parts(object_vertices, object_faces)
    for c, (pv, pf) in enumerate(parts):
        spec.add_mesh(name=f"object_{c}", uservert=np.asarray(pv, dtype=np.float64).ravel(),
                      userface=np.asarray(pf, dtype=np.int32).ravel())
        g = obj.add_geom(name=f"object_{c}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"object_{c}")
        _set_contact(g, mujoco, False)
        g.density = p["object_mass"] / volume
    info = dict(num_object_parts=len(parts), object_volume=volume, levers=levers, hand_meshes=hand_meshes)
    return spec, info
