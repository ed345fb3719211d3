"""The backend interface shared by the ideal camera and the MuJoCo arm.

A backend simulates ``B`` independent tasks at once (``B = 1`` for one run). At each control
period the runner calls :meth:`Backend.observe` then :meth:`Backend.apply` with the commanded
camera twists.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from hybridvs.laws.base import Measurement

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass
class Observation:
    """Everything observed (and the ground truth) at one control period, batched.

    Attributes:
        measurement: What the laws may use (measured points, depth and pose estimates).
        uv_px: Measured pixel coordinates ``(B, N, 2)`` (NaN where not measured).
        true_uv_px: Exact projections of the target points ``(B, N, 2)``.
        in_image: ``(B, N)`` whether each exact projection is inside the image, in front.
        true_w_T_c: True camera pose in the world ``(B, 4, 4)``.
        true_c_T_o: True target pose in the camera frame ``(B, 4, 4)``.
        extras: Backend-specific per-iteration values to log, each ``(B, ...)``, keyed by a
            column prefix (e.g. ``"q"`` for joint positions).
        status: ``(B,)`` backend stop reasons (empty string when fine), e.g. a joint limit.
        image: The rendered camera image ``(H, W, 3)`` uint8 of task 0 when the backend renders
            (for viewers; not recorded in the trajectory), else ``None``.
    """

    measurement: Measurement
    uv_px: FloatArray
    true_uv_px: FloatArray
    in_image: BoolArray
    true_w_T_c: FloatArray
    true_c_T_o: FloatArray
    extras: dict[str, FloatArray] = field(default_factory=dict)
    status: NDArray[np.str_] | None = None
    image: NDArray[np.uint8] | None = None


class Backend(Protocol):
    """What the runner needs from a backend."""

    #: Number of simultaneous tasks.
    batch_size: int

    def observe(self) -> Observation:
        """Measure the current state (render, detect, estimate).

        Returns fresh arrays every call: the runner records them without copying.
        """
        ...

    def apply(self, twist: FloatArray, dt: float) -> None:
        """Move each camera by its twist ``(B, 6)`` (camera frame) held for ``dt`` seconds."""
        ...

    def close(self) -> None:
        """Release resources (renderers, files)."""
        ...
