"""Detection of the coloured target markers in an RGB image (OpenCV).

Each marker has its own saturated colour; a pixel belongs to a marker blob when its HSV
saturation and value pass the thresholds, blobs are the 8-connected components of those pixels,
and a blob is assigned to the marker whose hue is nearest to the blob's circular mean hue

    h_blob = atan2(sum_p sin h_p, sum_p cos h_p).

The measured image point of marker ``k`` is the intensity-weighted centroid of its blob,

    u_k = sum_p w_p u_p / sum_p w_p,   v_k = sum_p w_p v_p / sum_p w_p,   w_p = S_p V_p,

with pixel ``(u, v)`` at column ``u``, row ``v`` (pixel centres at integers, as OpenCV). A marker
is reported *missing* (NaN, ``found = False``) rather than guessed when no blob has its colour,
when the blob is smaller than ``min_area_px``, when its hue is farther than
``max_hue_error_deg`` from every marker, when two blobs claim the same colour (ambiguous), or
when the blob touches the image border (its centroid would be biased by the truncation).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from hybridvs.errors import EstimationError
from hybridvs.sim.config import DetectionConfig

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Pooling factor of the coarse blob search.
_POOL = 4
_POOL_KERNEL = np.ones((_POOL, _POOL), dtype=np.uint8)


@dataclass(frozen=True)
class Detection:
    """Markers found in one image.

    Attributes:
        uv_px: ``(N, 2)`` sub-pixel centroids, NaN for missing markers.
        found: ``(N,)`` mask of detected markers.
        area_px: ``(N,)`` blob areas in pixels (0 when missing).
        reason: ``(N,)`` why each missing marker is missing (``""`` when found): ``"absent"``,
            ``"ambiguous"`` or ``"border"``.
    """

    uv_px: FloatArray
    found: BoolArray
    area_px: FloatArray
    reason: tuple[str, ...]

    @property
    def count(self) -> int:
        """Number of markers detected."""
        return int(self.found.sum())


def rgb_to_hue_deg(rgb: FloatArray) -> FloatArray:
    """HSV hue in degrees ``[0, 360)`` of RGB colours ``(..., 3)`` in ``[0, 1]``."""
    rgb = np.asarray(rgb, dtype=float)
    px = np.clip(np.round(rgb.reshape(-1, 1, 3) * 255), 0, 255).astype(np.uint8)
    hsv = cv2.cvtColor(px, cv2.COLOR_RGB2HSV_FULL)
    return hsv[:, 0, 0].astype(float).reshape(rgb.shape[:-1]) * 360.0 / 256.0


def _hue_distance_deg(a: FloatArray, b: FloatArray) -> FloatArray:
    """Angular distance between hues, in ``[0, 180]`` degrees."""
    d = np.abs(a - b) % 360.0
    return np.minimum(d, 360.0 - d)


class MarkerDetector:
    """Finds the ``N`` coloured markers.

    Args:
        marker_rgb: ``(N, 3)`` marker colours in ``[0, 1]`` (saturated, distinct hues).
        cfg: Thresholds.

    Raises:
        EstimationError: two marker hues are too close to be told apart with ``cfg``.
    """

    def __init__(self, marker_rgb: FloatArray, cfg: DetectionConfig) -> None:
        self.cfg = cfg
        self.hues_deg = rgb_to_hue_deg(np.asarray(marker_rgb, dtype=float))
        n = len(self.hues_deg)
        if n > 1:
            d = _hue_distance_deg(self.hues_deg[:, None], self.hues_deg[None]) + 360 * np.eye(n)
            if d.min() <= 2 * cfg.max_hue_error_deg:
                raise EstimationError(
                    f"marker hues {d.min():.0f} deg apart cannot be separated with "
                    f"max_hue_error_deg = {cfg.max_hue_error_deg}"
                )

    def detect(self, image: NDArray[np.uint8]) -> Detection:
        """Detect the markers in an RGB image ``(H, W, 3)`` uint8.

        Blobs are first located on a 4x max-pooled copy of the mask (cheap connected
        components), then labelled and measured at full resolution inside each coarse box.

        Returns:
            The :class:`Detection`, markers in the order of ``marker_rgb``.
        """
        cfg = self.cfg
        H, W = image.shape[:2]
        n = len(self.hues_deg)
        hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV_FULL)
        lo = (0, round(cfg.min_saturation * 255), round(cfg.min_value * 255))
        mask = cv2.inRange(hsv, lo, (255, 255, 255))
        # Exact 4x4 max pooling: dilation over the block that starts at each pixel, subsampled.
        coarse = cv2.dilate(mask, _POOL_KERNEL, anchor=(0, 0))[::_POOL, ::_POOL]
        ncoarse, _, cstats, _ = cv2.connectedComponentsWithStats(coarse, connectivity=8)
        claims: list[list[tuple[float, float, int, bool]]] = [[] for _ in range(n)]
        for c in range(1, ncoarse):
            x, y, bw, bh = (int(v) for v in cstats[c, :4])
            x0, y0 = max(_POOL * x - _POOL, 0), max(_POOL * y - _POOL, 0)
            x1, y1 = min(_POOL * (x + bw) + _POOL, W), min(_POOL * (y + bh) + _POOL, H)
            for blob in self._blobs(hsv[y0:y1, x0:x1], mask[y0:y1, x0:x1], x0, y0, W, H):
                claims[blob[0]].append(blob[1:])
        uv = np.full((n, 2), np.nan)
        area = np.zeros(n)
        reason = ["absent"] * n
        for k, blobs in enumerate(claims):
            if len(blobs) > 1:
                reason[k] = "ambiguous"
            elif blobs and blobs[0][3]:
                reason[k] = "border"
            elif blobs:
                u, v, a, _ = blobs[0]
                uv[k] = (u, v)
                area[k] = a
                reason[k] = ""
        return Detection(uv, np.isfinite(uv[:, 0]), area, tuple(reason))

    def _blobs(
        self,
        hsv: NDArray[np.uint8],
        mask: NDArray[np.uint8],
        x0: int,
        y0: int,
        W: int,
        H: int,
    ) -> list[tuple[int, float, float, int, bool]]:
        """Blobs of a region: ``(marker, u, v, area, touches_border)`` of each accepted one."""
        cfg = self.cfg
        nlab, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
        out = []
        if nlab <= 1:
            return out
        hue = hsv[..., 0].astype(np.float64) * (2 * np.pi / 256.0)
        w = hsv[..., 1].astype(np.float64) * hsv[..., 2].astype(np.float64) * (1.0 / 65025.0)
        rows, cols = np.indices(mask.shape, dtype=np.float64)
        for b in range(1, nlab):
            a = int(stats[b, cv2.CC_STAT_AREA])
            if a < cfg.min_area_px:
                continue
            x, y, bw, bh = (int(v) for v in stats[b, :4])
            sl = (slice(y, y + bh), slice(x, x + bw))
            sel = labels[sl] == b
            h = hue[sl][sel]
            blob_hue = np.rad2deg(np.arctan2(np.sin(h).sum(), np.cos(h).sum())) % 360.0
            dist = _hue_distance_deg(blob_hue, self.hues_deg)
            k = int(np.argmin(dist))
            if dist[k] > cfg.max_hue_error_deg:
                continue
            wb = w[sl][sel]
            sw = wb.sum()
            u = x0 + float((wb * cols[sl][sel]).sum() / sw)
            v = y0 + float((wb * rows[sl][sel]).sum() / sw)
            border = x0 + x == 0 or y0 + y == 0 or x0 + x + bw == W or y0 + y + bh == H
            out.append((k, u, v, a, border))
        return out
