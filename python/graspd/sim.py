"""Simulation metrics in PyBullet: simulation displacement (ObMan/GANHand protocol) and
the 6-direction hold test. Each call uses a fresh DIRECT client and leaves nothing behind."""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ._capi import GraspdError

#: Simulation displacement parameters (issue 2 / the paper's appendix A.8).
SD_PARAMS = dict(object_mass=1.0, gravity=9.8, time_step=1.0 / 240.0, steps=35, solver_iterations=150,
                 lateral_friction=1.2, hand_restitution=0.0, object_restitution=0.5,
                 vhacd_resolution=1000, vhacd_concavity=0.001, vhacd_max_vertices=64)
#: Hold test parameters: 0.1 kg object, 9.8 m/s^2 along each axis direction for 1 s; the hand
#: as one static body per URDF geometry element (spheres exact, the rest triangle meshes),
#: contacts by separating-axis clipping (docs/evaluation.md).
HOLD_PARAMS = dict(object_mass=0.1, acceleration=9.8, duration=1.0, max_translation=0.02,
                   max_rotation_deg=15.0, hand_bodies="one per link geometry element", contact="SAT")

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
    """A fresh PyBullet DIRECT client with the static hand and the dynamic object.

    hand_parts: the static hand bodies in the object frame, each {"mesh": (vertices (n, 3) [m],
    faces (m, 3))} (a concave triangle mesh) or {"sphere": (centre (3) [m], radius [m])}, with
    an optional "name" for error messages.
    sat: separating-axis contact clipping (PyBullet's enableSAT, the object's hulls with their
    polyhedral features), which gives a face contact its full set of points at once instead
    of one new point per step."""

    def __init__(self, hand_parts, object_vhacd, com, mass, sat=False):
        import pybullet as p

        self.p = p
        self.cid = p.connect(p.DIRECT)
        if self.cid < 0:
            self.cid = None
            raise GraspdError("PyBullet could not start a DIRECT client", "INTERNAL")
        try:
            c = self.cid
            p.setPhysicsEngineParameter(fixedTimeStep=SD_PARAMS["time_step"],
                                        numSolverIterations=SD_PARAMS["solver_iterations"],
                                        enableSAT=int(sat), physicsClientId=c)
            self.hand = []
            for part in hand_parts:
                where = [0.0, 0.0, 0.0]
                if "sphere" in part:
                    centre, radius = part["sphere"]
                    hs = p.createCollisionShape(p.GEOM_SPHERE, radius=float(radius), physicsClientId=c)
                    where = np.asarray(centre, dtype=np.float64).tolist()
                else:
                    hv, hf = _fit_mesh(part["mesh"][0], part["mesh"][1], part.get("name", "a hand mesh"))
                    try:
                        hs = p.createCollisionShape(p.GEOM_MESH, vertices=hv.tolist(), indices=hf.ravel().tolist(),
                                                    flags=p.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=c)
                    except p.error as e:
                        raise GraspdError(f"PyBullet could not take {part.get('name', 'a hand mesh')} "
                                          f"({len(hv)} vertices, {len(hf)} triangles): {e}", "INTERNAL") from None
                if hs < 0:
                    raise GraspdError("PyBullet could not create the hand's collision shapes", "INTERNAL")
                self.hand.append(p.createMultiBody(baseMass=0, baseCollisionShapeIndex=hs, basePosition=where,
                                                   physicsClientId=c))
            os_ = p.createCollisionShape(p.GEOM_MESH, fileName=object_vhacd,
                                         flags=p.URDF_INITIALIZE_SAT_FEATURES if sat else 0, physicsClientId=c)
            if os_ < 0:
                raise GraspdError("PyBullet could not load the object's convex decomposition", "INTERNAL")
            self.com = np.asarray(com, dtype=np.float64)
            self.obj = p.createMultiBody(baseMass=mass, baseCollisionShapeIndex=os_,
                                         baseInertialFramePosition=self.com.tolist(), physicsClientId=c)
            for h in self.hand:
                p.changeDynamics(h, -1, lateralFriction=SD_PARAMS["lateral_friction"],
                                 restitution=SD_PARAMS["hand_restitution"], physicsClientId=c)
            p.changeDynamics(self.obj, -1, lateralFriction=SD_PARAMS["lateral_friction"],
                             restitution=SD_PARAMS["object_restitution"], physicsClientId=c)
            self.state = p.saveState(physicsClientId=c)
        except Exception:
            p.disconnect(self.cid)
            raise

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
        p, c = self.p, self.cid
        p.restoreState(self.state, physicsClientId=c)
        p.setGravity(*acceleration, physicsClientId=c)
        for k in range(steps):
            p.stepSimulation(physicsClientId=c)
            if stop_when is not None and k % 10 == 9 and stop_when(*self._pose_change()):
                break
        return self._pose_change()

    def close(self):
        if self.cid is not None:
            self.p.disconnect(self.cid)
            self.cid = None


def simulate(hand_vertices, hand_faces, object_vertices, object_faces, sd=True, hold=True, hand_parts=None):
    """SD (cm) with gravity along -z, the max over the 6 axis directions, and the hold test.

    hand_*: the posed hand mesh in the object frame (SD: one static body, the paper's protocol);
    hand_parts: the hold test's hand bodies (see _World; evaluate gives one per URDF geometry
    element, spheres exact); without them the hold test uses the one mesh, which Bullet's
    4-point limit per body pair makes looser (hold_params["hand_bodies"] = "one mesh" then);
    object_*: the object mesh.
    Returns a dict with sd_cm, sd_max_cm, sd_by_direction, hold_passed (0-6), hold,
    hold_by_direction and the parameters used.
    """
    out = {}
    if not (sd or hold):
        return out
    vh = vhacd_decomposition(object_vertices, object_faces)
    com = np.asarray(object_vertices, dtype=np.float64).mean(axis=0)  # protocol: COM at the mean vertex
    if sd:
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
        params = dict(HOLD_PARAMS)
        if hand_parts is None:  # no elements given: the one mesh (the record says so)
            hand_parts, params["hand_bodies"] = [{"mesh": (hand_vertices, hand_faces), "name": "the hand as one mesh"}], "one mesh"
        world = _World(hand_parts, vh, com, HOLD_PARAMS["object_mass"], sat=True)
        try:
            steps = int(round(HOLD_PARAMS["duration"] / SD_PARAMS["time_step"]))
            res = {}
            for name, d in DIRECTIONS.items():
                # A direction fails for good once the object has left the bounds: stop there.
                moved, turned = world.run(
                    HOLD_PARAMS["acceleration"] * np.asarray(d, dtype=float), steps,
                    stop_when=lambda m, t: m >= HOLD_PARAMS["max_translation"] or t >= HOLD_PARAMS["max_rotation_deg"])
                res[name] = dict(moved_cm=100.0 * moved, turned_deg=turned,
                                 passed=bool(moved < HOLD_PARAMS["max_translation"]
                                             and turned < HOLD_PARAMS["max_rotation_deg"]))
        finally:
            world.close()
        passed = sum(r["passed"] for r in res.values())
        out.update(hold_passed=passed, hold=passed == 6, hold_by_direction=res, hold_params=params)
    return out
