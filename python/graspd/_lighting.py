"""Lighting of graspd.render: the key light's soft shadows and the sky light's ambient occlusion
from light maps (depth maps seen from directional lights, _raster.LightMap), and the screen-space
blur that smooths both on the floor (docs/plots.md)."""

from __future__ import annotations

import numpy as np

from ._raster import LightMap, fibonacci_sphere


def key_light(cam, up, d):
    """The key light's direction: above the camera, to its left."""
    left = -cam.pose[:3, 0]
    k = 1.3 * up + 0.7 * d + 0.6 * left
    return k / np.linalg.norm(k)


def key_light_maps(scene, direction, radius, quality):
    """Light maps of a key light the size of a lamp: directions jittered over a few degrees
    (soft shadows whose penumbra grows with the distance to the occluder), opaque meshes and
    translucent meshes apart."""
    res = max(64, int(320 * quality))
    centre = 0.5 * (scene.lo + scene.hi)
    rad = 1.05 * float(np.linalg.norm(scene.hi - scene.lo)) / 2 + 1e-9
    helper = np.cross(direction, [0.0, 0.0, 1.0] if abs(direction[2]) < 0.9 else [1.0, 0.0, 0.0])
    a = helper / np.linalg.norm(helper)
    b = np.cross(direction, a)
    n = max(1, int(round(7 * quality)))
    out = []
    for t in range(n):
        rr = 0.09 * np.sqrt((t + 0.5) / n) if n > 1 else 0.0  # a disc of directions, evenly spread
        ang = t * np.pi * (3 - np.sqrt(5))
        jd = direction + rr * (np.cos(ang) * a + np.sin(ang) * b)
        out.append(_map_pair(scene, jd, centre, rad, res))
    return out


def _map_pair(scene, direction, centre, rad, res):
    m = LightMap(direction, centre, rad, res)
    m.add(scene.tris[scene.opaque])
    if (~scene.opaque).any():
        m.add(scene.tris[~scene.opaque], translucent=True, alpha=float(scene.rgba[~scene.opaque, 3].mean()))
    return m


def visibility(m, pts, normals, reach=2.5):
    """m.lit of the points within reach map radii of the map's centre (the others: 1)."""
    out = np.ones(len(pts))
    near = np.einsum("ij,ij->i", pts - m.centre, pts - m.centre) < (reach * m.radius) ** 2
    # Offset along the normal as well as toward the light: keeps curved surfaces out of their own shadow.
    out[near] = m.lit(pts[near] + normals[near] * m.texel, 2.0 * m.texel)
    return out


class SkyLight:
    """Light from the whole sky, blocked by the meshes (ambient occlusion): light maps from
    directions spread over the sphere, shared by every view."""

    def __init__(self, scene, up, radius, enabled, quality):
        self.up = up
        n = max(8, int(32 * quality)) if enabled else 0
        self.dirs = fibonacci_sphere(n) if n else np.zeros((0, 3))
        res = max(48, int(112 * quality))
        centre = 0.5 * (scene.lo + scene.hi)
        rad = 1.05 * float(np.linalg.norm(scene.hi - scene.lo)) / 2 + 1e-9
        self.maps = [_map_pair(scene, d, centre, rad, res) for d in self.dirs]

    def irradiance(self, pts, normals):
        """Sky light (n,) reaching each point: 1 for an unblocked surface facing up, 0.35 for one
        facing down (the ground's light)."""
        sky_of = lambda d: 0.35 + 0.65 * np.clip(0.5 + 0.5 * (d @ self.up), 0, 1)  # noqa: E731
        if not len(self.dirs):
            return sky_of(normals)
        num = np.zeros(len(pts))
        den = np.zeros(len(pts))
        for d, pair in zip(self.dirs, self.maps):
            cos = np.clip(normals @ d, 0, None)
            sel = cos > 0
            if not sel.any():
                continue
            vis = np.zeros(len(pts))
            vis[sel] = visibility(pair, pts[sel], normals[sel], reach=1.6)
            num += cos * vis * sky_of(d)
            den += cos
        return np.where(den > 0, num / np.maximum(den, 1e-12), 0.0) * (0.55 + 0.45 * sky_of(normals))


def blur_on(values, pix, W, H, r):
    """values (n,) at distinct pixels pix, box-blurred twice (about a Gaussian) over a (2 r + 1)
    square among those pixels only (the others do not bleed in)."""
    img, mask = np.zeros(W * H), np.zeros(W * H)
    img[pix], mask[pix] = values, 1.0
    img, mask = img.reshape(H, W), mask.reshape(H, W)
    for _ in range(2):
        img, mask = _box(img, r), _box(mask, r)
    return (img / np.maximum(mask, 1e-12)).reshape(-1)[pix]


def _box(a, r):
    """Mean over a (2 r + 1) square (edges clamped), by cumulative sums along each axis."""
    for axis in (0, 1):
        n = a.shape[axis]
        c = np.cumsum(np.pad(a, [(r + 1, r) if k == axis else (0, 0) for k in range(2)], mode="edge"), axis=axis)
        hi = np.take(c, np.arange(2 * r + 1, n + 2 * r + 1), axis=axis)
        lo = np.take(c, np.arange(0, n), axis=axis)
        a = (hi - lo) / (2 * r + 1)
    return a
