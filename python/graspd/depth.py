"""Depth cameras for objects from depth (docs/depth.md): pinhole intrinsics, camera poses,
an exact depth renderer (C++ sphere tracing against the mesh) and a sensor noise model.

Camera convention (OpenCV): x right, y down, z forward; pixel (row r, column c) looks along
((c - cx) / fx, (r - cy) / fy, 1); poses are 4x4 camera-to-object transforms [m]; depth is
z-depth [m], 0 where missing."""

from __future__ import annotations

import ctypes

import numpy as np

from ._arrays import as_array
from ._capi import GraspdError, call, lib
from .mesh import ExactMesh


def intrinsics(width=640, height=480, fov_y_deg=45.0):
    """(fx, fy, cx, cy) [px] of a camera with square pixels and the given vertical field of view."""
    fy = 0.5 * height / np.tan(np.radians(fov_y_deg) / 2)
    return np.array([fy, fy, (width - 1) / 2.0, (height - 1) / 2.0])


def look_at(eye, target, up=(0.0, 0.0, 1.0)):
    """Camera-to-object pose (4, 4) of a camera at `eye` looking at `target` [m], image rows
    running against `up`."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    z = target - eye
    if not np.linalg.norm(z) > 0:
        raise GraspdError("look_at: eye and target coincide")
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:  # looking along up: any sideways axis
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye
    return T


def turntable_poses(center, distance, elevations_deg=(10.0, 35.0, 60.0), azimuths=5, up=(0.0, 0.0, 1.0)):
    """The paper's capture set-up: cameras at `distance` [m] from `center`, at each elevation
    [deg] above the horizontal plane and `azimuths` equally spaced turntable angles; returns
    (len(elevations) * azimuths, 4, 4) poses looking at the centre."""
    c = np.asarray(center, dtype=np.float64)
    out = []
    for el in np.radians(np.asarray(elevations_deg, dtype=np.float64)):
        for az in np.arange(azimuths) * 2 * np.pi / azimuths:
            eye = c + distance * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
            out.append(look_at(eye, c, up))
    return np.stack(out)


def render_depth(mesh, intrinsics_, pose, width, height, normals=False):
    """Depth image (height, width) float32 [m] of `mesh` (an ExactMesh, a trimesh.Trimesh or a
    mesh file) and, with normals=True, the outward unit normals (height, width, 3) in the
    camera frame (0 where the ray misses)."""
    m = _exact(mesh)
    K = as_array(intrinsics_, (4,), "intrinsics")
    T = as_array(pose, (4, 4), "pose")
    d = np.zeros((int(height), int(width)), dtype=np.float32)
    n = np.zeros((int(height), int(width), 3), dtype=np.float32) if normals else None
    call(lib.graspd_mesh_render_depth, m._handle, int(height), int(width), K, T, d, n)
    return (d, n) if normals else d


def add_sensor_noise(depth, normals=None, intrinsics_=None, seed=0, sigma0=0.0012, sigma2=0.0019, z0=0.4,
                     quantisation=2.85e-3, grazing_deg=80.0):
    """A structured-light sensor model (after Nguyen et al. 2012, Kinect): Gaussian noise of
    standard deviation sigma0 + sigma2 (z - z0)^2 [m] along the ray, depth quantised to steps
    of quantisation * z^2 [m] (disparity resolution), and dropout (depth 0) where the surface is
    seen at more than grazing_deg from its normal (needs normals in the camera frame and the
    camera's intrinsics). Deterministic for a seed."""
    rng = np.random.default_rng(seed)
    d = np.array(depth, dtype=np.float64)
    valid = d > 0
    sigma = sigma0 + sigma2 * (d - z0) ** 2
    d = d + rng.normal(size=d.shape) * sigma
    if quantisation > 0:
        step = quantisation * d ** 2
        d = np.where(step > 0, np.round(d / np.where(step > 0, step, 1)) * step, d)
    if normals is not None:
        if intrinsics_ is None:
            raise GraspdError("add_sensor_noise: grazing-angle dropout needs the camera intrinsics")
        fx, fy, cx, cy = as_array(intrinsics_, (4,), "intrinsics")
        H, W = d.shape
        c, r = np.meshgrid(np.arange(W), np.arange(H))
        v = np.stack([(c - cx) / fx, (r - cy) / fy, np.ones((H, W))], axis=-1)
        v /= np.linalg.norm(v, axis=-1, keepdims=True)
        cosang = -np.einsum("hwk,hwk->hw", v, np.asarray(normals, dtype=np.float64))
        valid &= cosang > np.cos(np.radians(grazing_deg))
    d[~valid] = 0
    d[d < 0] = 0
    return d.astype(np.float32)


def metres_per_unit(scale, where="depth_scale"):
    """A depth scale as metres per unit: a scale >= 1 is units per metre (1000 = millimetres,
    Open3D's and Azure Kinect's convention, 5000 TUM RGB-D), one below 1 metres per unit (0.001,
    the RealSense SDK's get_depth_scale()); the two readings agree at 1. Raises GraspdError
    naming `where` unless it is a positive, finite number."""
    try:
        s = float(scale)
    except (TypeError, ValueError):
        s = float("nan")
    if not (np.isfinite(s) and s > 0) or isinstance(scale, bool):
        raise GraspdError(f"{where}: the depth scale must be a positive number, 1000 (units per metre: "
                          f"millimetres) or 0.001 (metres per unit), got {scale!r}", "INVALID_ARGUMENT")
    return 1.0 / s if s >= 1 else s


def read_depth(path, depth_scale=1000):
    """A depth image file as (H, W) float32 z-depth [m], 0 = invalid: a 16-bit (or 8-bit)
    greyscale PNG, read exactly and times the depth scale (see metres_per_unit; 1000 =
    millimetres, as RealSense and Azure Kinect write), or an .npy: floats are metres, integers
    units like a PNG's. Raises ValueError naming the file."""
    from pathlib import Path

    from ._png import read_png

    f = Path(path)
    scale_m = metres_per_unit(depth_scale)
    if f.suffix.lower() == ".npy":
        d = np.load(f)
        if d.ndim != 2 or d.dtype.kind not in "biuf":
            raise ValueError(f"{f}: a depth .npy must hold one (H, W) array of numbers, got {d.dtype} {d.shape}")
        return d.astype(np.float32) if d.dtype.kind == "f" else (d.astype(np.float64) * scale_m).astype(np.float32)
    d = read_png(f)
    with open(f, "rb") as fh:
        palette = fh.read(26)[25] == 3
    if d.ndim != 2 or palette:
        raise ValueError(f"{f}: a depth PNG must be greyscale (one channel, 16-bit as depth cameras write), got "
                         f"{'a palette image' if d.ndim == 2 else f'{d.shape[2]} channels'}")
    return (d.astype(np.float64) * scale_m).astype(np.float32)


def read_mask(path):
    """A segmentation mask file as (H, W) bool, True = the object: a PNG (greyscale, palette
    index (0 = background) or colour: nonzero in any colour channel, alpha ignored) or an .npy
    (nonzero). Raises ValueError naming the file."""
    from pathlib import Path

    from ._png import read_png

    f = Path(path)
    if f.suffix.lower() == ".npy":
        m = np.load(f)
        if m.ndim != 2 or m.dtype.kind not in "biuf":
            raise ValueError(f"{f}: a mask .npy must hold one (H, W) array of numbers, got {m.dtype} {m.shape}")
        return m != 0
    m = read_png(f)
    if m.ndim == 3:
        return (m[..., :3] if m.shape[2] >= 3 else m[..., :1]).any(axis=2)  # alpha dropped
    return m != 0


def fuse_field(depth, intrinsics_, poses, resolution=128, bounds=None, trunc=0.0, plane=None, missing="free",
               masks=None, depth_scale=None):
    """The fused truncated signed distance field alone (docs/depth.md, steps 1-2), same inputs
    as Object.from_depth: returns (values (nz, ny, nx) float32 [m], negative inside, origin (3)
    [m], spacing [m])."""
    from .object import fusion_args

    dims, origin, h = (ctypes.c_int64 * 3)(), (ctypes.c_double * 3)(), ctypes.c_double()
    args = fusion_args(depth, intrinsics_, poses, resolution, bounds, trunc, plane, missing, masks, depth_scale) + (
        ctypes.byref(dims), ctypes.byref(origin), ctypes.byref(h))
    call(lib.graspd_depth_fuse_field, *args, None, 0)
    values = np.empty((dims[2], dims[1], dims[0]), dtype=np.float32)
    call(lib.graspd_depth_fuse_field, *args, values, values.size)
    return values, np.array(origin[:]), h.value


def _exact(mesh):
    if isinstance(mesh, ExactMesh):
        return mesh
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        return ExactMesh(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    return ExactMesh.from_file(mesh)
