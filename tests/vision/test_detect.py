"""Detection: sub-pixel centres of hand-placed discs, rejection of clutter, colour mode, empty frames."""
import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.vision.detect import DetectSettings, detect_markers
from gaitfit.vision.render import marker_alpha

cv2 = pytest.importorskip("cv2")


def _frame(centres, radius=4.0, shape=(240, 320), level=230, bg=40, colour=None):
    img = np.full(shape + (3,), bg, np.float32)
    for c in centres:
        a, x0, y0 = marker_alpha(np.array([c], float), radius)
        h, w = a.shape
        col = np.array(colour or (level,) * 3, np.float32)
        img[y0:y0 + h, x0:x0 + w] = img[y0:y0 + h, x0:x0 + w] * (1 - a[..., None]) + col * a[..., None]
    return np.rint(img).astype(np.uint8)


def test_subpixel_centres_of_discs():
    rng = np.random.default_rng(3)
    centres = [(40 + 60 * i + rng.uniform(0, 1), 50 + 45 * j + rng.uniform(0, 1)) for i in range(4) for j in range(3)]
    det = detect_markers(_frame(centres))
    assert len(det) == len(centres)
    d = np.linalg.norm(det[:, None, :2] - np.array(centres)[None], axis=2).min(axis=0)
    assert d.max() < 0.05
    assert np.allclose(det[:, 2], 8.0, atol=1.0)


def test_clutter_is_rejected():
    img = _frame([(100.3, 100.7)])
    cv2.line(img, (10, 200), (300, 200), (250, 250, 250), 2)          # long bright line
    cv2.circle(img, (250, 60), 30, (250, 250, 250), -1)               # lamp, 60 px across
    img[20, 20] = 255                                                 # hot pixel
    cv2.circle(img, (200, 140), 12, (250, 250, 250), 2)               # ring: not filled
    det = detect_markers(img, DetectSettings(max_diameter_px=40))
    assert len(det) == 1 and np.allclose(det[0, :2], (100.3, 100.7), atol=0.05)


def test_empty_frame_gives_no_detections():
    assert detect_markers(np.full((100, 100, 3), 30, np.uint8)).shape == (0, 3)


def test_colour_mode_takes_only_the_given_colour():
    img = _frame([(60.2, 60.4)], colour=(40, 200, 40))                # green marker (BGR)
    img = np.maximum(img, _frame([(160.6, 60.1)]))                     # white marker
    s = DetectSettings(hsv_low=(45, 120, 80), hsv_high=(75, 255, 255))
    det = detect_markers(img, s)
    assert len(det) == 1 and np.allclose(det[0, :2], (60.2, 60.4), atol=0.15)


def test_bad_input_is_explicit():
    with pytest.raises(InputError, match="uint8"):
        detect_markers(np.zeros((10, 10), np.float32))


def _noisy_near_threshold(rng, shape=(360, 640), mean=146.0, sigma=4.0):
    """A flat background just under the threshold with sensor noise: hundreds of pixels cross it."""
    return np.clip(rng.normal(mean, sigma, shape), 0, 255).astype(np.float32)


@pytest.mark.parametrize("seed", [11, 12])
def test_noise_of_a_background_near_the_threshold_gives_no_blobs(seed):
    rng = np.random.default_rng(seed)
    img = _noisy_near_threshold(rng)
    centres = [(120.0 + rng.uniform(0, 1), 90.0 + rng.uniform(0, 1)), (400.0 + rng.uniform(0, 1), 250.0)]
    for c in centres:
        a, x0, y0 = marker_alpha(np.array([c], float), 5.0)
        h, w = a.shape
        img[y0:y0 + h, x0:x0 + w] = img[y0:y0 + h, x0:x0 + w] * (1 - a) + 240.0 * a
    gray = np.rint(img).astype(np.uint8)
    assert (gray > 150).sum() > 500                       # the noise does cross the threshold
    det = detect_markers(gray)
    assert len(det) == 2
    d = np.linalg.norm(det[:, None, :2] - np.array(centres)[None], axis=2).min(axis=0)
    assert d.max() < 0.3
    # threshold alone (min_contrast=0) keeps the specks: the rule is what removes them
    assert len(detect_markers(gray, DetectSettings(min_contrast=0))) > 2


def test_a_bright_neighbour_inside_the_window_does_not_pull_the_centre():
    # a marker whose 3 px margin reaches the end of a bright line (a belt stripe), not touching it
    img = _frame([(100.4, 100.6)], radius=6.0, shape=(200, 200))
    img[90:93, 60:93] = 220                                  # ends 1-2 px left of the marker's edge window
    det = detect_markers(img)
    near = det[np.linalg.norm(det[:, :2] - (100.4, 100.6), axis=1) < 3]
    assert len(near) == 1 and np.allclose(near[0, :2], (100.4, 100.6), atol=0.05)
