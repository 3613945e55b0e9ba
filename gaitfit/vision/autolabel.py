"""Automatic labels from the marker set's template: group shapes, one common scale, order along the body.

In the first seconds of the video, find a frame where every group's standing shape
(template, metres, turned into image axes: forward = right, up = up) fits a set of
detections with a rotation and a scale shared by all groups, where the groups lie in
the template's top-to-bottom order (pelvis above thigh above shank above feet), and
where no other placement fits as well. Its detections become the labels.
"""
from __future__ import annotations

import numpy as np

from gaitfit.errors import InputError
from gaitfit.vision.detect import DetectSettings, detect_markers
from gaitfit.vision.shapes import match_shape

SCALE_RANGE_PX_PER_M = (80.0, 4000.0)
MAX_ROTATION_RAD = np.radians(110)
SCALE_SPREAD = 0.2          # groups' scales may differ by this fraction (depth, plate turning)
SHAPE_TOLERANCE = 0.15      # of the group's size
UNIQUE_MARGIN_PX = 1.0      # the runner-up placement must be this much worse
NEAR_FAR_WINDOW_S = 1.5     # landmark sets: frames after the label frame that tell the near leg from the far


def _shapes(ms: dict):
    names, tpl = ms["names"], ms.get("template", {})
    out = []
    for g in ms["groups"]:
        if not all(names[k] in tpl for k in g):
            raise InputError(f"{ms['path']}: automatic labelling needs a [template] position for every "
                             f"grouped marker; give --labels instead")
        xy = np.array([tpl[names[k]] for k in g], float)
        out.append(np.stack([xy[:, 0], -xy[:, 1]], axis=1))   # image axes: y down
    return out


def label_frame(det: np.ndarray, ms: dict) -> dict[int, tuple[float, float]] | None:
    """Labels {marker index: (x, y)} for one frame's detections [n, 3], or None when not sure."""
    shapes = _shapes(ms)
    order = sorted(range(len(shapes)), key=lambda i: -len(shapes[i]))
    free = np.ones(len(det), dtype=bool)
    found: dict[int, tuple] = {}
    for gi in order:
        shape = shapes[gi]
        size = float(np.max(np.linalg.norm(shape[:, None] - shape[None], axis=2)))
        cand = np.flatnonzero(free)
        if found:
            s0 = np.median([f[1] for f in found.values()])
            scale_range = (s0 * (1 - SCALE_SPREAD), s0 * (1 + SCALE_SPREAD))
        else:
            scale_range = SCALE_RANGE_PX_PER_M
        tol = max(2.0, SHAPE_TOLERANCE * size * scale_range[0])
        m = match_shape(shape, det[cand, :2], tol_px=tol, scale_range=scale_range,
                        max_rotation_rad=MAX_ROTATION_RAD, min_members=len(shape))
        if m is None or (m.runner_up and m.runner_up[0] == len(shape)
                         and m.runner_up[1] < m.residual_px + UNIQUE_MARGIN_PX):
            return None
        assign = {a: int(cand[j]) for a, j in m.assignment.items()}
        free[list(assign.values())] = False
        found[gi] = (assign, m.scale)
    centre_y = [np.mean([det[j, 1] for j in found[gi][0].values()]) for gi in range(len(shapes))]
    tpl_y = [-np.mean(s[:, 1]) for s in shapes]                      # template height of each group
    for a in range(len(shapes)):
        for b in range(len(shapes)):
            if tpl_y[a] - tpl_y[b] > 0.2 and centre_y[a] >= centre_y[b]:   # clearly higher groups stay higher
                return None
    labels = {}
    for gi, (assign, _) in found.items():
        for a, j in assign.items():
            labels[ms["groups"][gi][a]] = (float(det[j, 0]), float(det[j, 1]))
    return labels


def labels_from_template(video, ms: dict, *, max_seconds: float = 3.0, tries_per_s: float = 15.0) -> dict:
    """{frame: {marker: (x, y)}} for the first frame (within max_seconds) that labels unambiguously.

    A landmark set (one marker per landmark) is labelled by gaitfit.vision.autolabel_body:
    the whole body's chain in kinematic order, then the near and far legs told apart by
    which one the other hides in the following frames.
    """
    from gaitfit.vision.video import VideoReader
    detect = DetectSettings(**ms.get("detection", {}))
    landmark = bool(ms.get("near_side"))
    if landmark:
        from gaitfit.vision.autolabel_body import label_body, near_far
    dets = []
    found = None
    need = _needed(ms, landmark)
    tally = {"tried": 0, "few": 0}
    with VideoReader(video, gray=detect.hsv_low is None) as r:     # the tracker's own input
        limit = int(max_seconds * r.fps)
        every = max(1, int(round(r.fps / tries_per_s)))
        fps = r.fps
        for k, frame in enumerate(r):
            if k >= limit:
                break
            if found is None and k % every and not landmark:
                continue
            det = detect_markers(frame, detect)
            dets.append(det)
            if found is None and k % every == 0:
                tally["tried"] += 1
                tally["few"] += len(det) < need
                labels = label_body(det, ms) if landmark else label_frame(det, ms)
                if labels is not None and not landmark:
                    return {k: labels}
                if labels is not None:
                    found = (k, labels)
            if found is not None and k - found[0] >= NEAR_FAR_WINDOW_S * fps:
                break
    if found is not None:
        return {found[0]: near_far(found[1], dets[found[0]:], ms, fps)}
    raise InputError(f"{video}: could not label the markers from the template in the first {max_seconds:g} s: of "
                     f"{tally['tried']} frames tried, {tally['few']} had fewer than the {need} blobs needed (markers "
                     f"hidden or not detected: check [detection]), {tally['tried'] - tally['few']} had no placement "
                     "of the template that fits uniquely (a pose or blobs that match it twice, or not at all); "
                     "give --labels marker,frame,x_px,y_px")


def _needed(ms: dict, landmark: bool) -> int:
    """Blobs a frame must hold to be labelled: every grouped marker, or for a landmark set the body
    chain (near pelvis and both legs: the far pelvis, behind the near one, is not labelled)."""
    if landmark:
        from gaitfit.vision.autolabel_body import BODY_MARKERS
        return BODY_MARKERS
    return sum(len(g) for g in ms["groups"])
