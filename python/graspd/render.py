"""Pictures of grasps, rendered headless with PyBullet's TinyRenderer (no screen, no GPU)."""

from __future__ import annotations

import os
import struct
import zlib

import numpy as np

from ._capi import GraspdError


def write_png(path, rgb):
    """Write an (h, w, 3) uint8 image as PNG (zlib from the standard library)."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def render_meshes(meshes, path, size=(640, 480), view_dir=(1.0, -1.2, 0.8), distance_scale=2.2):
    """Render [(vertices (n, 3), faces (m, 3), rgba (4))] to a PNG; returns the image (h, w, 3).

    The camera looks at the centre of all meshes from `view_dir`, far enough to see them all.
    """
    import pybullet as p

    cid = p.connect(p.DIRECT)
    if cid < 0:
        raise GraspdError("PyBullet could not start a DIRECT client", "INTERNAL")
    try:
        allv = []
        for v, f, rgba in meshes:
            v = np.asarray(v, dtype=np.float64)
            f = np.asarray(f, dtype=np.int32)
            if len(f) == 0:
                continue
            # Flat shading: one copy of each vertex per face, with the face normal.
            tri = v[f].reshape(-1, 3)
            n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
            n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
            normals = np.repeat(n, 3, axis=0)
            vs = p.createVisualShape(p.GEOM_MESH, vertices=tri.tolist(), indices=list(range(len(tri))),
                                     normals=normals.tolist(), rgbaColor=list(rgba), physicsClientId=cid)
            p.createMultiBody(baseMass=0, baseVisualShapeIndex=vs, physicsClientId=cid)
            allv.append(v)
        if not allv:
            raise GraspdError("nothing to render")
        pts = np.concatenate(allv)
        centre = 0.5 * (pts.min(0) + pts.max(0))
        radius = float(np.linalg.norm(pts.max(0) - pts.min(0))) / 2
        d = np.asarray(view_dir, dtype=float)
        eye = centre + d / np.linalg.norm(d) * radius * distance_scale
        w, h = size
        view = p.computeViewMatrix(eye.tolist(), centre.tolist(), [0, 0, 1], physicsClientId=cid)
        proj = p.computeProjectionMatrixFOV(fov=45, aspect=w / h, nearVal=radius * 0.05,
                                            farVal=radius * 10, physicsClientId=cid)
        img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, lightDirection=(eye - centre).tolist(),
                               physicsClientId=cid)
        rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))[:, :, :3]
    finally:
        p.disconnect(cid)
    if path is not None:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        write_png(path, rgb)
    return rgb


def render_grasp(hand, object_mesh, grasp, path, size=(640, 480), **kw):
    """Render the posed hand (grey) and the object (orange) of a grasp to a PNG.

    object_mesh: a trimesh.Trimesh, an ExactMesh or a mesh path (scale 1)."""
    from .evaluate import _as_mesh

    mesh, _ = _as_mesh(object_mesh, 1.0)
    q = hand.q_from_dict(grasp.joint_positions)
    hm = hand.mesh(grasp.base_pose(), q)
    return render_meshes([(mesh.vertices, mesh.faces, (0.95, 0.55, 0.2, 1.0)),
                          (np.asarray(hm.vertices), np.asarray(hm.faces), (0.55, 0.57, 0.62, 1.0))], path, size, **kw)
