"""A dependency-free PNG reader for depth images and segmentation masks (`graspd_cli fuse`,
docs/depth.md): exact integer samples, no conversion to 8 bits.

Greyscale of 1, 2, 4, 8 or 16 bits and palette images (the index) come back as (H, W);
greyscale + alpha, RGB and RGBA as (H, W, C) with every channel, alpha last. Interlaced
(Adam7) files are refused with a message."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}  # colour type -> samples per pixel


def read_png(path):
    """The samples of a PNG file: uint16 for 16-bit files, uint8 otherwise; (H, W) for one
    channel (greyscale, palette index), (H, W, C) for more. Raises ValueError naming the file."""
    data = Path(path).read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG file")
    pos, idat, hdr = 8, [], None
    while pos + 8 <= len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if len(body) < n:
            raise ValueError(f"{path}: truncated PNG ({kind.decode('latin-1')} chunk)")
        pos += 12 + n
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if hdr is None:
        raise ValueError(f"{path}: no IHDR chunk")
    W, H, bits, ctype, _, _, interlace = hdr
    if ctype not in _CHANNELS or bits not in (1, 2, 4, 8, 16) or (ctype in (2, 4, 6) and bits < 8) or \
            (ctype == 3 and bits == 16):
        raise ValueError(f"{path}: unsupported PNG (colour type {ctype}, {bits} bits)")
    if interlace:
        raise ValueError(f"{path}: interlaced (Adam7) PNGs are not read; save it without interlacing")
    ch = _CHANNELS[ctype]
    try:
        raw = zlib.decompress(b"".join(idat))
    except zlib.error as e:
        raise ValueError(f"{path}: corrupt PNG image data ({e})") from None
    stride = (W * ch * bits + 7) // 8
    if len(raw) < H * (stride + 1):
        raise ValueError(f"{path}: truncated PNG image data ({len(raw)} of {H * (stride + 1)} bytes)")
    bpp = max(1, ch * bits // 8)  # bytes per pixel for the filters
    out = np.empty((H, stride), dtype=np.uint8)
    prev = bytearray(stride)
    for r in range(H):
        f = raw[r * (stride + 1)]
        line = raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)]
        if f > 4:
            raise ValueError(f"{path}: bad PNG filter type {f} in row {r}")
        cur = _unfilter(f, line, prev, bpp)
        out[r] = np.frombuffer(bytes(cur), dtype=np.uint8)
        prev = cur
    if bits == 16:
        img = out.reshape(H, W * ch, 2).astype(np.uint16)
        img = (img[..., 0] << 8) | img[..., 1]
    elif bits == 8:
        img = out
    else:  # 1, 2, 4 bits, most significant first
        img = np.unpackbits(out, axis=1, bitorder="big").reshape(H, stride * 8 // bits, bits)
        img = (img * (1 << np.arange(bits - 1, -1, -1, dtype=np.uint8))).sum(axis=2, dtype=np.uint8)[:, :W]
    return img.reshape(H, W) if ch == 1 else img.reshape(H, W, ch)


def _unfilter(f, line, prev, bpp):
    """One row without its PNG filter (0 none, 1 sub, 2 up, 3 average, 4 Paeth) as a bytearray."""
    if f == 0:
        return bytearray(line)
    if f == 2:
        return bytearray(((np.frombuffer(line, np.uint8).astype(np.uint16) + np.frombuffer(bytes(prev), np.uint8))
                          & 255).astype(np.uint8).tobytes())
    if f == 1:  # a running sum along each byte lane
        a = np.frombuffer(line, np.uint8).astype(np.int64)
        pad = (-len(a)) % bpp
        lanes = np.concatenate([a, np.zeros(pad, np.int64)]).reshape(-1, bpp)
        return bytearray((np.cumsum(lanes, axis=0) & 255).astype(np.uint8).ravel()[:len(a)].tobytes())
    cur = bytearray(line)
    n = len(cur)
    if f == 3:
        for i in range(min(bpp, n)):
            cur[i] = (cur[i] + (prev[i] >> 1)) & 255
        for i in range(bpp, n):
            cur[i] = (cur[i] + ((cur[i - bpp] + prev[i]) >> 1)) & 255
        return cur
    for i in range(min(bpp, n)):  # Paeth: the left and upper-left neighbours are 0 here
        cur[i] = (cur[i] + prev[i]) & 255
    for i in range(bpp, n):
        a, b, c = cur[i - bpp], prev[i], prev[i - bpp]
        pa, pb = b - c, a - c
        pc = pa + pb
        pa, pb, pc = abs(pa), abs(pb), abs(pc)
        cur[i] = (cur[i] + (a if pa <= pb and pa <= pc else (b if pb <= pc else c))) & 255
    return cur
