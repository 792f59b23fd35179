"""Pictures of grasps, rendered in numpy (no screen, no GPU, no dependency beyond numpy and
trimesh): smooth shading with a key light casting soft shadows, sky light with ambient occlusion,
translucent surfaces composited in depth order, a floor that catches the shadows, and several
views side by side (docs/plots.md)."""

from __future__ import annotations

import os
import struct
import zlib

import numpy as np

from ._capi import GraspdError
from ._lighting import SkyLight, blur_on, key_light, key_light_maps, visibility
from ._raster import Camera, look_at, rasterize

#: Colours (r, g, b, a) in [0, 1] of render_grasp's parts.
HAND_RGBA = (0.62, 0.64, 0.70, 1.0)
OBJECT_RGBA = (0.95, 0.55, 0.20, 0.45)
CONTACT_RGBA = (0.10, 0.45, 0.95, 1.0)  # contact points within contact_tol of the surface
PENETRATION_RGBA = (0.85, 0.10, 0.10, 1.0)  # contact points deeper inside the object than contact_tol

_FLOOR = np.array([0.80, 0.80, 0.79])
_CREASE_DEG = 35.0  # corners whose faces meet at a sharper angle keep apart normals


def write_png(path, rgb):
    """Write an (h, w, 3) uint8 image as PNG (zlib from the standard library)."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def corner_normals(v, f, crease_deg=_CREASE_DEG):
    """Unit normals (m, 3, 3) at each face's corners: the area-weighted mean of the normals of the
    faces around the corner's vertex (vertices at one position count as one) that meet the
    corner's face at less than crease_deg; flat faces and sharp edges stay sharp."""
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])  # length: twice the area
    un = fn / np.maximum(np.linalg.norm(fn, axis=1, keepdims=True), 1e-30)
    span = float(np.ptp(v, axis=0).max()) if len(v) else 1.0
    _, vid = np.unique(np.round(v / (span * 1e-7 + 1e-300)), axis=0, return_inverse=True)
    cv = vid.reshape(-1)[f].reshape(-1)  # merged vertex of each corner (3m,)
    cf = np.repeat(np.arange(len(f)), 3)
    order = np.argsort(cv, kind="stable")
    cnt = np.bincount(cv, minlength=vid.max() + 1 if len(vid) else 0)
    start = np.cumsum(cnt) - cnt
    size = cnt[cv]  # corners sharing each corner's vertex
    rep = np.repeat(np.arange(len(cv)), size)
    partner = order[np.repeat(start[cv], size) + (np.arange(len(rep)) - np.repeat(np.cumsum(size) - size, size))]
    keep = np.einsum("ij,ij->i", un[cf[rep]], un[cf[partner]]) > np.cos(np.radians(crease_deg))
    acc = np.zeros((len(cv), 3))
    np.add.at(acc, rep[keep], fn[cf[partner[keep]]])
    acc /= np.maximum(np.linalg.norm(acc, axis=1, keepdims=True), 1e-30)
    return acc.reshape(-1, 3, 3)


class _Scene:
    """The meshes of one picture, flattened: triangle corners (T, 3, 3) [m], corner normals,
    colour and alpha per triangle."""

    def __init__(self, meshes):
        tris, norms, rgba = [], [], []
        for k, item in enumerate(meshes):
            try:
                v, f, c = item
            except (TypeError, ValueError):
                raise GraspdError(f"render_meshes: meshes[{k}] is not (vertices, faces, rgba)") from None
            v = np.asarray(v, dtype=np.float64)
            f = np.asarray(f, dtype=np.int64)
            c = np.asarray(c, dtype=np.float64).reshape(-1)
            if len(f) == 0:
                continue
            if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or c.shape not in ((3,), (4,)):
                raise GraspdError(f"render_meshes: meshes[{k}] needs vertices (n, 3), faces (m, 3) and rgba (4); "
                                  f"got {v.shape}, {f.shape}, {c.shape}")
            if f.min() < 0 or f.max() >= len(v) or not np.all(np.isfinite(v)):
                raise GraspdError(f"render_meshes: meshes[{k}] has a face index outside its {len(v)} vertices "
                                  f"or a vertex that is not finite")
            tris.append(v[f])
            norms.append(corner_normals(v, f))
            rgba.append(np.tile(np.r_[c[:3], c[3] if len(c) == 4 else 1.0].clip(0, 1), (len(f), 1)))
        if not tris:
            raise GraspdError("nothing to render")
        self.tris, self.norms, self.rgba = np.concatenate(tris), np.concatenate(norms), np.concatenate(rgba)
        self.opaque = self.rgba[:, 3] >= 0.999
        pts = self.tris.reshape(-1, 3)
        self.lo, self.hi = pts.min(0), pts.max(0)


def render_meshes(meshes, path, size=(640, 480), view_dir=(1.0, -1.2, 0.8), distance_scale=2.2, *, views=None,
                  up=(0.0, 0.0, 1.0), floor=True, shadows=True, ambient_occlusion=True, frame=None, quality=1.0):
    """Render [(vertices (n, 3) [m], faces (m, 3), rgba (4))] to a PNG; returns the image
    (h, w * len(views), 3) uint8. An alpha below 1 makes a mesh translucent.

    size (w, h) [px] of each view. The camera looks at the centre of all meshes (or frame =
    (centre (3), radius) [m], to keep one framing across pictures) from each view direction, far
    enough to see them all (distance_scale radii). views: None (view_dir alone), an int n (n
    views around `up`, the first from view_dir) or a list of directions. floor: a floor below the
    meshes (along -up) that catches their shadows; shadows: the key light's soft shadows;
    ambient_occlusion: sky light blocked by the meshes; quality scales the light maps' texels and
    directions (below 1: faster, coarser). path None: write nothing."""
    scene = _Scene(meshes)
    up = np.asarray(up, dtype=np.float64)
    up /= np.linalg.norm(up)
    if frame is None:
        centre, radius = 0.5 * (scene.lo + scene.hi), float(np.linalg.norm(scene.hi - scene.lo)) / 2
    else:
        centre, radius = np.asarray(frame[0], dtype=np.float64), float(frame[1])
    radius = max(radius, 1e-6)
    dirs = _view_dirs(view_dir, views, up)
    w, h = (int(s) for s in size)
    if w < 1 or h < 1:
        raise GraspdError(f"render_meshes: size must be positive, got {size}")
    floor_h = float(scene.tris.reshape(-1, 3).dot(up).min()) - 1e-3 * radius if floor else None
    sky = SkyLight(scene, up, radius, ambient_occlusion, quality)
    images = []
    for d in dirs:
        eye = centre + d * radius * distance_scale
        cam = Camera(look_at(eye, centre, up), 0.5 * h / np.tan(np.radians(22.5)), w, h)
        key = key_light(cam, up, d)
        maps = key_light_maps(scene, key, radius, quality) if shadows else None
        images.append(_draw(scene, cam, up, key, maps, sky, floor_h, centre, radius))
    rgb = np.concatenate(images, axis=1) if len(images) > 1 else images[0]
    if path is not None:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        write_png(path, rgb)
    return rgb


def _view_dirs(view_dir, views, up):
    d0 = np.asarray(view_dir, dtype=np.float64)
    if not np.linalg.norm(d0) > 0:
        raise GraspdError("render_meshes: view_dir must not be zero")
    if views is None:
        views = [d0]
    elif isinstance(views, (int, np.integer)):
        if views < 1:
            raise GraspdError(f"render_meshes: views must be at least 1, got {views}")
        vert = d0.dot(up) * up
        horiz = d0 - vert
        side = np.cross(up, horiz)
        ang = 2 * np.pi * np.arange(int(views)) / int(views)
        views = [vert + np.cos(a) * horiz + np.sin(a) * side for a in ang]
    out = [np.asarray(v, dtype=np.float64) for v in views]
    if not out or any(not np.linalg.norm(v) > 0 or v.shape != (3,) for v in out):
        raise GraspdError("render_meshes: views must be nonzero 3-vectors")
    return [v / np.linalg.norm(v) for v in out]


def _draw(scene, cam, up, key, maps, sky, floor_h, centre, radius):
    W, H = cam.width, cam.height
    xy, z = cam.project(scene.tris.reshape(-1, 3))
    fr = rasterize(xy.reshape(-1, 3, 2), z.reshape(-1, 3), W, H, perspective=True)
    tri, pix, depth, bary = fr.tri, fr.pix, fr.z, fr.bary
    pos = np.einsum("kc,kcj->kj", bary, scene.tris[tri])
    nrm = np.einsum("kc,kcj->kj", bary, scene.norms[tri])
    rgba = scene.rgba[tri]
    fade = np.ones(len(tri))  # 1: the meshes and the near floor; toward 0 the floor fades into the sky
    # The floor: one fragment per pixel whose ray meets the plane below the meshes.
    rays = _pixel_rays(cam)
    if floor_h is not None:
        denom = rays @ up
        t = (floor_h - cam.eye @ up) / np.where(np.abs(denom) > 1e-12, denom, np.nan)
        fp = np.nonzero(np.isfinite(t) & (t > 0))[0]
        fpos = cam.eye + t[fp, None] * rays[fp]
        fz = (fpos - cam.eye) @ cam.pose[:3, 2]
        pix, depth = np.r_[pix, fp], np.r_[depth, fz]
        pos, nrm = np.r_[pos, fpos], np.r_[nrm, np.tile(up, (len(fp), 1))]
        fade = np.r_[fade, np.clip(1.6 - np.linalg.norm(fpos - centre, axis=1) / (2.2 * radius), 0, 1)]
        rgba = np.r_[rgba, np.tile(np.r_[_FLOOR, 1.0], (len(fp), 1))]
    is_mesh = np.r_[np.ones(len(tri), bool), np.zeros(len(pix) - len(tri), bool)]
    # Front to back per pixel; nothing behind the first opaque fragment matters.
    order = np.lexsort((depth, pix))
    pix, depth, pos, nrm, rgba, fade, is_mesh = (a[order] for a in (pix, depth, pos, nrm, rgba, fade, is_mesh))
    opq = rgba[:, 3] >= 0.999
    first_opq = np.full(W * H, np.inf)
    np.minimum.at(first_opq, pix[opq], depth[opq])
    keep = depth <= first_opq[pix]
    newpix = np.r_[True, pix[1:] != pix[:-1]]
    # Of equal-depth opaque fragments (a shared edge) keep one.
    dup = opq & ~newpix & np.r_[False, opq[:-1]] & np.r_[False, depth[1:] == depth[:-1]]
    keep &= ~dup
    pix, pos, nrm, rgba, fade, is_mesh = (a[keep] for a in (pix, pos, nrm, rgba, fade, is_mesh))
    view = cam.eye - pos
    view /= np.maximum(np.linalg.norm(view, axis=1, keepdims=True), 1e-30)
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-30)
    nrm = np.where((np.einsum("ij,ij->i", nrm, view) < 0)[:, None], -nrm, nrm)  # two-sided
    colour, alpha = _shade(pos, nrm, view, rgba, is_mesh, key, maps, sky, pix, W, H)
    bg = _sky_colour(rays, up)
    colour = fade[:, None] * colour + (1 - fade[:, None]) * bg[pix]
    return _composite(pix, colour, alpha, W, H, bg)


def _pixel_rays(cam):
    c, r = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
    d = np.stack([(c - (cam.width - 1) / 2) / cam.fy, (r - (cam.height - 1) / 2) / cam.fy, np.ones_like(c, float)], -1)
    d = d.reshape(-1, 3) @ cam.pose[:3, :3].T
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _sky_colour(rays, up):
    """The background (W H, 3): white above the horizon, a light grey below."""
    return 0.97 - 0.07 * np.clip(-(rays @ up), 0, 1)[:, None] + np.zeros(3)


def _shade(pos, nrm, view, rgba, is_mesh, key, maps, sky, pix, W, H):
    ndl = np.clip(nrm @ key, 0, None)
    vis = np.ones(len(pos))
    if maps is not None:
        lit = ndl > 0
        acc = np.zeros(int(lit.sum()))
        for pair in maps:
            acc += visibility(pair, pos[lit], nrm[lit])
        vis[lit] = acc / len(maps)
    amb = sky.irradiance(pos, nrm)
    # On the floor (one fragment per pixel) both are smooth: blur them there, which hides the steps
    # between the light maps' directions.
    fl = ~is_mesh
    if fl.any():
        r = max(1, int(round(0.012 * W)))
        vis[fl] = blur_on(vis[fl], pix[fl], W, H, r)
        amb[fl] = blur_on(amb[fl], pix[fl], W, H, 2 * r)
    half = key + view
    half /= np.maximum(np.linalg.norm(half, axis=1, keepdims=True), 1e-30)
    spec = 0.22 * np.clip(np.einsum("ij,ij->i", nrm, half), 0, 1) ** 48 * vis * (ndl > 0) * is_mesh
    fill = 0.12 * np.clip(np.einsum("ij,ij->i", nrm, view), 0, 1)
    base = rgba[:, :3]
    colour = base * (0.50 * amb + 0.72 * ndl * vis + fill)[:, None] + spec[:, None]
    # Translucent surfaces grow denser toward their outline (as glass does), which keeps shape readable.
    a = rgba[:, 3]
    rim = (1 - np.abs(np.einsum("ij,ij->i", nrm, view))) ** 3
    alpha = np.where(a < 0.999, a + (1 - a) * 0.55 * rim, 1.0)
    return colour, alpha


def _composite(pix, colour, alpha, W, H, bg):
    """Front-to-back 'over' of each pixel's fragments onto a soft sky gradient."""
    log_t = np.log(np.clip(1 - alpha, 1e-9, 1))
    cs = np.cumsum(log_t)
    start = np.r_[True, pix[1:] != pix[:-1]]
    idx = np.nonzero(start)[0]
    grp = np.cumsum(start) - 1
    before = cs - log_t - (cs[idx] - log_t[idx])[grp]  # log transmittance in front of each fragment
    wgt = alpha * np.exp(before)
    img = np.zeros((W * H, 3))
    for ch in range(3):
        img[:, ch] = np.bincount(pix, weights=wgt * colour[:, ch], minlength=W * H)
    trans = np.ones(W * H)
    last = np.r_[idx[1:] - 1, len(pix) - 1] if len(idx) else idx
    trans[pix[idx]] = np.exp(cs[last] - (cs[idx] - log_t[idx]))
    img += trans[:, None] * bg
    rgb = np.clip(img, 0, 1) ** (1 / 1.15)  # a slight lift of the mid-tones
    return (rgb.reshape(H, W, 3) * 255 + 0.5).astype(np.uint8)


def render_grasp(hand, object_mesh, grasp, path, size=(480, 400), *, views=3, object_rgba=OBJECT_RGBA,
                 hand_rgba=HAND_RGBA, contacts=True, contact_tol=2e-3, contact_radius=None, **kw):
    """Render the posed hand (grey), the object (orange, translucent) and the hand's contact
    points near the object's surface (blue within contact_tol [m], red deeper inside; dots of
    contact_radius [m], default 0.7% of the largest extent of hand and object together) to a PNG, `views` views side by
    side (render_meshes' keywords apply). Returns the image (h, w * views, 3).

    object_mesh: a trimesh.Trimesh, an ExactMesh or a mesh path (scale 1)."""
    from .evaluate import _as_mesh

    mesh, _ = _as_mesh(object_mesh, 1.0)
    base, q = grasp.base_pose(), hand.q_from_dict(grasp.joint_positions)
    meshes = grasp_meshes(hand, mesh, base, q, object_rgba, hand_rgba, contacts, contact_tol, contact_radius)
    return render_meshes(meshes, path, size, views=views, **kw)


def grasp_meshes(hand, mesh, base, q, object_rgba=OBJECT_RGBA, hand_rgba=HAND_RGBA, contacts=True, contact_tol=2e-3,
                 contact_radius=None):
    """The meshes render_grasp draws for a hand at (base (7), q (num_dofs)) on a trimesh `mesh`."""
    hm = hand.mesh(base, q)
    out = [(np.asarray(mesh.vertices), np.asarray(mesh.faces), object_rgba),
           (np.asarray(hm.vertices), np.asarray(hm.faces), hand_rgba)]
    if contacts:
        if hand.num_points:
            pts = hand.points_world(base, q)
        else:  # a hand loaded without contact points (n_points=0): points spread over its surface
            import trimesh

            pts = trimesh.sample.sample_surface(hm, 3000, seed=0)[0]
        if contact_radius is None:
            allv = np.concatenate([np.asarray(mesh.vertices), np.asarray(hm.vertices)])
            contact_radius = 0.007 * float(np.ptp(allv, axis=0).max())
        out += _contact_dots(np.asarray(pts, dtype=np.float64), mesh, contact_tol, contact_radius)
    return out


def _contact_dots(pts, mesh, tol, radius):
    """Small spheres at the contact points within tol of the surface or inside the object."""
    import trimesh

    from .mesh import ExactMesh

    em = mesh if isinstance(mesh, ExactMesh) else ExactMesh(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    phi = em.signed_distance(pts)
    ball = trimesh.creation.icosphere(subdivisions=1, radius=float(radius))
    out = []
    for sel, rgba in ((np.abs(phi) <= tol, CONTACT_RGBA), (phi < -tol, PENETRATION_RGBA)):
        p = pts[sel]
        if len(p):
            v = (ball.vertices[None] + p[:, None]).reshape(-1, 3)
            f = (ball.faces[None] + len(ball.vertices) * np.arange(len(p))[:, None, None]).reshape(-1, 3)
            out.append((v, f, rgba))
    return out
