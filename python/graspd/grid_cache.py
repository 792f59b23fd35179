"""SDF grids of mesh files, built once and cached on disk (docs/sdf.md#grid-cache).

    obj = graspd.grid_cache.cached_object("mug.obj", scale=1.0, resolution=256)

An entry is keyed by the SHA-256 of the mesh file's bytes, scale, resolution, padding, the grid
file version and the library version; it is published atomically (graspd._cache.publish) and
holds a CRC-32C of its contents, so a damaged entry is never read as good: it is rebuilt with a
graspd.GraspdWarning that names it.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import re
import warnings
from pathlib import Path

from ._cache import cache_dir as _cache_dir, publish
from ._capi import GraspdError, GraspdWarning, lib
from .object import GRID_FILE_VERSION, Object, warn_unreliable


def entry_path(mesh_path, scale: float = 1.0, resolution: int = 256, padding: float = 0.01, cache_dir=None) -> Path:
    """The cache file cached_object uses for these arguments (it need not exist)."""
    path = os.fspath(mesh_path)
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
    except OSError as e:
        raise GraspdError(f"cannot open mesh file '{path}': {e.strerror}", "IO") from None
    key = (h.hexdigest(), repr(float(scale)), int(resolution), repr(float(padding)), GRID_FILE_VERSION,
           lib.graspd_version_string().decode())
    digest = hashlib.sha256(repr(key).encode()).hexdigest()[:32]
    stem = re.sub(r"[^A-Za-z0-9_.-]", "_", Path(path).stem)[:40]
    folder = Path(cache_dir) if cache_dir is not None else _cache_dir("grids")
    folder.mkdir(parents=True, exist_ok=True)
    return folder / f"{stem}-{digest}.sdf"


def cached_object(mesh_path, scale: float = 1.0, resolution: int = 256, padding: float = 0.01,
                  cache_dir=None) -> Object:
    """graspd.Object.from_mesh(mesh_path, scale, resolution, padding), from the cache when it holds
    this mesh file's grid (cache_dir: default $GRASPD_CACHE/grids or ~/.cache/graspd/grids).

    The result is the same as a fresh Object.from_mesh: grid values, mesh, ``source`` (the path
    as given) and ``scale``, so synthesis and the grasp files written from it are identical. A
    cached file that fails to load (damaged, truncated, another format version) is rebuilt with a
    GraspdWarning naming it. Several processes asking for the same entry at once build it once
    (a lock file beside the entry) and all get a complete one."""
    path = os.fspath(mesh_path)
    entry = entry_path(path, scale, resolution, padding, cache_dir)
    obj, warned = _load(entry, path, scale, warn=True)
    if obj is None:
        with open(f"{entry}.lock", "a") as lock:  # one builder per entry; the others wait, then load it
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                obj, _ = _load(entry, path, scale, warn=not warned)  # built by another process meanwhile?
                if obj is None:
                    obj = Object.from_mesh(path, scale=scale, resolution=resolution, padding=padding)
                    publish(entry, obj.save)
                    return obj
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
    warn_unreliable(obj, stacklevel=2)
    return obj


def _load(entry: Path, source: str, scale: float, warn: bool):
    """(the cached Object or None, whether a bad entry was warned about). None when there is no
    entry or it fails to load: never read as good, rebuilt by the caller."""
    if not entry.exists():
        return None, False
    try:
        obj = Object.load(entry)
    except GraspdError as e:
        if warn:
            warnings.warn(f"cached grid '{entry}' of '{source}' is unusable and is rebuilt: {e}", GraspdWarning,
                          stacklevel=3)
        return None, True
    obj.scale, obj.source = float(scale), source
    return obj, False
