"""Test helpers for grid files (docs/sdf.md#file-format): an independent CRC-32C, and a file
rewritten without its mesh (the only way to get a grid without one)."""

import struct

HEADER = 144  # bytes from the magic to unreliable_line_fraction


def _table():
    t = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ (0x82F63B78 if c & 1 else 0)
        t.append(c)
    return t


_T = _table()


def crc32c(data: bytes) -> int:
    c = 0xFFFFFFFF
    for b in data:
        c = (c >> 8) ^ _T[(c ^ b) & 0xFF]
    return c ^ 0xFFFFFFFF


def sections(path):
    """(bytes, version, number of grid values, mesh_nv, mesh_nf, stored crc) of a version-2 file."""
    b = open(path, "rb").read()
    version = struct.unpack_from("<I", b, 8)[0]
    dims = struct.unpack_from("<3q", b, 16)
    n = dims[0] * dims[1] * dims[2]
    nv, nf = struct.unpack_from("<2q", b, HEADER + 4 * n)
    return b, version, n, nv, nf, struct.unpack_from("<I", b, len(b) - 4)[0]


def without_mesh(path, out):
    """Write `path` to `out` with an empty mesh (0, 0) and its checksum recomputed."""
    b, _, n, _, _, _ = sections(path)
    body = b[:HEADER + 4 * n] + struct.pack("<2q", 0, 0)
    open(out, "wb").write(body + struct.pack("<I", crc32c(body)))
    return out
