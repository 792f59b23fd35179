"""How sure a hold rate is, and whether a change of setting changed it (docs/results.md#reading-the-tables).

A hold rate over 40 grasps moves by several grasps from one draw of seeds to the next, so a
comparison of two settings on the same grasps (the same hand, objects and seeds) counts the
grasps each one alone holds and asks how likely so lopsided a split is by chance: the exact
McNemar test (a two-sided binomial test on the discordant pairs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def wilson_interval(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval (lo, hi) of a rate of k successes in n trials (95% by default);
    (0, 1) for n = 0."""
    if n < 0 or k < 0 or k > n:
        raise ValueError(f"need 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return 0.0, 1.0
    if k == n:  # the closed form rounds to just below 1
        return n / (n + z * z), 1.0
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def mcnemar_exact(gained: int, lost: int) -> float:
    """Two-sided exact McNemar p-value: the chance of a split of the gained + lost discordant
    pairs at least as uneven as this one when either way is equally likely (1 for none)."""
    if gained < 0 or lost < 0:
        raise ValueError("counts must be >= 0")
    m = gained + lost
    if m == 0:
        return 1.0
    k = min(gained, lost)
    tail = sum(math.comb(m, i) for i in range(k + 1)) / 2.0**m
    return min(1.0, 2 * tail)


@dataclass
class Paired:
    """Two settings on the same grasps: n pairs, holds of each, gained (only b holds), lost
    (only a holds), the McNemar p-value and each rate's 95% Wilson interval."""

    n: int
    holds_a: int
    holds_b: int
    gained: int
    lost: int
    p: float
    interval_a: tuple[float, float]
    interval_b: tuple[float, float]


def paired(a: dict, b: dict) -> Paired:
    """Compare verdicts a and b ({key: bool}, e.g. (object, grasp id) -> held) over their
    common keys."""
    keys = sorted(set(a) & set(b))
    ha = sum(bool(a[k]) for k in keys)
    hb = sum(bool(b[k]) for k in keys)
    gained = sum(bool(b[k]) and not bool(a[k]) for k in keys)
    lost = sum(bool(a[k]) and not bool(b[k]) for k in keys)
    n = len(keys)
    return Paired(n, ha, hb, gained, lost, mcnemar_exact(gained, lost), wilson_interval(ha, n), wilson_interval(hb, n))
