"""Batched pseudo-inverse solves used by the control laws."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def pinv_solve(
    J: FloatArray, e: FloatArray, threshold: float = 1e-6, damping: float = 0.0
) -> FloatArray:
    """``J^+ e`` through the SVD ``J = U diag(s) V^T``, batched.

    ``J^+ = V diag(g(s)) U^T`` with ``g(s) = 1/s`` for ``s > threshold * s_max`` and 0 otherwise
    (ViSP's ``vpMatrix::pseudoInverse`` rule); with ``damping = mu > 0``,
    ``g(s) = s / (s^2 + mu^2)`` (damped least squares), still zero below the threshold.

    Args:
        J: Matrices ``(..., m, n)``.
        e: Vectors ``(..., m)``.
        threshold: Relative singular-value cut-off.
        damping: Damping factor ``mu``.

    Returns:
        ``(..., n)``.
    """
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    drop = s <= threshold * s[..., :1]
    safe = s + drop  # dropped values become s + 1 > 0, then zeroed by ~drop
    g = ~drop * (safe / (safe * safe + damping * damping))
    Ute = (e[..., None, :] @ U)[..., 0, :]
    return (Vt.swapaxes(-1, -2) @ (g * Ute)[..., None])[..., 0]


def transpose_solve(J: FloatArray, e: FloatArray) -> FloatArray:
    """``J^T e``, batched: ``(..., m, n), (..., m) -> (..., n)``."""
    return (e[..., None, :] @ J)[..., 0, :]
