"""graspd's on-disk caches: where they live and how an entry is published.

Every cache sits under one root, ``$GRASPD_CACHE`` or ``~/.cache/graspd``, one folder per kind
(``coacd``: graspd.convex's convex pieces and their OBJ files, ``grids``: grid_cache's SDF grids).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def cache_dir(kind: str) -> Path:
    """The folder of one kind of cache entry, $GRASPD_CACHE/kind or ~/.cache/graspd/kind, created."""
    d = Path(os.environ.get("GRASPD_CACHE", Path.home() / ".cache" / "graspd")) / kind
    d.mkdir(parents=True, exist_ok=True)
    return d


def publish(path, write) -> None:
    """Write a cache entry atomically: write(tmp) fills a temporary file in path's folder, which is
    flushed to disk (fsync) and renamed onto path (os.replace), then the folder is synced. A
    reader sees the old entry, none, or the complete new one, never a part; when several
    processes publish the same path at once, the last rename wins and every one is complete."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    try:
        fd = os.open(path.parent, os.O_RDONLY)
    except OSError:  # a folder that cannot be opened (not on Linux): the rename stands
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
