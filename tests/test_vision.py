"""Coloured-marker detector on synthetic images with known sub-pixel centres."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from hybridvs.errors import EstimationError
from hybridvs.sim.config import DetectionConfig
from hybridvs.sim.scene import marker_colours
from hybridvs.vision.detect import MarkerDetector, rgb_to_hue_deg

W, H = 640, 480
SHIFT = 8  # cv2 drawing with 8 fractional bits


def _image(centres: np.ndarray, radius: float, colours: np.ndarray) -> np.ndarray:
    """White-grey background, anti-aliased discs at sub-pixel ``centres`` (OpenCV pixels)."""
    img = np.full((H, W, 3), 200, dtype=np.uint8)
    img[: H // 2] = (120, 118, 115)  # a darker low-saturation region (table-like)
    for (u, v), c in zip(centres, colours, strict=True):
        if not np.all(np.isfinite((u, v))):
            continue
        centre = (round(u * (1 << SHIFT)), round(v * (1 << SHIFT)))
        col = tuple(int(255 * x) for x in c)
        cv2.circle(img, centre, round(radius * (1 << SHIFT)), col, -1, cv2.LINE_AA, SHIFT)
    return img


@pytest.fixture(scope="module")
def detector() -> MarkerDetector:
    return MarkerDetector(marker_colours(6), DetectionConfig())


def _centres(rng: np.random.Generator) -> np.ndarray:
    base = np.array([[100, 100], [300, 90], [520, 120], [110, 380], [330, 300], [540, 400]])
    return base + rng.uniform(-5, 5, base.shape)


def test_marker_hues_are_the_six_primaries_and_secondaries():
    np.testing.assert_allclose(
        rgb_to_hue_deg(marker_colours(6)), [0, 60, 120, 180, 240, 300], atol=1.5
    )


def test_subpixel_centroids_of_antialiased_discs(detector):
    rng = np.random.default_rng(0)
    errors = []
    for _ in range(10):
        c = _centres(rng)
        det = detector.detect(_image(c, rng.uniform(6, 15), marker_colours(6)))
        assert det.found.all(), det.reason
        errors.append(np.linalg.norm(det.uv_px - c, axis=-1))
    errors = np.concatenate(errors)
    assert np.median(errors) < 0.03 and errors.max() < 0.1, (np.median(errors), errors.max())


def test_missing_marker_is_nan_and_flagged(detector):
    c = _centres(np.random.default_rng(1))
    c[2] = np.nan
    det = detector.detect(_image(c, 10, marker_colours(6)))
    assert not det.found[2] and np.all(np.isnan(det.uv_px[2])) and det.reason[2] == "absent"
    assert det.found[[0, 1, 3, 4, 5]].all()
    assert det.count == 5


def test_marker_cut_by_the_border_is_missing(detector):
    c = _centres(np.random.default_rng(2))
    c[0] = (4.0, 200.0)  # the disc of radius 10 is cut by the left border
    det = detector.detect(_image(c, 10, marker_colours(6)))
    assert not det.found[0] and det.reason[0] == "border"


def test_two_blobs_of_one_colour_are_ambiguous(detector):
    c = _centres(np.random.default_rng(3))
    img = _image(c, 10, marker_colours(6))
    cv2.circle(img, (400, 200), 9, (255, 0, 0), -1)  # a second red blob
    det = detector.detect(img)
    assert not det.found[0] and det.reason[0] == "ambiguous"
    assert det.found[1:].all()


def test_small_blobs_and_unsaturated_colours_are_rejected(detector):
    c = np.full((6, 2), np.nan)
    img = _image(c, 10, marker_colours(6))
    cv2.circle(img, (200, 200), 1, (255, 0, 0), -1)  # 5 px: noise
    cv2.circle(img, (300, 300), 12, (200, 120, 110), -1)  # reddish but low saturation
    det = detector.detect(img)
    assert det.count == 0 and det.reason == ("absent",) * 6


def test_off_hue_colour_is_not_assigned(detector):
    c = np.full((6, 2), np.nan)
    img = _image(c, 10, marker_colours(6))
    cv2.circle(img, (300, 300), 12, (255, 128, 0), -1)  # orange: 30 deg from red and yellow
    assert detector.detect(img).count == 0


def test_close_hues_are_refused():
    with pytest.raises(EstimationError, match="hues"):
        MarkerDetector(np.array([[1.0, 0.0, 0.0], [1.0, 0.2, 0.0]]), DetectionConfig())
