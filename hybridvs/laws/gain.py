"""Gain schedules and velocity saturation."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hybridvs.config import GainConfig, SaturationConfig

FloatArray = NDArray[np.float64]


def gain_value(cfg: GainConfig, error: FloatArray) -> FloatArray:
    """``lambda(x) = a exp(-b x) + c`` with ``x = |e|_inf`` (constant: ``a = 0, c = value``).

    Args:
        cfg: Gain configuration.
        error: Error vectors ``(..., m)``.

    Returns:
        Gains ``(...)``.
    """
    a, b, c = cfg.coefficients()
    if a == 0.0:
        return np.full(error.shape[:-1], c)
    x = np.max(np.abs(error), axis=-1, initial=0.0)
    return a * np.exp(-b * x) + c


def saturate(v: FloatArray, cfg: SaturationConfig | None) -> FloatArray:
    """Scale whole twists ``(..., 6)`` by one factor so every component is within its limit.

    ``v_sat = v * min(1, min_i(vmax_i / |v_i|))`` with ``vmax = [vl]*3 + [va]*3`` (ViSP's
    ``vpRobot::saturateVelocities``), which keeps the twist's direction.
    """
    if cfg is None:
        return v
    vmax = np.array([cfg.max_linear_m_s] * 3 + [cfg.max_angular_rad_s] * 3)
    with np.errstate(divide="ignore"):
        ratio = np.where(np.abs(v) > vmax, vmax / np.abs(v), 1.0)
    return v * np.min(ratio, axis=-1, keepdims=True)
