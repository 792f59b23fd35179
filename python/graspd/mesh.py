"""Exact queries against a triangle mesh (C++ AABB tree + generalised winding number)."""

from __future__ import annotations

import ctypes
import os

import numpy as np

from ._arrays import as_array
from ._capi import call, encode, lib


class ExactMesh:
    """A triangle mesh for exact signed distances and inside tests [m].

    Distances are to the closest point of the triangle soup; the sign comes from the
    generalised winding number (negative inside, robust to small holes).
    """

    def __init__(self, vertices, faces):
        v = as_array(vertices, (None, 3), "vertices")
        f = as_array(faces, (None, 3), "faces", dtype=np.int32)
        self._handle = ctypes.c_void_p()
        call(lib.graspd_mesh_create, v, v.shape[0], f, f.shape[0], ctypes.byref(self._handle))
        self.vertices, self.faces = v, f

    @classmethod
    def from_file(cls, path, scale=1.0):
        h = ctypes.c_void_p()
        call(lib.graspd_mesh_create_from_file, encode(os.fspath(path)), float(scale), ctypes.byref(h))
        nv, nf = ctypes.c_int64(0), ctypes.c_int64(0)
        call(lib.graspd_mesh_get, h, None, ctypes.byref(nv), None, ctypes.byref(nf))
        v, f = np.empty((nv.value, 3)), np.empty((nf.value, 3), dtype=np.int32)
        call(lib.graspd_mesh_get, h, v, ctypes.byref(nv), f, ctypes.byref(nf))
        obj = cls.__new__(cls)
        obj._handle, obj.vertices, obj.faces = h, v, f
        return obj

    @classmethod
    def from_trimesh(cls, mesh):
        return cls(np.asarray(mesh.vertices), np.asarray(mesh.faces))

    def __del__(self):
        h = getattr(self, "_handle", None)
        if h:
            lib.graspd_mesh_destroy(h)
            self._handle = None

    def __getstate__(self):  # picklable for process pools: rebuilt from the arrays
        return {"vertices": self.vertices, "faces": self.faces}

    def __setstate__(self, state):
        self.__init__(state["vertices"], state["faces"])

    def signed_distance(self, points, closest=False):
        """Signed distance (n,) [m]; with closest=True also (closest points (n, 3), normals (n, 3))."""
        p = as_array(points, (None, 3), "points")
        phi = np.empty(p.shape[0])
        if not closest:
            call(lib.graspd_mesh_signed_distance, self._handle, p, p.shape[0], phi, None, None, None)
            return phi
        c, nrm = np.empty_like(p), np.empty_like(p)
        call(lib.graspd_mesh_signed_distance, self._handle, p, p.shape[0], phi, c, nrm, None)
        return phi, c, nrm

    def closest(self, points):
        """(unsigned distance (n,) [m], closest points (n, 3), normals of their triangles (n, 3))."""
        p = as_array(points, (None, 3), "points")
        d, c, nrm = np.empty(p.shape[0]), np.empty_like(p), np.empty_like(p)
        call(lib.graspd_mesh_closest, self._handle, p, p.shape[0], d, c, nrm, None)
        return d, c, nrm

    def winding_number(self, points):
        """Generalised winding number (n,): ~1 inside, ~0 outside."""
        p = as_array(points, (None, 3), "points")
        w = np.empty(p.shape[0])
        call(lib.graspd_mesh_winding_number, self._handle, p, p.shape[0], w)
        return w

    def contains(self, points):
        return self.winding_number(points) > 0.5

    @property
    def bounds(self):
        return np.stack([self.vertices.min(0), self.vertices.max(0)])
