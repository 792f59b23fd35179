"""Simulation metrics in PyBullet: simulation displacement (ObMan/GANHand protocol) and
the 6-direction hold test. SD uses a fresh DIRECT client per call; the hold test a HoldWorld
per hand and object (one client, every direction in fresh bodies; docs/evaluation.md)."""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import tempfile
import weakref
from pathlib import Path

import numpy as np

from ._capi import GraspdError
from .convex import HOLD_OBJECT_COACD, hold_object_decomposition

#: Simulation displacement parameters (issue 2 / the paper's appendix A.8).
SD_PARAMS = dict(object_mass=1.0, gravity=9.8, time_step=1.0 / 240.0, steps=35, solver_iterations=150,
                 lateral_friction=1.2, hand_restitution=0.0, object_restitution=0.5,
                 vhacd_resolution=1000, vhacd_concavity=0.001, vhacd_max_vertices=64)
#: Hold test parameters: 0.1 kg object, 9.8 m/s^2 along each axis direction for 1 s; the hand
#: as one static body per URDF geometry element (spheres exact, the rest triangle meshes),
#: contacts by separating-axis clipping (docs/evaluation.md).
HOLD_PARAMS = dict(object_mass=0.1, acceleration=9.8, duration=1.0, max_translation=0.02,
                   max_rotation_deg=15.0, hand_bodies="one per link geometry element", contact="SAT")
#: The hold test's object shape (HoldWorld object_shape, the evaluation's hold_object): "vhacd"
#: the SD protocol's V-HACD hulls (the default), "coacd" its CoACD pieces
#: (graspd.convex.HOLD_OBJECT_COACD; docs/evaluation.md, "The object's shape in the hold test").
HOLD_OBJECT_SHAPES = ("vhacd", "coacd")

#: Hand triangles a reused client may hold before a new one is started (_World.place).
LEAKED_TRIANGLES_BUDGET = 2_000_000

#: The hold test's early stop for a direction that has settled (_Settle, docs/evaluation.md);
#: steps of 1/240 s, speeds in m/s and deg/s.
EARLY_STOP = dict(min_steps=60, window=40, speed=2e-3, spin=1.0, factor=2.0, slack_m=1e-3, slack_deg=1.0)

DIRECTIONS = {"-z": (0, 0, -1), "+z": (0, 0, 1), "-x": (-1, 0, 0), "+x": (1, 0, 0), "-y": (0, -1, 0), "+y": (0, 1, 0)}


@contextlib.contextmanager
def _quiet_stdout():
    """V-HACD prints progress from C: silence file descriptor 1 while it runs."""
    try:
        fd = os.dup(1)
    except OSError:
        yield
        return
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(fd, 1)
            os.close(fd)


def _cache_dir() -> Path:
    d = Path(os.environ.get("GRASPD_CACHE", Path.home() / ".cache" / "graspd")) / "vhacd"
    d.mkdir(parents=True, exist_ok=True)
    return d


def vhacd_decomposition(vertices, faces) -> str:
    """Path of the V-HACD convex decomposition of a mesh (cached on disk by content)."""
    import pybullet as p
    import trimesh

    v = np.ascontiguousarray(vertices, dtype=np.float64)
    f = np.ascontiguousarray(faces, dtype=np.int64)
    key = hashlib.sha1(v.tobytes() + f.tobytes() + repr(sorted(
        (k, SD_PARAMS[k]) for k in ("vhacd_resolution", "vhacd_concavity", "vhacd_max_vertices"))).encode()).hexdigest()
    out = _cache_dir() / f"{key}.obj"
    if out.exists() and out.stat().st_size > 0:
        return str(out)
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "in.obj")
        trimesh.Trimesh(v, f, process=False).export(src)
        cid = p.connect(p.DIRECT)
        if cid < 0:
            raise GraspdError("PyBullet could not start a DIRECT client", "INTERNAL")
        try:
            dst = os.path.join(tmp, "out.obj")
            with _quiet_stdout():
                p.vhacd(src, dst, os.path.join(tmp, "log.txt"), resolution=SD_PARAMS["vhacd_resolution"],
                        concavity=SD_PARAMS["vhacd_concavity"], maxNumVerticesPerCH=SD_PARAMS["vhacd_max_vertices"],
                        physicsClientId=cid)
        finally:
            p.disconnect(cid)
        if not os.path.exists(dst) or os.path.getsize(dst) == 0:
            raise GraspdError("V-HACD produced no convex decomposition of the object mesh", "INTERNAL")
        tmp_out = str(out) + f".{os.getpid()}.tmp"  # atomic publish: pool workers may race
        shutil.copyfile(dst, tmp_out)
        os.replace(tmp_out, out)
    return str(out)


def check_hold_object(object_shape, name="the hold test's object shape"):
    """object_shape when it is one of HOLD_OBJECT_SHAPES, else a GraspdError naming it as `name`."""
    if object_shape not in HOLD_OBJECT_SHAPES:
        raise GraspdError(f"{name} must be one of {list(HOLD_OBJECT_SHAPES)}, not {object_shape!r}",
                          "INVALID_ARGUMENT")
    return object_shape


def hold_object_shape(vertices, faces, object_shape="vhacd") -> str:
    """Path of the hold test's object shape, an OBJ of convex pieces (cached on disk): "vhacd"
    (vhacd_decomposition, SD's shape) or "coacd" (graspd.convex.hold_object_decomposition);
    anything else is a GraspdError (check_hold_object)."""
    if check_hold_object(object_shape) == "coacd":
        return hold_object_decomposition(vertices, faces)
    return vhacd_decomposition(vertices, faces)


#: PyBullet's limits on one mesh given as arrays (B3_MAX_NUM_VERTICES, B3_MAX_NUM_INDICES;
#: measured: one vertex or index more and createCollisionShape fails).
MAX_MESH_VERTICES, MAX_MESH_INDICES = 131072, 524288


def _fit_mesh(vertices, faces, name):
    """vertices (n, 3) [m], faces (m, 3) as PyBullet takes them. A mesh over PyBullet's limits
    (an STL link: three vertices per triangle) has its duplicate vertices merged, which changes
    no triangle; one still over them is refused with a GraspdError naming it. Meshes within the
    limits pass unchanged."""
    v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.ascontiguousarray(faces, dtype=np.int32).reshape(-1, 3)
    if len(v) <= MAX_MESH_VERTICES and f.size <= MAX_MESH_INDICES:
        return v, f
    v, inverse = np.unique(v, axis=0, return_inverse=True)
    f = np.ascontiguousarray(inverse.reshape(-1)[f], dtype=np.int32)
    if len(v) > MAX_MESH_VERTICES or f.size > MAX_MESH_INDICES:
        raise GraspdError(
            f"{name} has {len(v)} distinct vertices and {len(f)} triangles; PyBullet takes at most "
            f"{MAX_MESH_VERTICES} vertices and {MAX_MESH_INDICES // 3} triangles per mesh: simplify that "
            "link's mesh (or give the URDF a coarser collision mesh) to evaluate it in PyBullet", "INVALID_MESH")
    return v, f


class _World:
    """A PyBullet DIRECT client with static hand bodies and the dynamic object.

    hand_parts: the static hand bodies, each {"mesh": (vertices (n, 3) [m], faces (m, 3))} (a
    concave triangle mesh), {"convex": vertices (n, 3) [m]} (their convex hull) or
    {"sphere": (centre (3) [m], radius [m])}, in the object frame, with an optional "name" for
    error messages.
    sat: separating-axis contact clipping (PyBullet's enableSAT, the object's hulls with their
    polyhedral features), which gives a face contact its full set of points at once instead
    of one new point per step.
    fresh_runs: every run in bodies made for it (place), not a restored state.
    solver_iterations: numSolverIterations (None: SD_PARAMS').
    The client and the object's collision shape (its V-HACD hulls, with their polyhedral
    features) are made once; place() puts another grasp's hand in the same world."""

    def __init__(self, hand_parts, object_vhacd, com, mass, sat=False, fresh_runs=False, solver_iterations=None):
        self.vhacd, self.sat, self.cid, self.connections = object_vhacd, sat, None, 0
        self.solver_iterations = int(solver_iterations or SD_PARAMS["solver_iterations"])
        self.fresh_runs = fresh_runs
        self.com, self.mass = np.asarray(com, dtype=np.float64), float(mass)
        try:
            self._connect()
            if hand_parts is not None:
                self.place(hand_parts)
        except Exception:
            self.close()
            raise

    def _connect(self):
        """A new client with the parameters and the object's collision shape (no bodies)."""
        import pybullet as p

        self.close()
        self.p = p
        self.cid = p.connect(p.DIRECT)
        if self.cid < 0:
            self.cid = None
            raise GraspdError("PyBullet could not start a DIRECT client", "INTERNAL")
        self._finalizer = weakref.finalize(self, _disconnect, p, self.cid)
        self.connections += 1
        self.hand, self.obj, self.state, self.leaked_triangles = [], None, None, 0
        c = self.cid
        p.setPhysicsEngineParameter(fixedTimeStep=SD_PARAMS["time_step"],
                                    numSolverIterations=self.solver_iterations,
                                    enableSAT=int(self.sat), physicsClientId=c)
        self.object_shape = p.createCollisionShape(p.GEOM_MESH, fileName=self.vhacd,
                                                   flags=p.URDF_INITIALIZE_SAT_FEATURES if self.sat else 0,
                                                   physicsClientId=c)
        if self.object_shape < 0:
            raise GraspdError("PyBullet could not load the object's convex decomposition", "INTERNAL")

    def place(self, hand_parts):
        """Replace the hand by hand_parts (as in the constructor): their collision shapes, and
        bodies of them and of the object at rest at its start. With fresh_runs, every run
        removes the bodies and creates them again (the hand's, then the object's: a fresh
        world's order), which drops their broadphase pairs and contact manifolds: no contact,
        warm start or velocity of an earlier grasp or direction is left. Otherwise the runs
        restore the state saved here (the SD protocol's way, kept as it was)."""
        p = self.p
        if self.state is not None:
            p.removeState(self.state, physicsClientId=self.cid)
            self.state = None
        self._remove_bodies()
        # PyBullet keeps a collision shape once a body used it (removeCollisionShape refuses):
        # past a budget of such triangles, a new client (identical results: runs in a reused
        # client equal a fresh one's bit for bit, docs/evaluation.md).
        if self.leaked_triangles > LEAKED_TRIANGLES_BUDGET:
            self._connect()
        c, self.parts = self.cid, []
        for part in hand_parts:
            where = [0.0, 0.0, 0.0]
            if "sphere" in part:
                centre, radius = part["sphere"]
                hs = p.createCollisionShape(p.GEOM_SPHERE, radius=float(radius), physicsClientId=c)
                where = np.asarray(centre, dtype=np.float64).tolist()
            elif "convex" in part:  # PyBullet's hull of the points, with its polyhedral features for SAT
                hv = np.ascontiguousarray(part["convex"], dtype=np.float64).reshape(-1, 3)
                self.leaked_triangles += 2 * len(hv)  # a hull of n points has at most 2n - 4 faces
                hs = p.createCollisionShape(p.GEOM_MESH, vertices=hv.tolist(),
                                            flags=p.URDF_INITIALIZE_SAT_FEATURES if self.sat else 0,
                                            physicsClientId=c)
            else:
                hv, hf = _fit_mesh(part["mesh"][0], part["mesh"][1], part.get("name", "a hand mesh"))
                self.leaked_triangles += len(hf)
                try:
                    hs = p.createCollisionShape(p.GEOM_MESH, vertices=hv.tolist(), indices=hf.ravel().tolist(),
                                                flags=p.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=c)
                except p.error as e:
                    raise GraspdError(f"PyBullet could not take {part.get('name', 'a hand mesh')} "
                                      f"({len(hv)} vertices, {len(hf)} triangles): {e}", "INTERNAL") from None
            if hs < 0:
                raise GraspdError("PyBullet could not create the hand's collision shapes", "INTERNAL")
            self.parts.append((hs, where))
        if not self.fresh_runs:
            self._create_bodies()
            self.state = p.saveState(physicsClientId=c)

    def _remove_bodies(self):
        for body in self.hand + ([self.obj] if self.obj is not None else []):
            self.p.removeBody(body, physicsClientId=self.cid)
        self.hand, self.obj = [], None

    def _create_bodies(self):
        p, c = self.p, self.cid
        self._remove_bodies()
        self.hand = [p.createMultiBody(baseMass=0, baseCollisionShapeIndex=hs, basePosition=where, physicsClientId=c)
                     for hs, where in self.parts]
        self.obj = p.createMultiBody(baseMass=self.mass, baseCollisionShapeIndex=self.object_shape,
                                     baseInertialFramePosition=self.com.tolist(), physicsClientId=c)
        for h in self.hand:
            p.changeDynamics(h, -1, lateralFriction=SD_PARAMS["lateral_friction"],
                             restitution=SD_PARAMS["hand_restitution"], physicsClientId=c)
        p.changeDynamics(self.obj, -1, lateralFriction=SD_PARAMS["lateral_friction"],
                         restitution=SD_PARAMS["object_restitution"], physicsClientId=c)

    def _pose_change(self):
        pos, orn = self.p.getBasePositionAndOrientation(self.obj, physicsClientId=self.cid)
        # The base frame sits at the centre of mass: its displacement is the COM's.
        moved = float(np.linalg.norm(np.asarray(pos) - self.com))
        turned = float(np.degrees(2.0 * np.arccos(min(1.0, abs(orn[3])))))
        return moved, turned

    def run(self, acceleration, steps, stop_when=None):
        """Reset, apply `acceleration` (3) [m/s^2] as gravity, step; return (moved [m], turned [deg]).

        stop_when(moved, turned) -> True ends the run early (checked every 10 steps), for
        tests whose outcome is then decided."""
        return self._run(acceleration, steps, stop_when)[:2]

    def _run(self, acceleration, steps, stop_when=None, settle=None):
        """run(), plus the steps taken and why it stopped ("left", "settled", "duration").
        settle: a _Settle, or None to run to the end unless stop_when."""
        p, c = self.p, self.cid
        if self.fresh_runs:
            self._create_bodies()
        else:
            p.restoreState(self.state, physicsClientId=c)
        p.setGravity(*acceleration, physicsClientId=c)
        for k in range(steps):
            p.stepSimulation(physicsClientId=c)
            if k % 10 == 9 and (stop_when is not None or settle is not None):
                moved, turned = self._pose_change()
                if stop_when is not None and stop_when(moved, turned):
                    return moved, turned, k + 1, "left"
                if settle is not None and settle.done(self, k + 1, steps, moved, turned):
                    return moved, turned, k + 1, "settled"
        return (*self._pose_change(), steps, "duration")

    def close(self):
        if self.cid is not None:
            self._finalizer()
            self.cid = None


def _disconnect(p, cid):
    try:
        p.disconnect(cid)
    except p.error:  # already gone (interpreter shutdown)
        pass


class _Settle:
    """The hold test's 'settled' early stop (docs/evaluation.md), checked with the 'left' test
    every 10 steps: a direction ends as passed once, at least min_steps in, the object's speed
    is under speed [m/s] and spin under spin [deg/s], and the drift of the last window steps,
    extrapolated linearly over the steps left and doubled (factor), plus a slack, keeps the
    object inside both bounds: moved + factor d (left / window) + slack_m < max_translation,
    and the same for the rotation."""

    def __init__(self, max_translation, max_rotation_deg, **rule):
        self.max_t, self.max_r, self.rule = max_translation, max_rotation_deg, rule
        self.history = {}  # step -> (position (3), quaternion xyzw (4))

    def done(self, world, k, steps, moved, turned):
        r, p, c = self.rule, world.p, world.cid
        pos, orn = p.getBasePositionAndOrientation(world.obj, physicsClientId=c)
        self.history[k] = (np.asarray(pos), np.asarray(orn))
        then = self.history.get(k - r["window"])
        if k < r["min_steps"] or then is None:
            return False
        v, w = p.getBaseVelocity(world.obj, physicsClientId=c)
        if np.linalg.norm(v) >= r["speed"] or np.degrees(np.linalg.norm(w)) >= r["spin"]:
            return False
        drift = float(np.linalg.norm(self.history[k][0] - then[0]))
        spun = float(np.degrees(2.0 * np.arccos(min(1.0, abs(float(np.dot(self.history[k][1], then[1])))))))
        ahead = r["factor"] * (steps - k) / r["window"]
        return (moved + ahead * drift + r["slack_m"] < self.max_t
                and turned + ahead * spun + r["slack_deg"] < self.max_r)


class HoldWorld:
    """The hold test's world for one hand and one object, made once and reused for every
    grasp and direction: the PyBullet client and the object's collision shape (its convex
    pieces with their polyhedral features, loaded once); each grasp gets its hand bodies (one
    per geometry element, in the object frame, as _World.place) and a new object body.

    object_vertices (n, 3) [m], object_faces (m, 3): the object mesh (object frame);
    object_shape: its pieces, "vhacd" (V-HACD's hulls, the SD protocol's) or "coacd" (its CoACD
    pieces), hold_object_shape; object_vhacd: the path of an OBJ of convex pieces to use instead
    (the records then say object_shape "given"); solver_iterations: PyBullet's numSolverIterations (None: SD_PARAMS', 150), for experiments
    (benchmarks/bench_hold.py); com (3) [m]: the object's centre of mass, where the push acts
    and whose displacement is measured (None: the mean vertex, the protocol's;
    docs/evaluation.md, "Where the push acts"). The evaluation uses the defaults."""

    def __init__(self, object_vertices, object_faces, object_vhacd=None, solver_iterations=None, com=None,
                 object_shape="vhacd"):
        self.object_shape = object_shape if object_vhacd is None else "given"
        vh = object_vhacd or hold_object_shape(object_vertices, object_faces, object_shape)
        if com is None:
            com = np.asarray(object_vertices, dtype=np.float64).mean(axis=0)  # the SD protocol's: the mean vertex
        self.world = _World(None, vh, com, HOLD_PARAMS["object_mass"], sat=True, fresh_runs=True,
                            solver_iterations=solver_iterations)

    def test(self, hand_parts, early_stop=True, hand_bodies=HOLD_PARAMS["hand_bodies"]):
        """The six directions with the hand bodies hand_parts (as _World's, object frame: the
        evaluation's are metrics._hold_parts); the record's hold_* fields. early_stop=False
        runs every direction that has not left the bounds for the full duration; hand_bodies:
        what hold_params["hand_bodies"] records."""
        self.world.place(hand_parts)
        out = _hold_directions(self.world, hand_bodies, early_stop, self.object_shape)
        if self.world.solver_iterations != SD_PARAMS["solver_iterations"]:
            out["hold_params"]["solver_iterations"] = self.world.solver_iterations
        return out

    def close(self):
        self.world.close()


def _hold_directions(world, hand_bodies, early_stop, object_shape):
    hp = HOLD_PARAMS
    steps = int(round(hp["duration"] / SD_PARAMS["time_step"]))
    res = {}
    for name, d in DIRECTIONS.items():
        # A direction fails for good once the object has left the bounds: stop there.
        settle = _Settle(hp["max_translation"], hp["max_rotation_deg"], **EARLY_STOP) if early_stop else None
        moved, turned, k, why = world._run(
            hp["acceleration"] * np.asarray(d, dtype=float), steps,
            stop_when=lambda m, t: m >= hp["max_translation"] or t >= hp["max_rotation_deg"], settle=settle)
        res[name] = dict(moved_cm=100.0 * moved, turned_deg=turned, steps=k, stop=why,
                         # (a settled stop is inside the bounds by its rule)
                         passed=bool(moved < hp["max_translation"] and turned < hp["max_rotation_deg"]))
    passed = sum(r["passed"] for r in res.values())
    params = dict(hp, hand_bodies=hand_bodies, early_stop=dict(EARLY_STOP) if early_stop else None,
                  object_shape=object_shape)
    if object_shape == "coacd":
        params["object_coacd"] = dict(HOLD_OBJECT_COACD)
    return dict(hold_passed=passed, hold=passed == 6, hold_by_direction=res, hold_params=params)


def simulate(hand_vertices, hand_faces, object_vertices, object_faces, sd=True, hold=True, hand_parts=None,
             early_stop=True, fresh_runs=True, object_shape="vhacd"):
    """SD (cm) with gravity along -z, the max over the 6 axis directions, and the hold test,
    each in a world of its own (the evaluation reuses one HoldWorld per hand and object).

    hand_*: the posed hand mesh in the object frame (SD: one static body, the paper's protocol);
    hand_parts: the hold test's hand bodies in the object frame (see _World; evaluate gives one
    per URDF geometry element, spheres exact); without them the hold test uses the one mesh,
    which Bullet's 4-point limit per body pair makes looser (hold_params["hand_bodies"] =
    "one mesh" then); object_*: the object mesh. early_stop: as HoldWorld.test; fresh_runs:
    each direction in bodies of its own, as HoldWorld (False: the directions restore one saved
    state, the hold test before 2026-12-16, whose runs depend on the directions before them);
    object_shape: the hold test's object, as HoldWorld's (SD always uses V-HACD's hulls). Returns a dict with sd_cm, sd_max_cm, sd_by_direction, hold_passed (0-6), hold,
    hold_by_direction and the parameters used.
    """
    out = {}
    if not (sd or hold):
        return out
    com = np.asarray(object_vertices, dtype=np.float64).mean(axis=0)  # protocol: COM at the mean vertex
    if sd:
        vh = vhacd_decomposition(object_vertices, object_faces)
        world = _World([{"mesh": (hand_vertices, hand_faces), "name": "the hand as one mesh"}], vh, com,
                       SD_PARAMS["object_mass"])
        try:
            by_dir = {}
            for name, d in DIRECTIONS.items():
                moved, _ = world.run(SD_PARAMS["gravity"] * np.asarray(d, dtype=float), SD_PARAMS["steps"])
                by_dir[name] = 100.0 * moved
        finally:
            world.close()
        out.update(sd_cm=by_dir["-z"], sd_max_cm=max(by_dir.values()), sd_by_direction=by_dir,
                   sd_params=dict(SD_PARAMS))
    if hold:
        bodies = HOLD_PARAMS["hand_bodies"]
        if hand_parts is None:  # no elements given: the one mesh (the record says so)
            hand_parts, bodies = [{"mesh": (hand_vertices, hand_faces), "name": "the hand as one mesh"}], "one mesh"
        world = _World(hand_parts, hold_object_shape(object_vertices, object_faces, object_shape), com,
                       HOLD_PARAMS["object_mass"], sat=True, fresh_runs=fresh_runs)
        try:
            out.update(_hold_directions(world, bodies, early_stop, object_shape))
        finally:
            world.close()
    return out
