"""Make the BlazePose reference fixture: mediapipe 0.10.14's own landmarks and regions of interest.

mediapipe needs numpy<2 and protobuf<5, so it cannot live in gaitfit's environment; this
script is run once, by hand, in a separate one, and its output (blazepose_reference.json,
beside this file) is what tests/vision/test_markerless_reference.py compares gaitfit with.
Three steps, the first two in gaitfit's own environment (its OpenCV decodes the frames, so
mediapipe sees exactly the pixels gaitfit sees; H.264/MPEG-4 to BGR differs by a grey level
between OpenCV builds):

    python tests/vision/reference/make_blazepose_fixture.py excerpt SPORTS2D_DEMO.mp4 data/sports2d_walk/walk.mp4
    python tests/vision/reference/make_blazepose_fixture.py dump data/sports2d_walk/walk.mp4 frames.npz
    # a separate environment:
    #   python3 -m venv mpenv && mpenv/bin/pip install mediapipe==0.10.14 'numpy<2' 'protobuf<5'
    #   the lite model is not in the wheel: copy gaitfit/vision/markerless/models/pose_landmark_lite.tflite
    #   into the wheel's mediapipe/modules/pose_landmark/ (mediapipe would download it otherwise)
    mpenv/bin/python tests/vision/reference/make_blazepose_fixture.py run frames.npz \
        tests/vision/reference/blazepose_reference.json

`run` processes the frames with the legacy solution `mp.solutions.pose` (its graph
pose_landmark_cpu, smooth_landmarks=False so that the landmarks are the model's own, not
filtered; the region's one-euro smoothing of the auxiliary landmarks is always on) for
model_complexity 1 (full) and 0 (lite), and records per frame:
- `roi`: the region the landmark model was run on, as (x_center, y_center, width, height,
  rotation) normalised to the image: the graph's `pose_rect_from_detection` on the first frame
  (its detector; gaitfit has none), then the previous frame's `pose_rect_from_landmarks`
  (observed from the graph's own output stream, not reconstructed);
- `next_roi`: this frame's `pose_rect_from_landmarks`;
- `landmarks`: the 33 landmarks (x, y normalised to the image, z, visibility, presence).
It also measures mediapipe's noise floor: the same frames with independent integer noise of
-1, 0 or +1 grey level added to every channel of every pixel (seeded), tracked again from the
same first region, and the pixel distance to the clean run's landmarks (median, p95, max),
over the leg landmarks 23-32 with visibility > 0.5.
"""
from __future__ import annotations

import hashlib
import json
import sys

import numpy as np

N_FRAMES = 20
EXCERPT = (90, 150)     # frames of Sports2D's demo.mp4: two people walking in side view
LEG = list(range(23, 33))


def excerpt(src, dst):
    import cv2
    cap = cv2.VideoCapture(src)
    fps = cap.get(cv2.CAP_PROP_FPS)
    w = h = None
    writer = None
    for k in range(EXCERPT[1]):
        ok, frame = cap.read()
        if not ok:
            raise SystemExit(f"{src}: ended at frame {k}")
        if k < EXCERPT[0]:
            continue
        if writer is None:
            h, w = frame.shape[:2]
            writer = cv2.VideoWriter(dst, cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))
        writer.write(frame)
    writer.release()


def dump(video, out):
    import cv2
    cap = cv2.VideoCapture(video)
    frames = []
    while len(frames) < N_FRAMES:
        ok, frame = cap.read()
        if not ok:
            break
        frames.append(frame)
    np.savez_compressed(out, frames=np.array(frames), opencv=cv2.__version__)


def _rect(r):
    return [r.x_center, r.y_center, r.width, r.height, r.rotation]


def _track(frames_rgb, complexity):
    """Per frame: roi used, next roi, 33 landmarks; with the graph's own streams."""
    from mediapipe.python.solution_base import SolutionBase
    from mediapipe.python.solutions import pose as mp_pose
    mp_pose._download_oss_pose_landmark_model(complexity)
    sol = SolutionBase(binary_graph_path=mp_pose._BINARYPB_FILE_PATH,
                       side_inputs={"model_complexity": complexity, "smooth_landmarks": False,
                                    "enable_segmentation": False, "smooth_segmentation": False,
                                    "use_prev_landmarks": True},
                       outputs=["pose_landmarks", "pose_rect_from_landmarks", "pose_rect_from_detection"])
    rows, prev = [], None
    for img in frames_rgb:
        res = sol.process({"image": img})
        roi = prev if prev is not None else (_rect(res.pose_rect_from_detection)
                                             if res.pose_rect_from_detection is not None else None)
        lms = None if res.pose_landmarks is None else [
            [p.x, p.y, p.z, p.visibility, p.presence] for p in res.pose_landmarks.landmark]
        nxt = None if res.pose_rect_from_landmarks is None else _rect(res.pose_rect_from_landmarks)
        rows.append({"roi": roi, "next_roi": nxt, "landmarks": lms})
        prev = nxt
    sol.close()
    return rows


def _floor(clean, noisy, w, h):
    d = []
    for a, b in zip(clean, noisy):
        if a["landmarks"] is None or b["landmarks"] is None:
            continue
        la, lb = np.array(a["landmarks"]), np.array(b["landmarks"])
        ok = (la[LEG, 3] > 0.5)
        dd = np.hypot((la[LEG, 0] - lb[LEG, 0]) * w, (la[LEG, 1] - lb[LEG, 1]) * h)
        d.extend(dd[ok].tolist())
    d = np.array(d)
    return {"median_px": float(np.median(d)), "p95_px": float(np.percentile(d, 95)), "max_px": float(d.max()),
            "n": int(d.size)}


def run(frames_npz, out):
    import mediapipe
    z = np.load(frames_npz)
    frames_bgr = z["frames"]
    rgb = [np.ascontiguousarray(f[:, :, ::-1]) for f in frames_bgr]
    rng = np.random.default_rng(20250101)
    noisy = [np.clip(f.astype(np.int16) + rng.integers(-1, 2, f.shape), 0, 255).astype(np.uint8) for f in rgb]
    h, w = frames_bgr.shape[1:3]
    models = {}
    for name, cx in (("full", 1), ("lite", 0)):
        clean = _track(rgb, cx)
        models[name] = {"frames": clean, "noise_floor": _floor(clean, _track(noisy, cx), w, h)}
    doc = {"mediapipe": mediapipe.__version__, "graph": "pose_landmark_cpu (legacy mp.solutions.pose)",
           "decoded_with_opencv": str(z["opencv"]), "image_size": [int(w), int(h)],
           "frame_sha256": [hashlib.sha256(f.tobytes()).hexdigest() for f in frames_bgr],
           "excerpt_of_demo_mp4": list(EXCERPT), "noise": "integer -1/0/+1 grey level per channel, seed 20250101",
           "models": models}
    with open(out, "w") as f:
        json.dump(doc, f, separators=(",", ":"))


if __name__ == "__main__":
    cmd, *a = sys.argv[1:]
    {"excerpt": excerpt, "dump": dump, "run": run}[cmd](*a)
