"""gaitfit's BlazePose path against mediapipe 0.10.14 itself (fixture made in a separate environment).

tests/vision/reference/make_blazepose_fixture.py ran mediapipe's legacy pose graph on the first
20 frames of data/sports2d_walk/walk.mp4 and stored, per frame, the region the landmark model
ran on (observed from the graph's streams) and its landmarks, and mediapipe's noise floor
(itself under +-1 grey level of noise). Two checks:
- crop + decode: with mediapipe's region fed in, the landmarks agree within TOL_PX (median and
  95th percentile; full also at the maximum);
- own tracking: gaitfit's region-from-landmarks loop (smoothing included), restarted only
  where mediapipe ran its detector (gaitfit has none), stays within mediapipe's own noise floor.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from gaitfit.vision.markerless import LandmarkModel, PoseTracker, Roi

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "vision" / "reference" / "blazepose_reference.json"
CLIP = ROOT / "data" / "sports2d_walk" / "walk.mp4"
TOL_PX = 0.05
LEG = slice(23, 33)


@pytest.fixture(scope="module")
def reference():
    return json.loads(FIXTURE.read_text())


@pytest.fixture(scope="module")
def frames(reference):
    import cv2
    cap = cv2.VideoCapture(str(CLIP))
    out = []
    for _ in reference["frame_sha256"]:
        ok, bgr = cap.read()
        assert ok
        out.append(bgr)
    cap.release()
    got = [hashlib.sha256(f.tobytes()).hexdigest() for f in out]
    if got != reference["frame_sha256"]:
        pytest.fail("this OpenCV decodes data/sports2d_walk/walk.mp4 to other pixels than the ones the fixture "
                    f"was made from (OpenCV {reference['decoded_with_opencv']}): remake the fixture")
    return [np.ascontiguousarray(f[:, :, ::-1]) for f in out]


def _px_error(got, ref, size):
    return np.hypot((got[:, 0] - ref[:, 0]) * size[0], (got[:, 1] - ref[:, 1]) * size[1])


@pytest.mark.parametrize("model", ["full", "lite"])
def test_crop_and_decode_reproduce_mediapipe(reference, frames, model):
    size = reference["image_size"]
    net = LandmarkModel(model)
    errors, n = [], 0
    for img, ref in zip(frames, reference["models"][model]["frames"]):
        if ref["roi"] is None or ref["landmarks"] is None:
            continue
        lm = net.run(img, Roi(*ref["roi"]))
        assert lm.found
        want = np.array(ref["landmarks"])
        errors.append(_px_error(lm.points[:33], want, size))
        np.testing.assert_allclose(lm.points[:33, 3], want[:, 3], atol=2e-3)     # visibility
        n += 1
    e = np.concatenate(errors)
    assert n >= 15
    assert np.median(e) < TOL_PX and np.percentile(e, 95) < 0.1
    if model == "full":
        assert e.max() < TOL_PX


@pytest.mark.parametrize("model", ["full", "lite"])
def test_own_tracking_within_mediapipe_noise_floor(reference, frames, model):
    size = reference["image_size"]
    ref_frames = reference["models"][model]["frames"]
    tracker = PoseTracker(LandmarkModel(model), tuple(size))
    errors = []
    for k, img in enumerate(frames):
        if k == 0 or ref_frames[k - 1]["next_roi"] is None:       # mediapipe ran its detector here
            roi = ref_frames[k]["roi"]
            tracker.restart(None if roi is None else Roi(*roi))
        got = tracker.step(img)
        want = ref_frames[k]["landmarks"]
        assert (got.landmarks is None) == (want is None), f"frame {k}: pose found by one and not the other"
        if want is not None:
            want = np.array(want)
            ok = want[LEG, 3] > 0.5
            errors.append(_px_error(got.landmarks[LEG], want[LEG], size)[ok])
    e = np.concatenate(errors)
    floor = reference["models"][model]["noise_floor"]
    assert np.median(e) <= floor["median_px"]
    assert np.percentile(e, 95) <= floor["p95_px"]
    assert e.max() <= floor["max_px"]


def test_region_from_landmarks_matches_mediapipe_next_region(reference, frames):
    """The next region from gaitfit's own landmarks, on the first frame, equals mediapipe's to 0.01 px."""
    from gaitfit.vision.markerless import RoiFromLandmarks
    size = tuple(reference["image_size"])
    ref = reference["models"]["full"]["frames"][0]
    lm = LandmarkModel("full").run(frames[0], Roi(*ref["roi"]))
    nxt = RoiFromLandmarks(size).next_roi(lm.points[33:35])
    want = np.array(ref["next_roi"])
    got = nxt.as_array()
    assert np.abs((got[:4] - want[:4]) * np.array(size * 2)).max() < 0.01
    assert abs(got[4] - want[4]) < 1e-5
