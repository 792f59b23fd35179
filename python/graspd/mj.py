"""The MuJoCo judge (metric "mj_hold"): DexGraspBench's force-closure test (their fc_mocap
evaluator) on a scene built from any graspd.Hand (graspd.mj_scene). docs/evaluation.md, section
"MuJoCo judge", says where we follow them and where we differ.

For each of the six directions -x +x -y +y -z +z: reset to the pre-grasp, move the position
targets pre-grasp -> grasp -> squeeze (10 x 10 steps each), push the object with 10 m/s^2 times
its mass and hold for up to 2 s (10 x 50 steps); a direction passes when the object's centre of
mass moved less than 5 cm and it turned less than 15 degrees. A pre-grasp whose hand penetrates
the object by more than 1 cm fails every direction.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ._capi import GraspdError
from .mj_scene import SCENE_PARAMS, _mj, build_spec, convex_parts, joint_values

#: The protocol (DexGraspBench src/task/eval_func/fc_mocap.py and base.py; the issue's values).
HOLD_PROTOCOL = dict(
    directions=("-x", "+x", "-y", "+y", "-z", "+z"),  # their order (fc_mocap.py)
    interp_outer=10, interp_inner=10,  # steps per stage: pre-grasp -> grasp, grasp -> squeeze
    acceleration=10.0,  # [m/s^2] times the object mass: the force on the object
    hold_outer=10, hold_inner=50,  # 2 s at 0.004 s, checked every 50 steps (their early stop)
    max_translation=0.05, max_rotation_deg=15.0, max_penetration=0.01,
    # Ours (DexGraspBench always runs the full 2 s of a direction that holds): stop a holding
    # direction once the object has settled, i.e. it moved less than settle_translation [m] and
    # turned less than settle_rotation_deg over the last check window (50 steps, 0.2 s) and that
    # drift, kept up over every remaining window, would still leave it inside the thresholds.
    settle_stop=True, settle_translation=1e-5, settle_rotation_deg=0.01,
)

_DIR = {"-x": (-1, 0, 0), "+x": (1, 0, 0), "-y": (0, -1, 0), "+y": (0, 1, 0), "-z": (0, 0, -1), "+z": (0, 0, 1)}


def require():
    """Raise GraspdError (saying what to install) unless mujoco and coacd import."""
    _mj()
    try:
        import coacd  # noqa: F401
    except ImportError:
        raise GraspdError("the MuJoCo judge (metric 'mj_hold') needs the coacd package: "
                          "pip install 'graspd[mujoco]' (or: pip install coacd)", "INVALID_ARGUMENT") from None


class MjJudge:
    """Hand + object compiled once; hold() resets the state for every grasp and direction.

    hand: a graspd.Hand; object_vertices (n, 3) [m], object_faces (m, 3): the object mesh in
    the grasps' frame; hand_meshes: "coacd" or "hull" (graspd.mj_scene.build_spec);
    tip_stiffness [N/m]: the fingertip stiffness of the position gains (None: 120, the one that
    gives DexGraspBench's Allegro gains; docs/evaluation.md#grippers-and-the-gains)."""

    def __init__(self, hand, object_vertices, object_faces, hand_meshes="coacd", tip_stiffness=None):
        mujoco = _mj()
        self.mujoco, self.hand = mujoco, hand
        spec, self.info = build_spec(hand, object_vertices, object_faces, hand_meshes, tip_stiffness)
        self.tip_stiffness = SCENE_PARAMS["tip_stiffness"] if tip_stiffness is None else float(tip_stiffness)
        self.model = m = spec.compile()
        self.data = mujoco.MjData(m)
        self.obj_body = m.body("object").id
        # The object's mass exactly SCENE_PARAMS["object_mass"] (overlapping pieces count twice
        # in MuJoCo's sum): scale mass and inertia together.
        s = SCENE_PARAMS["object_mass"] / m.body_mass[self.obj_body]
        m.body_mass[self.obj_body] *= s
        m.body_inertia[self.obj_body] *= s
        self.obj_qadr = m.jnt_qposadr[m.joint("object_root").id]
        self.root_qadr = m.jnt_qposadr[m.joint("hand_root").id]
        self.joint_qadr = [m.jnt_qposadr[m.joint(f"joint_{i}").id] if j["type"] != "fixed" else -1
                           for i, j in enumerate(hand.joints)]
        self.ctrl_dof = np.array([int(m.actuator(a).name.split("_")[1]) for a in range(m.nu)], dtype=np.int64)
        self.geom_is_object = m.geom_bodyid == self.obj_body
        #: (num_links) body id of each link (MuJoCo numbers bodies depth first, graspd breadth first)
        self.link_body = np.array([m.body(f"link_{i}").id for i in range(hand.num_links)])
        body_link = np.full(m.nbody, -1)
        body_link[self.link_body] = np.arange(hand.num_links)
        self.geom_link = body_link[m.geom_bodyid]  # (ngeom) link index of each hand geom, -1 else

    def set_hand(self, base, q):
        """qpos of the hand root (base (7): position [m] + quaternion x, y, z, w) and every joint."""
        d = self.data
        pos, wxyz = np.asarray(base[:3], dtype=np.float64), np.r_[base[6], base[3:6]]
        wxyz = wxyz / np.linalg.norm(wxyz)
        d.qpos[self.root_qadr:self.root_qadr + 7] = np.r_[pos, wxyz]
        for adr, v in zip(self.joint_qadr, joint_values(self.hand, q)):
            if adr >= 0:
                d.qpos[adr] = v
        d.mocap_pos[0], d.mocap_quat[0] = pos, wxyz

    def reset(self, base, q):
        """Hand at (base, q) with its targets there, the object at rest at its own frame."""
        mj, d = self.mujoco, self.data
        mj.mj_resetData(self.model, d)
        self.set_hand(base, q)
        d.qpos[self.obj_qadr:self.obj_qadr + 7] = [0, 0, 0, 1, 0, 0, 0]
        d.ctrl[:] = np.asarray(q, dtype=np.float64)[self.ctrl_dof]
        mj.mj_forward(self.model, d)

    def _contacts(self):
        """(dist (k,) [m], hand link (k,)) of the hand-object contacts now."""
        d = self.data
        n = d.ncon
        if n == 0:
            return np.zeros(0), np.zeros(0, dtype=np.int64)
        g = np.asarray(d.contact.geom[:n])
        obj = self.geom_is_object[g]
        ho = obj[:, 0] ^ obj[:, 1]
        hand_geom = np.where(obj[:, 0], g[:, 1], g[:, 0])[ho]
        return np.asarray(d.contact.dist[:n])[ho], self.geom_link[hand_geom]

    def _object_state(self):
        """(centre of mass (3) [m], rotation from the reset [deg]) of the object now, both from
        qpos (d.xipos after mj_step is the pose before the step's integration, one step behind)."""
        mj, d, a = self.mujoco, self.data, self.obj_qadr
        com = np.empty(3)
        mj.mju_rotVecQuat(com, self.model.body_ipos[self.obj_body], d.qpos[a + 3:a + 7])
        return d.qpos[a:a + 3] + com, float(np.degrees(2.0 * math.acos(min(1.0, abs(d.qpos[a + 3])))))

    def _drive(self, q1, q2):
        mj, m, d, P = self.mujoco, self.model, self.data, HOLD_PROTOCOL
        c1, c2 = np.asarray(q1)[self.ctrl_dof], np.asarray(q2)[self.ctrl_dof]
        for c in np.linspace(c1, c2, P["interp_outer"] + 1)[1:]:
            d.ctrl[:] = c
            mj.mj_step(m, d, nstep=P["interp_inner"])

    def hold(self, base, q_pre, q_grasp, q_squeeze):
        """The six-direction test of one grasp. base (7): the hand root's pose in the object frame,
        position [m] + quaternion (x, y, z, w); q_pre, q_grasp, q_squeeze (num_dofs,) [rad or m].
        Returns the mj_* record entries (docs/evaluation.md)."""
        mj, m, d, P = self.mujoco, self.model, self.data, HOLD_PROTOCOL
        t0 = time.perf_counter()
        self.reset(base, q_pre)
        dist, _ = self._contacts()
        pen = float(max(0.0, -dist.min())) if len(dist) else 0.0
        out = dict(mj_penetration_mm=1e3 * pen,
                   mj_hold_params=dict(SCENE_PARAMS, **P, hand_meshes=self.info["hand_meshes"],
                                             tip_stiffness=self.tip_stiffness))
        if pen > P["max_penetration"]:
            out.update(mj_hold_passed=0, mj_hold=False, mj_hold_first_failed=P["directions"][0], mj_contacts=0,
                       mj_hold_moved_cm=None, mj_hold_turned_deg=None, mj_hold_by_direction={},
                       mj_hold_rejected="pre-grasp penetration", mj_seconds=time.perf_counter() - t0)
            return out
        force = P["acceleration"] * m.body_mass[self.obj_body]
        # The approach (reset, pre-grasp -> grasp -> squeeze) is the same in every direction (no
        # force yet; MuJoCo is deterministic): run it once and restore its end state, warm start
        # included, for each direction, which gives the figures of six separate runs bit for bit.
        self.reset(base, q_pre)
        c0, _ = self._object_state()
        self._drive(q_pre, q_grasp)
        self._drive(q_grasp, q_squeeze)
        contacts = len(set(self._contacts()[1].tolist()))  # hand links touching after the squeeze
        what = mj.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mj.mj_stateSize(m, what))
        mj.mj_getState(m, d, state, what)
        res = {}
        for name in P["directions"]:
            mj.mj_setState(m, d, state, what)
            d.xfrc_applied[self.obj_body, :3] = force * np.asarray(_DIR[name], dtype=np.float64)
            prev, steps = (c0, 0.0), 0
            for k in range(P["hold_outer"]):
                mj.mj_step(m, d, nstep=P["hold_inner"])
                steps += P["hold_inner"]
                c, turned = self._object_state()
                moved = float(np.linalg.norm(c - c0))
                passed = moved < P["max_translation"] and turned < P["max_rotation_deg"]
                if not passed:
                    break
                drift, dturn = float(np.linalg.norm(c - prev[0])), abs(turned - prev[1])
                left = P["hold_outer"] - 1 - k
                settled = k > 0 and drift < P["settle_translation"] and dturn < P["settle_rotation_deg"]
                if (P["settle_stop"] and settled and moved + left * drift < P["max_translation"]
                        and turned + left * dturn < P["max_rotation_deg"]):
                    break
                prev = (c, turned)
            res[name] = dict(moved_cm=100.0 * moved, turned_deg=turned, passed=bool(passed), hold_steps=steps)
        failed = [n for n in P["directions"] if not res[n]["passed"]]
        npass = len(P["directions"]) - len(failed)
        out.update(mj_hold_passed=npass, mj_hold=npass == len(P["directions"]),
                   mj_hold_first_failed=failed[0] if failed else None, mj_contacts=int(contacts),
                   mj_hold_moved_cm=max(r["moved_cm"] for r in res.values()),
                   mj_hold_turned_deg=max(r["turned_deg"] for r in res.values()),
                   mj_hold_by_direction=res, mj_seconds=time.perf_counter() - t0)
        return out


def _approach_hand(ctx):
    """The hand the rule needs: with contact points (the evaluation loads hands without them),
    as synthesis loads it (Hand.from_urdf's default points); None when it cannot be reloaded."""
    if getattr(ctx, "approach_hand", None) is None:
        from .approach import hand_with_points

        ctx.approach_hand = hand_with_points(ctx.hand)
    return ctx.approach_hand


def _approach_joint_arrays(ctx, grasp, q, base):
    """(q_pre, q_grasp, q_squeeze) (num_dofs each) [rad or m] and where they came from: the
    grasp's own pre-grasp and squeeze poses (Grasp.pregrasp_joint_positions /
    squeeze_joint_positions) when it carries them and the evaluation's `approach` parameter is
    "file", else the rule of graspd.approach_poses (docs/method.md#pre-grasp-and-squeeze) on the
    evaluation's object grid with the parameters pregrasp_open and squeeze; q for all three
    when there is no grid (a mesh the grid refused)."""
    from .approach import ApproachOptions, approach_poses

    P = ctx.params
    pre = getattr(grasp, "pregrasp_joint_positions", None)
    sq = getattr(grasp, "squeeze_joint_positions", None)
    if P.get("approach", "file") == "file" and pre is not None and sq is not None:
        return ctx.hand.q_from_dict(pre, default=q), q, ctx.hand.q_from_dict(sq, default=q), "file"
    hand = _approach_hand(ctx)
    if ctx.grid is None or hand is None:
        return q, q, q, "none"
    a = approach_poses(hand, ctx.grid, base, q, ApproachOptions.of_evaluation(P))
    return a.pregrasp[0], q, a.squeeze[0], "computed"


def mj_hold(ctx, grasp, q, base):
    """The metrics hook: the judge of this evaluation context (built on first use), one grasp."""
    if getattr(ctx, "mj", None) is None:
        ctx.mj = MjJudge(ctx.hand, ctx.obj_mesh.vertices, ctx.obj_mesh.faces,
                         tip_stiffness=ctx.params.get("mj_tip_stiffness"))
    q_pre, q_grasp, q_sq, source = _approach_joint_arrays(ctx, grasp, q, base)
    out = ctx.mj.hold(base, q_pre, q_grasp, q_sq)
    out["mj_approach"] = source
    return out


def prepare_object(vertices, faces):
    """Decompose the object once (cached on disk) before process-pool workers start."""
    require()
    convex_parts(vertices, faces)
