"""Shape and value checks for arrays entering the C ABI (raise GraspdError)."""

from __future__ import annotations

import numpy as np

from ._capi import GraspdError


def as_array(x, shape, name, dtype=np.float64, finite=True):
    """Return x as a C-contiguous array of `dtype` with the given shape.

    `shape` entries may be None (any size). Raises GraspdError with the
    expected and actual shapes, or on NaN/inf when `finite`.
    """
    try:
        a = np.ascontiguousarray(x, dtype=dtype)
    except (TypeError, ValueError) as e:
        raise GraspdError(f"{name}: cannot convert to an array of {np.dtype(dtype).name}: {e}") from None
    if a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape)):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise GraspdError(f"{name}: expected shape {want}, got {a.shape}")
    if finite and a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise GraspdError(f"{name}: value at index {tuple(int(i) for i in bad)} is not finite", "NON_FINITE")
    return a


def batch(x, width, name):
    """(width,) or (B, width) -> ((B, width) array, was_single)."""
    a = np.asarray(x, dtype=np.float64)
    single = a.ndim == 1
    a = as_array(a[None] if single else a, (None, width), name)
    return a, single


def per_config(x, B, shape, name):
    """An array of B per-configuration blocks of `shape`: (B,) + shape, also accepted as
    `shape` alone when B == 1 (or any layout of the same size). None stays None; a wrong
    size raises GraspdError naming the expected shape."""
    if x is None:
        return None
    full = (B,) + tuple(shape)
    a = np.asarray(x, dtype=np.float64)
    if a.size == int(np.prod(full)):
        a = a.reshape(full)
    return as_array(a, full, name)
