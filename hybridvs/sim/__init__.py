"""MuJoCo scene of the UR5 with its wrist camera and the marker target.

Off-screen rendering defaults to EGL (``MUJOCO_GL=egl``); the variable must be set before
``mujoco`` is first imported. Importing any module of this package runs this file first;
modules outside it that use MuJoCo import ``hybridvs.sim`` before ``mujoco``.

``hybridvs.config`` (the scenario) and :mod:`hybridvs.sim.config` (its ``[mujoco]`` table)
import each other; importing the scenario module first makes the order well defined whichever
of the two a user imports.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import hybridvs.config  # noqa: F401  (see the module docstring)
