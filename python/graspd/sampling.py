"""Surface sampling shared by the evaluation metrics (graspd.metrics): area-weighted points
on triangles and farthest-point selection. Deterministic for a generator state; the counts and
the order of the random draws are part of the metrics' definition (docs/evaluation.md)."""

from __future__ import annotations

import numpy as np


def triangle_areas_normals(a, b, c):
    """Areas (m) [m^2] and unit normals (m, 3) (right-handed a -> b -> c) of triangles with
    corners a, b, c (m, 3) [m]; a degenerate triangle's normal is 0."""
    cr = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cr, axis=1)
    return area, cr / np.maximum(2 * area, 1e-300)[:, None]


def samples_per_triangle(area, cell_area, density):
    """Area-weighted sample counts (m) int64: ceil(area / cell_area * density), at least 1.
    area (m) [m^2], cell_area [m^2]. (The small slack keeps the counts, and so the random
    stream, the same when rounding moves an area across an integer.)"""
    return np.maximum(1, np.ceil(area / cell_area * density - 1e-6)).astype(np.int64)


def sample_triangles(a, b, c, counts, rng):
    """counts[i] points uniform on triangle i (corners a, b, c (m, 3) [m]): points
    (sum(counts), 3) [m] in triangle order and the triangle of each (sum(counts),). Draws
    two uniform arrays from rng (r1 then r2, one value per point each) and folds r1 + r2 > 1
    back into the triangle."""
    idx = np.repeat(np.arange(len(a)), counts)
    r1, r2 = rng.random(len(idx)), rng.random(len(idx))
    flip = r1 + r2 > 1
    r1[flip], r2[flip] = 1 - r1[flip], 1 - r2[flip]
    return a[idx] + r1[:, None] * (b - a)[idx] + r2[:, None] * (c - a)[idx], idx


def farthest_points(points, max_count, min_distance):
    """Farthest-point selection from points (m, 3) [m], m >= 1: indices (list), starting at
    point 0, each next one the farthest from those chosen, until max_count are chosen or the
    farthest is closer than min_distance [m]. Distances only: the choice moves with the
    points under a rigid motion."""
    chosen = [0]
    dmin = np.linalg.norm(points - points[0], axis=1)
    while len(chosen) < max_count:
        i = int(np.argmax(dmin))
        if dmin[i] < min_distance:
            break
        chosen.append(i)
        dmin = np.minimum(dmin, np.linalg.norm(points - points[i], axis=1))
    return chosen
