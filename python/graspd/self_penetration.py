"""Hand-hand overlap measured on the link meshes (the ``self_penetration`` metric).

For every self-collision pair of the hand (Hand.self_collision_pairs: links of different,
non-adjacent bodies that do not overlap by design, plus the user's extra pairs), points on each
link's mesh (its vertices and area-weighted samples about SPACING apart) are tested against the
other link's exact mesh (graspd.ExactMesh signed distance). The depth of the deepest point inside
the other link, over all pairs and both directions, is the self-penetration [m]; 0 when none is
inside. See docs/evaluation.md.
"""

from __future__ import annotations

import numpy as np

from .mesh import ExactMesh
from .sampling import samples_per_triangle, sample_triangles, triangle_areas_normals

SPACING = 1e-3  #: [m] about this far apart: the surface samples of each link
CELL = 5e-3  #: [m] the samples are grouped by cells of this size; a group's sphere is tested first


class SelfPenetration:
    """The per-hand part (link meshes, surface samples, bounding spheres), built once; call it
    with link transforms T (num_links, 4, 4) (Hand.link_poses_batch) to get the depth [m]."""

    def __init__(self, hand, link_meshes=None, spacing=SPACING, seed=0):
        self.meshes = {}
        for i in range(hand.num_links):
            if link_meshes is not None and i in link_meshes:
                self.meshes[i] = link_meshes[i]
            elif link_meshes is None:
                v, f = hand.link_mesh(i)
                if len(f):
                    self.meshes[i] = ExactMesh(v, f)
        rng = np.random.default_rng(seed)
        self.points, self.center, self.radius = {}, {}, {}
        self.groups, self.group_center, self.group_radius = {}, {}, {}
        for i, m in self.meshes.items():
            v, f = m.vertices, m.faces
            a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
            area, _ = triangle_areas_normals(a, b, c)
            p, _ = sample_triangles(a, b, c, samples_per_triangle(area, spacing * spacing, 1.0), rng)
            pts = np.concatenate([v, p])
            key = np.floor(pts / CELL).astype(np.int64)
            order = np.lexsort(key.T)
            pts, key = pts[order], key[order]
            start = np.flatnonzero(np.r_[True, np.any(key[1:] != key[:-1], axis=1)])
            self.points[i] = pts
            self.groups[i] = start  # the points of group g are [start[g], start[g + 1])
            ends = np.r_[start[1:], len(pts)]
            self.group_center[i] = np.add.reduceat(pts, start) / (ends - start)[:, None]
            self.group_radius[i] = np.maximum.reduceat(np.linalg.norm(pts - np.repeat(self.group_center[i], ends - start,
                                                                                      axis=0), axis=1), start)
            lo, hi = m.bounds
            self.center[i] = 0.5 * (lo + hi)
            self.radius[i] = float(np.max(np.linalg.norm(v - self.center[i], axis=1)))
        name = {n: k for k, n in enumerate(hand.link_names)}
        self.pairs = [(name[a], name[b]) for a, b in hand.self_collision_pairs
                      if name[a] in self.meshes and name[b] in self.meshes]

    def depth(self, T):
        """Deepest point of one link's mesh inside another's [m] (>= 0) at link transforms T."""
        T = np.asarray(T, dtype=np.float64)
        worst = 0.0
        centers = {i: T[i, :3, :3] @ c + T[i, :3, 3] for i, c in self.center.items()}
        for a, b in self.pairs:
            if np.linalg.norm(centers[a] - centers[b]) > self.radius[a] + self.radius[b]:
                continue
            for s, t in ((a, b), (b, a)):
                worst = max(worst, self._inside(T, s, t))
        return worst

    def _inside(self, T, s, t):
        # points of link s in the frame of link t: the groups whose spheres reach t's bounding
        # box, of those the points inside the box, their exact distance to t's mesh
        R = T[t, :3, :3].T @ T[s, :3, :3]
        off = T[t, :3, :3].T @ (T[s, :3, 3] - T[t, :3, 3])
        lo, hi = self.meshes[t].bounds
        c = self.group_center[s] @ R.T + off
        r = self.group_radius[s][:, None]
        near = np.flatnonzero(np.all((c + r >= lo) & (c - r <= hi), axis=1))
        if not len(near):
            return 0.0
        start = self.groups[s]
        ends = np.r_[start[1:], len(self.points[s])]
        idx = np.concatenate([np.arange(start[g], ends[g]) for g in near])
        p = self.points[s][idx] @ R.T + off
        sel = np.all((p >= lo) & (p <= hi), axis=1)
        if not sel.any():
            return 0.0
        return max(0.0, float(-np.min(self.meshes[t].signed_distance(p[sel]))))


def self_penetration(hand, base_pose, q, **kw):
    """Hand-hand overlap [m] of one configuration (base_pose (7), q (num_dofs,)); builds the
    per-hand part each call (use SelfPenetration for many configurations)."""
    return SelfPenetration(hand, **kw).depth(hand.link_poses_batch(base_pose, q))
