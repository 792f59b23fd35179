"""Objects to grasp: a triangle mesh and its signed distance grid."""

from __future__ import annotations

import ctypes
import os
import warnings

import numpy as np

from ._arrays import as_array
from ._capi import GraspdError, SdfInfo, call, encode, lib


#: The grid file format version Object.save writes and Object.load reads (cpp/src/sdf/grid.hpp,
#: kGridFileVersion; docs/sdf.md#file-format). Version 1 files are refused.
GRID_FILE_VERSION = 2


class Object:
    """An object as a discretised signed distance function (negative inside) [m].

    Build one with :meth:`from_mesh` or :meth:`load`. Everything is in the mesh's
    own frame and units times ``scale``; nothing is recentred.
    """

    def __init__(self, handle, scale=1.0, source=None):
        self._handle = handle
        self._mesh = None
        self.scale = float(scale)
        self.source = source
        info = SdfInfo()
        call(lib.graspd_sdf_get_info, self._handle, ctypes.byref(info))
        self.dims = tuple(int(d) for d in info.dims)  #: nodes along x, y, z
        self.origin = np.array(info.origin)  #: position of node (0, 0, 0) [m]
        self.spacing = float(info.spacing)  #: node spacing [m]
        self.bbox_min = np.array(info.bbox_min)  #: source mesh bounds [m]
        self.bbox_max = np.array(info.bbox_max)
        self.unreliable_line_fraction = float(info.unreliable_line_fraction)
        self.value_range = (float(info.min_value), float(info.max_value))

    def __del__(self):
        h = getattr(self, "_handle", None)
        if h:
            lib.graspd_sdf_destroy(h)
            self._handle = None

    def __repr__(self):
        return (f"Object(dims={self.dims}, spacing={self.spacing:.4g} m, "
                f"bbox={self.bbox_min.round(4).tolist()}..{self.bbox_max.round(4).tolist()})")

    # ---- construction ---------------------------------------------------
    @classmethod
    def from_mesh(cls, path_or_trimesh, scale: float = 1.0, resolution: int = 256, padding: float = 0.01):
        """Build the grid from a mesh file (read with assimp: OBJ, STL, PLY, DAE, ...)
        or a ``trimesh.Trimesh``. The grid spans the bounding box padded by
        ``padding`` [m] with ``resolution`` cells along the longest axis."""
        resolution = int(resolution)
        handle = ctypes.c_void_p()
        if hasattr(path_or_trimesh, "vertices") and hasattr(path_or_trimesh, "faces"):
            v = as_array(np.asarray(path_or_trimesh.vertices) * float(scale), (None, 3), "mesh vertices")
            f = as_array(path_or_trimesh.faces, (None, 3), "mesh faces", dtype=np.int32)
            call(lib.graspd_sdf_create_from_arrays, v, v.shape[0], f, f.shape[0], resolution, float(padding),
                 ctypes.byref(handle))
            source = None
        else:
            path = os.fspath(path_or_trimesh)
            call(lib.graspd_sdf_create_from_file, encode(path), float(scale), resolution, float(padding),
                 ctypes.byref(handle))
            source = path
        obj = cls(handle, scale=scale, source=source)
        warn_unreliable(obj, stacklevel=2)
        return obj

    @classmethod
    def from_depth(cls, depth, intrinsics, poses, resolution: int = 128, bounds=None, trunc: float = 0.0, plane=None,
                   missing="free", sdf_resolution: int = 256, padding: float = 0.01, masks=None, depth_scale=None):
        """Fuse depth images into an object (docs/depth.md).

        depth (N, H, W) z-depth [m], 0 = missing (only the object: mask the background to 0,
        or give ``masks``, or ``bounds``); intrinsics (N, 4) or (4,) = fx, fy, cx, cy [px] (OpenCV
        pinhole); poses (N, 4, 4) camera-to-object transforms [m]; bounds ((3,), (3,)) region to
        fuse (default: the back-projected object points' box grown by 10%); resolution: fusion
        nodes along its longest side; trunc [m] (0: 3 node spacings); plane (4,) = (n, d)
        support plane, free where n . x + d < 0; missing (without masks): "free" (a 0 pixel
        away from valid depth shows background: the silhouette carves) or "unknown" (0 = sensor
        dropout, no information); masks (N, H, W) segmentation, 0 = not the object (background,
        carved whatever its depth), nonzero = the object (a 0 depth there is dropout), or None;
        depth_scale: depth units per metre (1000: millimetres, as a uint16 image from a RealSense
        or Azure Kinect holds) or metres per unit if below 1, needed for integer depth (refused
        without it; graspd.depth.read_depth reads such files). The result is the SDF grid (sdf_resolution cells) of the fused watertight surface, whose
        mesh is ``obj.mesh``."""
        handle = ctypes.c_void_p()
        call(lib.graspd_sdf_create_from_depth, *fusion_args(depth, intrinsics, poses, resolution, bounds, trunc, plane,
                                                            missing, masks, depth_scale), int(sdf_resolution),
             float(padding),
             ctypes.byref(handle))
        return cls(handle)

    @classmethod
    def from_points(cls, points, normals=None, resolution: int = 128, bounds=None, trunc: float = 0.0, plane=None,
                    sdf_resolution: int = 256, padding: float = 0.01):
        """Fuse an oriented point cloud (n, 3) [m] into an object (docs/depth.md). normals (n, 3)
        point outward; without them they are estimated from each point's 16 nearest neighbours
        and turned away from the cloud's centroid (fine for star-shaped objects). Points must be
        denser than the truncation distance (default 3 node spacings) for the surface to close."""
        p = as_array(points, (None, 3), "points")
        if len(p) == 0:
            raise GraspdError("from_points needs at least one point")
        n = estimate_normals(p) if normals is None else as_array(normals, (p.shape[0], 3), "normals")
        if bounds is None:
            lo, hi = p.min(axis=0), p.max(axis=0)
            grow = 0.1 * (hi - lo) + 1e-3
            bounds = (lo - grow, hi + grow)
        b = np.ascontiguousarray(np.concatenate([np.asarray(bounds[0], float), np.asarray(bounds[1], float)]))
        pl = None if plane is None else as_array(plane, (4,), "plane")
        handle = ctypes.c_void_p()
        call(lib.graspd_sdf_create_from_points, p, n, p.shape[0], b, int(resolution), float(trunc), pl,
             int(sdf_resolution), float(padding), ctypes.byref(handle))
        return cls(handle)

    @classmethod
    def load(cls, path):
        """Load a grid saved with :meth:`save`, with the mesh it was built from. A file that is
        truncated, fails its CRC-32C checksum or has another format version (version 1 files have
        no checksum) raises GraspdError (status "PARSE") naming it; rebuild it with from_mesh.
        The result's ``scale`` is 1 and ``source`` None (a file does not record them)."""
        handle = ctypes.c_void_p()
        call(lib.graspd_sdf_load, encode(os.fspath(path)), ctypes.byref(handle))
        return cls(handle)

    def save(self, path):
        """Save the grid and its mesh (binary, with a checksum: docs/sdf.md#file-format) so a mesh
        is processed once. graspd.grid_cache.cached_object keeps such files for you."""
        call(lib.graspd_sdf_save, self._handle, encode(os.fspath(path)))

    # ---- data -----------------------------------------------------------
    def mesh_arrays(self):
        """(vertices (nv, 3) [m], faces (nf, 3)) exactly as the grid was built from them (scaled);
        a loaded grid has the mesh its file holds (Object.save stores it)."""
        nv, nf = ctypes.c_int64(0), ctypes.c_int64(0)
        call(lib.graspd_sdf_get_mesh, self._handle, None, ctypes.byref(nv), None, ctypes.byref(nf))
        v, f = np.empty((nv.value, 3)), np.empty((nf.value, 3), dtype=np.int32)
        if nf.value:
            call(lib.graspd_sdf_get_mesh, self._handle, v, ctypes.byref(nv), f, ctypes.byref(nf))
        return v, f

    @property
    def mesh(self):
        """The mesh the grid was built from (scaled) as a trimesh.Trimesh with duplicate vertices
        merged; None for a grid without one (a file saved without a mesh). mesh_arrays() gives
        the arrays untouched."""
        if self._mesh is None:
            v, f = self.mesh_arrays()
            if len(f) == 0:
                return None
            import trimesh

            self._mesh = trimesh.Trimesh(v, f, process=True)
        return self._mesh

    @property
    def values(self):
        """Grid values, shape (nz, ny, nx) [m] (index [k, j, i] is node origin + h (i, j, k))."""
        n = self.dims[0] * self.dims[1] * self.dims[2]
        out = np.empty(n, dtype=np.float32)
        call(lib.graspd_sdf_get_values, self._handle, out, n)
        return out.reshape(self.dims[2], self.dims[1], self.dims[0])

    def mass_properties(self, density: float = 1000.0):
        """{volume [m^3], mass [kg], com (3) [m], inertia (3, 3) [kg m^2] about com} of the mesh
        at uniform density [kg/m^3]; the mesh must be closed and wound outward."""
        from ._capi import MassPropertiesC

        mp = MassPropertiesC()
        call(lib.graspd_sdf_mass_properties, self._handle, float(density), ctypes.byref(mp))
        return dict(volume=mp.volume, mass=mp.mass, com=np.array(mp.com), inertia=np.array(mp.inertia).reshape(3, 3))

    # ---- queries --------------------------------------------------------
    def sdf(self, points, r: float = 0.0):
        """Signed distance minus r and its gradient at points (n, 3) [m].

        Returns (phi (n,) [m], grad (n, 3)). Outside the grid the value is the
        clamped point's plus the distance to it (paper sec. 3.2)."""
        p = as_array(points, (None, 3), "points")
        phi = np.empty(p.shape[0])
        grad = np.empty_like(p)
        call(lib.graspd_sdf_query, self._handle, p, p.shape[0], float(r), phi, grad)
        return phi, grad

    def sdf_adj(self, points, adj_phi, adj_grad=None, r: float = 0.0):
        """Adjoint of :meth:`sdf`: dL/dpoints (n, 3) given dL/dphi (n,) and dL/dgrad (n, 3)."""
        p = as_array(points, (None, 3), "points")
        ap = as_array(adj_phi, (p.shape[0],), "adj_phi")
        ag = None if adj_grad is None else as_array(adj_grad, (p.shape[0], 3), "adj_grad")
        out = np.zeros_like(p)
        call(lib.graspd_sdf_query_adj, self._handle, p, p.shape[0], float(r), out, ap, ag)
        return out


def warn_unreliable(obj, stacklevel):
    """The warning Object.from_mesh gives for a mesh that is not watertight."""
    if obj.unreliable_line_fraction > 0:
        warnings.warn(
            f"object mesh is not watertight: {100 * obj.unreliable_line_fraction:.2f}% of sign rays cross it an "
            "odd number of times; signs near the holes come from the remaining rays", stacklevel=stacklevel + 1)


def fusion_args(depth, intrinsics, poses, resolution, bounds, trunc, plane, missing, masks=None, depth_scale=None):
    """The leading arguments of the C ABI's depth fusion calls (graspd_sdf_create_from_depth,
    graspd_depth_fuse_field), checked: depth, masks, N, H, W, intrinsics, poses, bounds,
    resolution, trunc, plane, missing_is_free."""
    if missing not in ("free", "unknown"):
        raise GraspdError(f"missing must be 'free' or 'unknown', got {missing!r}")
    d, K, P = depth_inputs(depth, intrinsics, poses, depth_scale)
    N, H, W = d.shape
    m = depth_masks(masks, d.shape)
    b = depth_bounds(d if m is None else np.where(m > 0, d, 0), K, P, bounds)
    pl = None if plane is None else as_array(plane, (4,), "plane")
    return d, m, N, H, W, K, P, b, int(resolution), float(trunc), pl, int(missing == "free")


def depth_masks(masks, shape):
    """Checked segmentation masks (N, H, W) uint8 (1 = the object, 0 = background), or None."""
    if masks is None:
        return None
    if isinstance(masks, (list, tuple)) and any(x is None for x in masks):
        raise GraspdError(f"masks: {sum(x is None for x in masks)} of {len(masks)} images have no mask; give a mask "
                          "for every image or for none")
    m = np.asarray(masks)
    if m.ndim == 2:
        m = m[None]
    if m.shape != tuple(shape):
        raise GraspdError(f"masks must match the depth images, (N, H, W) = {tuple(shape)}, got shape {m.shape}")
    if m.dtype.kind not in "biuf":
        raise GraspdError(f"masks must be numbers or booleans, got dtype {m.dtype}")
    if m.dtype.kind == "f" and not np.isfinite(m).all():
        raise GraspdError("masks hold a non-finite value")
    return np.ascontiguousarray(m != 0, dtype=np.uint8)


def depth_inputs(depth, intrinsics, poses, depth_scale=None):
    """Checked (depth (N, H, W) float32 [m], intrinsics (N, 4), poses (N, 4, 4)) arrays; integer
    depth needs depth_scale (units per metre, or metres per unit if below 1)."""
    raw = np.asarray(depth)
    if raw.dtype.kind in "iu" and depth_scale is None:
        raise GraspdError(f"depth is {raw.dtype} (sensor units): give depth_scale, e.g. 1000 for millimetres")
    if raw.dtype.kind not in "biuf":
        raise GraspdError(f"depth must be numbers, got dtype {raw.dtype}")
    if depth_scale is None:
        d = np.ascontiguousarray(raw, dtype=np.float32)
    else:
        from .depth import metres_per_unit

        d = np.ascontiguousarray(raw.astype(np.float64) * metres_per_unit(depth_scale), dtype=np.float32)
    if d.ndim == 2:
        d = d[None]
    if d.ndim != 3:
        raise GraspdError(f"depth must be (N, H, W), got shape {d.shape}")
    N = d.shape[0]
    K = np.asarray(intrinsics, dtype=np.float64)
    K = np.ascontiguousarray(np.broadcast_to(K, (N, 4)) if K.shape == (4,) else K)
    if K.shape != (N, 4):
        raise GraspdError(f"intrinsics must be (4,) or ({N}, 4), got shape {K.shape}")
    P = np.ascontiguousarray(poses, dtype=np.float64)
    if P.shape == (4, 4):
        P = P[None]
    if P.shape != (N, 4, 4):
        raise GraspdError(f"{N} depth images need {N} poses (N, 4, 4), got shape {P.shape}")
    return d, K, P


def depth_bounds(d, K, P, bounds):
    """bounds as (6,) lo, hi; by default the back-projected points' box grown by 10%."""
    if bounds is None:
        pts = backproject(d, K, P)
        if len(pts) == 0:
            raise GraspdError("the depth images hold no valid depth (all zero)")
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        grow = 0.1 * (hi - lo) + 1e-3
        bounds = (lo - grow, hi + grow)
    return np.ascontiguousarray(np.concatenate([np.asarray(bounds[0], float), np.asarray(bounds[1], float)]))


def backproject(depth, intrinsics, poses):
    """All valid depth pixels as points (n, 3) [m] in the object frame."""
    out = []
    for d, (fx, fy, cx, cy), T in zip(depth, intrinsics, poses):
        r, c = np.nonzero(d > 0)
        z = d[r, c].astype(np.float64)
        pc = np.stack([(c - cx) / fx * z, (r - cy) / fy * z, z], axis=1)
        out.append(pc @ T[:3, :3].T + T[:3, 3])
    return np.concatenate(out) if out else np.zeros((0, 3))


def estimate_normals(points, k=16):
    """Unit normals (n, 3) by PCA of each point's k nearest neighbours, turned away from the centroid."""
    from scipy.spatial import cKDTree

    p = np.asarray(points, dtype=np.float64)
    k = min(k, len(p))
    _, idx = cKDTree(p).query(p, k=k)
    nb = p[idx] - p[idx].mean(axis=1, keepdims=True)
    cov = np.einsum("nki,nkj->nij", nb, nb)
    _, vecs = np.linalg.eigh(cov)
    n = vecs[:, :, 0]
    flip = np.einsum("ni,ni->n", n, p - p.mean(axis=0)) < 0
    n[flip] *= -1
    return np.ascontiguousarray(n)


def _check_object(obj):
    if not isinstance(obj, Object):
        raise GraspdError(f"expected a graspd.Object, got {type(obj).__name__}")
    return obj
