"""A triangle rasteriser in numpy for graspd.render: fragments (every pixel a triangle covers,
with depth and barycentric coordinates) and depth maps of directional lights.

Screen coordinates: x right, y down [px], pixel centres at integer coordinates (pixel (r, c) at
x = c, y = r, as graspd.depth's cameras); z is the depth along the view [m]."""

from __future__ import annotations

import numpy as np

#: Fragments generated per chunk of triangles (bounds the memory of one pass: ~100 B each).
_CHUNK = 2_000_000


class Fragments:
    """Every (pixel, triangle) pair a rasterisation covers: pix (k,) flat pixel index
    (row * width + col), z (k,) depth [m], tri (k,) triangle index, bary (k, 3) perspective-correct
    barycentric weights of the triangle's corners."""

    def __init__(self, pix, z, tri, bary):
        self.pix, self.z, self.tri, self.bary = pix, z, tri, bary

    def __len__(self):
        return len(self.pix)


def rasterize(xy, z, width, height, perspective=True):
    """Fragments of triangles given by their corners in screen space.

    xy (T, 3, 2) [px], z (T, 3) depth [m] (> 0 for a perspective camera; triangles with a corner
    at z <= 0 are dropped). perspective: interpolate 1/z (a pinhole camera) rather than z (an
    orthographic one)."""
    xy = np.asarray(xy, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    ok = np.all(np.isfinite(xy), axis=(1, 2)) & np.all(np.isfinite(z), axis=1)
    if perspective:
        ok &= np.all(z > 0, axis=1)
    x0 = np.ceil(xy[..., 0].min(1)).clip(0, width)
    x1 = np.floor(xy[..., 0].max(1)).clip(-1, width - 1)
    y0 = np.ceil(xy[..., 1].min(1)).clip(0, height)
    y1 = np.floor(xy[..., 1].max(1)).clip(-1, height - 1)
    a, b, c = xy[:, 0], xy[:, 1], xy[:, 2]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    ok &= np.abs(area) > 1e-12
    nx = np.where(ok, x1 - x0 + 1, 0).clip(0).astype(np.int64)
    ny = np.where(ok, y1 - y0 + 1, 0).clip(0).astype(np.int64)
    counts = nx * ny
    tris = np.nonzero(counts)[0]
    out = []
    start = 0
    cum = np.cumsum(counts[tris])
    while start < len(tris):
        base = cum[start - 1] if start else 0
        stop = max(start + 1, int(np.searchsorted(cum, base + _CHUNK, side="right")))
        sel = tris[start:stop]
        out.append(_chunk(sel, counts[sel], nx[sel], x0[sel], y0[sel], xy, z, area, width, perspective))
        start = stop
    if not out:
        e = np.empty(0)
        return Fragments(e.astype(np.int64), e, e.astype(np.int64), np.empty((0, 3)))
    return Fragments(*(np.concatenate([f[i] for f in out]) for i in range(4)))


def _chunk(sel, counts, nx, x0, y0, xy, z, area, width, perspective):
    tri = np.repeat(sel, counts)
    offs = np.repeat(np.cumsum(counts) - counts, counts)
    local = np.arange(len(tri)) - offs
    nxr = np.repeat(nx, counts)
    px = np.repeat(x0, counts) + local % nxr
    py = np.repeat(y0, counts) + local // nxr
    p = xy[tri]
    # Edge functions: w_i is the signed area of the sub-triangle opposite corner i.
    w0 = (p[:, 1, 0] - px) * (p[:, 2, 1] - py) - (p[:, 2, 0] - px) * (p[:, 1, 1] - py)
    w1 = (p[:, 2, 0] - px) * (p[:, 0, 1] - py) - (p[:, 0, 0] - px) * (p[:, 2, 1] - py)
    w2 = (p[:, 0, 0] - px) * (p[:, 1, 1] - py) - (p[:, 1, 0] - px) * (p[:, 0, 1] - py)
    w = np.stack([w0, w1, w2], axis=1) / area[tri, None]
    inside = np.all(w >= -1e-9, axis=1)
    tri, w, px, py = tri[inside], w[inside], px[inside], py[inside]
    zt = z[tri]
    if perspective:
        inv = w / zt
        s = inv.sum(1)
        depth = 1.0 / s
        bary = inv / s[:, None]
    else:
        depth = (w * zt).sum(1)
        bary = w
    return (py * width + px).astype(np.int64), depth, tri, bary


class Camera:
    """A pinhole camera: pose (4, 4) camera-to-world (OpenCV axes: x right, y down, z forward),
    fy [px] focal length, width x height [px]."""

    def __init__(self, pose, fy, width, height):
        self.pose, self.fy, self.width, self.height = np.asarray(pose, float), float(fy), int(width), int(height)
        self.eye = self.pose[:3, 3]

    def project(self, pts):
        """World points (n, 3) -> screen xy (n, 2) [px], depth (n,) [m]."""
        R, t = self.pose[:3, :3], self.pose[:3, 3]
        c = (np.asarray(pts, float) - t) @ R
        z = c[:, 2]
        zs = np.where(np.abs(z) > 1e-12, z, 1e-12)
        xy = np.stack([self.fy * c[:, 0] / zs + (self.width - 1) / 2, self.fy * c[:, 1] / zs + (self.height - 1) / 2], 1)
        return xy, z


class LightMap:
    """The depth maps of a directional light: what is nearest the light over a square of the
    plane facing it, for opaque and for translucent triangles apart. direction (3) points from
    the scene toward the light; centre (3), radius [m]: the sphere the map covers; res texels a
    side."""

    def __init__(self, direction, centre, radius, res):
        d = np.asarray(direction, float)
        d = d / np.linalg.norm(d)
        helper = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        u = np.cross(helper, d)
        u /= np.linalg.norm(u)
        self.d = d
        self.centre, self.radius, self.res = np.asarray(centre, float), float(radius), int(res)
        self.texel = 2 * self.radius / self.res
        # Texel coordinates x, y and height p . d of a point p: (p - centre) @ basis + offset.
        self.basis = np.stack([u / self.texel, np.cross(d, u) / self.texel, d], 1)
        self.offset = np.array([self.radius / self.texel - 0.5, self.radius / self.texel - 0.5, 0.0])
        self.opaque = np.full(self.res * self.res, -np.inf)  # largest height per texel
        self.translucent = np.full(self.res * self.res, -np.inf)
        self.alpha = 0.0  # opacity of the translucent triangles' shadow

    def coords(self, pts):
        return (np.asarray(pts, float) - self.centre) @ self.basis + self.offset

    def add(self, tri_pts, translucent=False, alpha=1.0):
        """Rasterise triangles (T, 3, 3) [m] into the map."""
        if len(tri_pts) == 0:
            return
        c = self.coords(np.asarray(tri_pts, float).reshape(-1, 3)).reshape(-1, 3, 3)
        fr = rasterize(c[..., :2], c[..., 2], self.res, self.res, perspective=False)
        np.maximum.at(self.translucent if translucent else self.opaque, fr.pix, fr.z)
        if translucent:
            self.alpha = float(alpha)

    def lit(self, pts, bias):
        """Share (n,) of the light reaching each point, filtered bilinearly over the 2 x 2 texels
        around it: per texel 1 where nothing is nearer the light by more than bias [m], 1 - alpha
        where only translucent triangles are, 0 where an opaque one is."""
        c = self.coords(pts)
        fx, fy = np.floor(c[:, 0]), np.floor(c[:, 1])
        tx, ty = c[:, 0] - fx, c[:, 1] - fy
        ix, iy = fx.astype(np.int64), fy.astype(np.int64)
        h = c[:, 2] + bias
        acc = np.zeros(len(h))
        for dy, dx, wgt in ((0, 0, (1 - tx) * (1 - ty)), (0, 1, tx * (1 - ty)), (1, 0, (1 - tx) * ty), (1, 1, tx * ty)):
            x, y = ix + dx, iy + dy
            inb = (x >= 0) & (x < self.res) & (y >= 0) & (y < self.res)
            flat = np.where(inb, y * self.res + x, 0)
            lit = np.where(inb & (self.opaque[flat] > h), 0.0, 1.0)
            if self.alpha > 0:
                lit *= np.where(inb & (self.translucent[flat] > h), 1.0 - self.alpha, 1.0)
            acc += wgt * lit
        return acc


def fibonacci_sphere(n):
    """n unit directions (n, 3) spread evenly over the sphere."""
    k = np.arange(n) + 0.5
    zc = 1 - 2 * k / n
    r = np.sqrt(1 - zc * zc)
    phi = k * np.pi * (3 - np.sqrt(5))
    return np.stack([r * np.cos(phi), r * np.sin(phi), zc], 1)


def look_at(eye, target, up):
    """Camera-to-world pose (4, 4) of a camera at eye [m] looking at target, image rows running
    against up (OpenCV axes)."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    zc = target - eye
    zc /= np.linalg.norm(zc)
    x = np.cross(zc, up)
    if np.linalg.norm(x) < 1e-9:  # looking along up: any sideways axis
        x = np.cross(zc, [1.0, 0.0, 0.0] if abs(zc[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(zc, x), zc, eye
    return T
