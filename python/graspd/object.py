"""Objects to grasp: a triangle mesh and its signed distance grid."""

from __future__ import annotations

import ctypes
import os
import warnings

import numpy as np

from ._arrays import as_array
from ._capi import GraspdError, SdfInfo, call, encode, lib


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
        if obj.unreliable_line_fraction > 0:
            warnings.warn(
                f"object mesh is not watertight: {100 * obj.unreliable_line_fraction:.2f}% of sign rays cross it an "
                "odd number of times; signs near the holes come from the remaining rays", stacklevel=2)
        return obj

    @classmethod
    def load(cls, path):
        """Load a grid saved with :meth:`save`."""
        handle = ctypes.c_void_p()
        call(lib.graspd_sdf_load, encode(os.fspath(path)), ctypes.byref(handle))
        return cls(handle)

    def save(self, path):
        """Save the grid (binary, docs/sdf.md) so a mesh is processed once."""
        call(lib.graspd_sdf_save, self._handle, encode(os.fspath(path)))

    # ---- data -----------------------------------------------------------
    def mesh_arrays(self):
        """(vertices (nv, 3) [m], faces (nf, 3)) exactly as the grid was built from them (scaled);
        empty for grids loaded from a file."""
        nv, nf = ctypes.c_int64(0), ctypes.c_int64(0)
        call(lib.graspd_sdf_get_mesh, self._handle, None, ctypes.byref(nv), None, ctypes.byref(nf))
        v, f = np.empty((nv.value, 3)), np.empty((nf.value, 3), dtype=np.int32)
        if nf.value:
            call(lib.graspd_sdf_get_mesh, self._handle, v, ctypes.byref(nv), f, ctypes.byref(nf))
        return v, f

    @property
    def mesh(self):
        """The mesh the grid was built from (scaled) as a trimesh.Trimesh with duplicate vertices
        merged; None for loaded grids. mesh_arrays() gives the arrays untouched."""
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


def _check_object(obj):
    if not isinstance(obj, Object):
        raise GraspdError(f"expected a graspd.Object, got {type(obj).__name__}")
    return obj
