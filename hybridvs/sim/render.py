"""Off-screen rendering of the wrist camera (``mujoco.Renderer``, EGL by default).

On a software OpenGL (Mesa llvmpipe) shadows, reflections, the skybox and multisampling
dominate the cost of a frame (~50 ms at 640x480 instead of a few ms), so they are off unless the
scenario's ``[mujoco.render]`` table turns them on. Every drawn geom costs ~0.1-0.5 ms there, so
the arm, its camera mount and the scenery out of view (floor, pedestal) are not drawn in the
wrist image unless ``full_scene`` is set. The image is returned top row first, RGB,
``(H, W, 3)`` uint8, with pixel ``(u, v)`` at column ``u`` and row ``v`` (OpenCV convention).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from hybridvs.errors import BackendError
from hybridvs.sim.config import RenderConfig
from hybridvs.sim.scene import ROBOT_GROUP, SCENERY_GROUP


class CameraRenderer:
    """Renders one camera of a model at a fixed resolution.

    Args:
        model: The compiled model (its off-screen buffer must be at least ``width x height``).
        camera_id: Camera to render.
        width, height: Image size in pixels.
        options: Visual effects to enable.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        camera_id: int,
        width: int,
        height: int,
        options: RenderConfig,
    ) -> None:
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as err:  # GL context creation raises several types
            raise BackendError(
                f"cannot create a {width}x{height} MuJoCo renderer ({err}); set MUJOCO_GL=egl or "
                "osmesa for off-screen rendering"
            ) from None
        self.camera_id = camera_id
        scn = self._renderer.scene
        scn.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = options.shadows
        scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = options.reflections
        scn.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = options.skybox
        self._option = mujoco.MjvOption()
        if not options.full_scene:
            self._option.geomgroup[ROBOT_GROUP] = 0
            self._option.geomgroup[SCENERY_GROUP] = 0
        self._image = np.empty((height, width, 3), dtype=np.uint8)

    def render(self, data: mujoco.MjData) -> NDArray[np.uint8]:
        """Render the camera at the state ``data`` (kinematics must be up to date).

        Returns:
            ``(H, W, 3)`` uint8 RGB image, top row first (a view of an internal buffer that the
            next call overwrites; copy it to keep it).
        """
        self._renderer.update_scene(data, camera=self.camera_id, scene_option=self._option)
        return self._renderer.render(out=self._image)

    def close(self) -> None:
        """Release the GL context."""
        self._renderer.close()
