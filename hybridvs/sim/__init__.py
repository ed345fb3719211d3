"""MuJoCo scene of the UR5 with its wrist camera and the marker target.

Off-screen rendering defaults to EGL (``MUJOCO_GL=egl``); the variable must be set before
``mujoco`` is first imported, so every module of this package imports ``hybridvs.sim`` first.

``hybridvs.config`` (the scenario) and :mod:`hybridvs.sim.config` (its ``[mujoco]`` table)
import each other; importing the scenario module first makes the order well defined whichever
of the two a user imports.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import hybridvs.config  # noqa: F401  (see the module docstring)
