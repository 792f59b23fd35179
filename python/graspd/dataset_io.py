"""The files of a dataset folder (docs/dataset.md#the-output-folder): atomic, durable writes
(temporary file, fsync, rename, fsync of the folder), the manifest, shard checks and the lock
that keeps a second run out."""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import socket
import time
import warnings
from pathlib import Path

from ._capi import GraspdError, GraspdWarning

MANIFEST = "manifest.json"
LOCK = "run.lock"
FORMAT = "graspd-dataset"
VERSION = 1


def fsync_dir(path) -> None:
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_atomic(path, data: bytes) -> None:
    """Write `data` to `path` so that `path` is either its old content or all of `data`, and is
    durable when this returns: NAME.tmp-<pid>, fsync, rename, fsync of the folder."""
    path = Path(path)
    tmp = path.with_name(f"{path.name}.tmp-{os.getpid()}")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    try:
        view = memoryview(data)
        while view:
            n = os.write(fd, view)
            view = view[n:]
        os.fsync(fd)
    finally:
        os.close(fd)
    os.replace(tmp, path)
    fsync_dir(path.parent)


def sha256_bytes(b: bytes) -> str:
    return hashlib.sha256(b).hexdigest()


def remove_temporaries(out_dir) -> None:
    """Remove the NAME.tmp-<pid> files a killed run left (called while holding the lock)."""
    for d in (Path(out_dir), Path(out_dir) / "shards"):
        if d.is_dir():
            for p in d.iterdir():
                if ".tmp-" in p.name:
                    p.unlink(missing_ok=True)


# ---- manifest ------------------------------------------------------------------------------
def read_manifest(out_dir):
    """The manifest of out_dir, or None when there is none. GraspdError when unreadable."""
    p = Path(out_dir) / MANIFEST
    try:
        text = p.read_text()
    except FileNotFoundError:
        return None
    except OSError as e:
        raise GraspdError(f"cannot read '{p}': {e.strerror}", "IO") from None
    try:
        m = json.loads(text)
    except json.JSONDecodeError as e:
        raise GraspdError(f"{p}: not valid JSON ({e.msg}); it is written atomically, so something else "
                          f"changed it", "PARSE") from None
    if not isinstance(m, dict) or m.get("format") != FORMAT:
        raise GraspdError(f"{p}: not a graspd dataset manifest (format {m.get('format') if isinstance(m, dict) else None!r})",
                          "PARSE")
    if m.get("version") != VERSION:
        raise GraspdError(f"{p}: dataset manifest version {m.get('version')!r}; this graspd reads version {VERSION}",
                          "PARSE")
    return m


def write_manifest(out_dir, m: dict) -> None:
    write_atomic(Path(out_dir) / MANIFEST, (json.dumps(m, indent=1, allow_nan=False) + "\n").encode())


def shard_ok(out_dir, unit: dict, done: dict) -> bytes | None:
    """The bytes of a completed unit's shard when they match the manifest's checksum, else
    None with a warning naming the shard (missing or corrupt: it is redone, never read)."""
    p = Path(out_dir) / unit["shard"]
    try:
        b = p.read_bytes()
    except FileNotFoundError:
        warnings.warn(f"dataset: the shard {unit['shard']} of completed unit {unit['key']} is missing; redoing it",
                      GraspdWarning, stacklevel=2)
        return None
    if sha256_bytes(b) != done.get("shard_sha256"):
        warnings.warn(f"dataset: the shard {unit['shard']} of unit {unit['key']} fails its checksum (sha256 "
                      f"differs from the manifest's); redoing it", GraspdWarning, stacklevel=2)
        return None
    return b


# ---- lock ------------------------------------------------------------------------------------
def _process_start(pid: int):
    """The start time (clock ticks since boot) of a process on this host, None when it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return int(f.read().rsplit(")", 1)[1].split()[19])
    except (OSError, ValueError, IndexError):
        return None


def _alive(info: dict) -> bool:
    pid = info.get("pid")
    if not isinstance(pid, int):
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    start = _process_start(pid)
    return start is None or info.get("start") in (None, start)  # pid reused by another process: dead


class Lock:
    """DIR/run.lock: an exclusive flock held for the whole run plus {pid, host, start, since}
    for messages and for checks where flock cannot see (another host). acquire() refuses with a
    GraspdError naming the holder; a lock of a dead process on this host is taken over."""

    def __init__(self, out_dir):
        self.path = Path(out_dir) / LOCK
        self.fd = None

    def acquire(self):
        host = socket.gethostname()
        for _ in range(5):
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as e:
                os.close(fd)
                if e.errno not in (errno.EAGAIN, errno.EACCES):
                    raise
                raise GraspdError(f"{self.path.parent} is in use by another run ({self._holder()}); wait for it "
                                  f"to finish or stop it", "BUSY") from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # the holder removed the file as we opened it: try the new one
                os.close(fd)
                continue
            info = self._read(fd)
            if info and info.get("host") not in (None, host):
                os.close(fd)
                raise GraspdError(f"{self.path.parent} is locked by a run on host {info.get('host')!r} (pid "
                                  f"{info.get('pid')}, since {info.get('since')}); if that run is dead, remove "
                                  f"{self.path}", "BUSY")
            if info and _alive(info) and info.get("pid") != os.getpid():
                os.close(fd)  # alive but without the flock: a filesystem without working flock
                raise GraspdError(f"{self.path.parent} is in use by another run ({self._describe(info)})", "BUSY")
            if info:
                warnings.warn(f"dataset: replacing the stale lock of a dead run ({self._describe(info)})",
                              GraspdWarning, stacklevel=2)
            me = dict(pid=os.getpid(), host=host, start=_process_start(os.getpid()),
                      since=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))
            os.ftruncate(fd, 0)
            os.pwrite(fd, json.dumps(me).encode(), 0)
            os.fsync(fd)
            self.fd = fd
            return self
        raise GraspdError(f"could not take {self.path}: it keeps being replaced", "BUSY")

    @staticmethod
    def _read(fd):
        try:
            raw = os.pread(fd, 4096, 0)
            return json.loads(raw) if raw.strip() else None
        except (OSError, ValueError):
            return None

    @staticmethod
    def _describe(info):
        return f"pid {info.get('pid')} on {info.get('host')}, since {info.get('since')}"

    def _holder(self):
        try:
            return self._describe(json.loads(self.path.read_text()))
        except (OSError, ValueError):
            return "holder unknown"

    def release(self):
        if self.fd is not None:
            try:
                self.path.unlink(missing_ok=True)
            finally:
                os.close(self.fd)
                self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
