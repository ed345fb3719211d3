"""Odometry fault model: the camera motion as the tracker's prediction receives it.

The true (or commanded) camera twist ``u`` held over ``dt`` is corrupted as

    u_meas = u + b + n,    n ~ N(0, diag(s_lin^2 I3, s_ang^2 I3)),

with ``b`` the constant bias (drift) and ``n`` white noise drawn per period from a
:class:`numpy.random.Generator` seeded explicitly (never the global RNG). A measured pose
increment ``c_prev_T_c`` is first converted to its twist ``log6(c_prev_T_c) / dt``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hybridvs.geometry import exp6, log6
from hybridvs.modelfree.config import ModelFreeConfig

FloatArray = NDArray[np.float64]


class Odometry:
    """Corrupts camera motions with the configured noise and bias (one task).

    Args:
        cfg: Fault knobs ``odometry_*``.
        seed: Seed of this task's noise stream.
    """

    def __init__(self, cfg: ModelFreeConfig, seed: int) -> None:
        self.std = np.array(
            [cfg.odometry_linear_std_m_s] * 3 + [cfg.odometry_angular_std_rad_s] * 3
        )
        self.bias = np.array([*cfg.odometry_linear_bias_m_s, *cfg.odometry_angular_bias_rad_s])
        self.rng = np.random.default_rng(seed)

    def twist(self, twist: ArrayLike) -> FloatArray:
        """``u + b + n`` for a twist ``(6,)`` (m/s, rad/s; camera frame)."""
        u = np.asarray(twist, dtype=float)
        return u + self.bias + self.std * self.rng.standard_normal(6)

    def increment(self, c_prev_T_c: ArrayLike, dt: float) -> FloatArray:
        """Corrupted increment ``exp6(twist(log6(c_prev_T_c) / dt) * dt)`` ``(4, 4)``."""
        return exp6(self.twist(log6(np.asarray(c_prev_T_c, dtype=float)) / dt) * dt)
