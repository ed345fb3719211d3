"""Statistics of benchmark outcomes: binomial confidence intervals and robust summaries."""

from __future__ import annotations

import math
from collections.abc import Sequence

#: Two-sided 95 % standard-normal quantile.
Z_95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z_95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    With ``p = k / n`` the interval is ``(c - h, c + h)`` with

    ``c = (p + z^2 / (2 n)) / (1 + z^2 / n)``,
    ``h = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / (4 n^2))``.

    Unlike the normal (Wald) interval it stays inside ``[0, 1]`` and is not degenerate at
    ``k = 0`` or ``k = n`` (e.g. ``0 / 20`` gives ``[0, 0.161]``).

    Args:
        successes: ``k``, ``0 <= k <= n``.
        n: Number of trials; ``n = 0`` gives the uninformative ``(0, 1)``.
        z: Normal quantile (1.96 for a 95 % interval).

    Raises:
        ValueError: ``k`` outside ``[0, n]`` or ``n < 0``.
    """
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n))
    # Clamped so that rounding never puts p outside its own interval (e.g. at k = n).
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def median(values: Sequence[float]) -> float | None:
    """Median of the finite values, ``None`` when there is none."""
    v = sorted(x for x in values if x is not None and math.isfinite(x))
    if not v:
        return None
    mid = len(v) // 2
    return v[mid] if len(v) % 2 else 0.5 * (v[mid - 1] + v[mid])


def quantile(values: Sequence[float], q: float) -> float | None:
    """Linear-interpolation quantile ``q in [0, 1]`` of the finite values (numpy's default)."""
    v = sorted(x for x in values if x is not None and math.isfinite(x))
    if not v:
        return None
    pos = q * (len(v) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (pos - lo) * (v[hi] - v[lo])
