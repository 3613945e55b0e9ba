"""The landmark set: marker set validation, two planes, landmark -> model point offsets, automatic labels."""
import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.io.video_tracks import load_video_markerset
from gaitfit.model.tracks import MarkerTracks
from gaitfit.vision.markerset import video_markerset_from_dict


@pytest.fixture(scope="module")
def sag():
    return load_video_markerset("video_sagittal")


def test_landmark_set_loads_as_a_validated_dataclass(sag):
    assert sag.names[:6] == ("R.Iliac.Crest", "R.GTR", "R.Knee", "R.Ankle", "R.Heel", "R.MT5")
    assert sag.near_side == "R" and sag["names"] == sag.names
    assert set(sag.model) == {f"{s}.{p}" for s in "RL" for p in ("hip", "knee", "ankle", "heel", "toe")}
    assert sag.model["L.knee"].axis == ("L.Knee", "L.Ankle")
    assert sag.depths()[sag.names.index("L.Knee")] > 0.1 and sag.depths()[0] <= 0


@pytest.mark.parametrize("bad, message", [
    ({"model": {"R.hip": {"landmark": "R.Nope", "axis": ["R.A", "R.B"], "offset_m": [0, 0]}}}, "unknown markers"),
    ({"model": {"R.hip": {"landmark": "R.A", "axis": ["R.A", "R.B"], "offset": [0, 0]}}}, "expects keys"),
    ({"depth_m": {"R.A": 5.0}}, "depth"),
    ({"near_side": "up"}, "near_side"),
])
def test_bad_landmark_sets_are_refused(bad, message):
    data = {"markers": ["R.A", "R.B"], "near_side": "R", **bad}
    with pytest.raises(InputError, match=message):
        video_markerset_from_dict("x.toml", data)


def test_plane_geometry_and_far_plane_against_the_camera():
    from gaitfit.vision.calibration import Calibration, plane_of_camera
    from gaitfit.vision.camera import look_at_side
    from gaitfit.vision.landmarks import pixels_to_planes, plane_geometry
    cam = look_at_side([1.0, 0.9, 0.2], 4.0, fx_px=1800.0, width_px=1280, height_px=720, dist=(-0.1, 0.05, 0, 0, 0))
    z_near = 0.35
    h = plane_of_camera(cam, z_near)
    foot, dist = plane_geometry(h)
    np.testing.assert_allclose(foot, cam.centre_m[:2], atol=1e-9)
    assert dist == pytest.approx(cam.centre_m[2] - z_near, abs=1e-9)
    far = np.array([[0.4, 0.5, z_near - 0.17], [1.6, 0.1, z_near - 0.17]])
    near = np.array([[0.4, 0.5, z_near], [1.6, 0.1, z_near]])
    px = cam.project(np.stack([near, far], axis=1))              # [2 points, 2 markers, 2]
    xy = pixels_to_planes(Calibration(camera=cam, plane_h=h), px, [0.0, 0.17])
    np.testing.assert_allclose(xy[:, 0], near[:, :2], atol=1e-6)
    np.testing.assert_allclose(xy[:, 1], far[:, :2], atol=1e-6)
    one_plane = Calibration(camera=cam, plane_h=h).pixels_to_plane(px[:, 1])
    assert np.abs(one_plane - far[:, :2]).max() > 0.02             # a one-plane calibration is cm off


def test_model_points_hand_computed(sag):
    names = sag.names
    pos = np.full((2, len(names), 2), np.nan)
    for k, (x, y) in enumerate([(0.1, 1.1), (0.1, 0.9), (0.1, 0.5), (0.1, 0.1), (0.0, 0.0), (0.2, 0.0)]):
        pos[0, k] = pos[1, k] = (x, y)
    pos[1, names.index("R.Knee")] = np.nan                          # a hidden knee
    tr = MarkerTracks(times_s=np.arange(2) / 60, positions_m=pos, names=names, rate_hz=60.0)
    from gaitfit.vision.landmarks import model_points
    mp = model_points(tr, sag, {"R.hip": (-0.04, 0.03)})
    # thigh axis GTR -> knee points straight down: along = -y, left of it = +x (forward)
    np.testing.assert_allclose(mp.marker("R.hip")[0], [0.1 + 0.03, 0.9 + 0.04])
    a, b = sag.model["R.toe"].offset_m                               # foot axis heel -> MT5 points +x
    np.testing.assert_allclose(mp.marker("R.toe")[0], [0.2 + a, 0.0 + b])
    assert np.isnan(mp.marker("R.hip")[1]).all() and np.isnan(mp.marker("R.ankle")[1]).all()
    assert np.isnan(mp.marker("L.knee")).all()


def test_landmarks_give_the_lab_joint_centres_on_a_running_trial(sag, rbds_dir):
    """Synthesised landmarks of a real running trial + the static-trial offsets -> the rbds joint centres."""
    from gaitfit.intake.markers import load_markerset
    from gaitfit.io.rbds import load_rbds_markers
    from gaitfit.model.markerset import joint_centres
    from gaitfit.vision.landmarks import model_points, offsets_from_static, synthesise_landmarks
    static = load_rbds_markers(rbds_dir / "RBDS0041static.txt")
    run = load_rbds_markers(rbds_dir / "RBDS0041runT352.txt").slice_time(0.0, 3.0)
    rbds = load_markerset("rbds")
    lm = synthesise_landmarks(run, static, sag)
    sag2 = MarkerTracks(times_s=lm.times_s, positions_m=lm.select(sag.names).positions_m[:, :, :2],
                        names=sag.names, rate_hz=lm.rate_hz)
    got = model_points(sag2, sag, offsets_from_static(static, sag, rbds))
    ref = joint_centres(run, rbds, static=static, names=list(sag.model))
    # the hip centre sits on the pelvis, the GTR on the femur: carried by the thigh axis it is
    # ~2 cm off while the thigh swings (measured 18 mm); the other points are within 1.5 cm
    for name, tol_m in (("R.knee", 0.015), ("R.ankle", 0.015), ("R.toe", 0.015), ("L.knee", 0.015),
                        ("L.ankle", 0.015), ("R.hip", 0.025)):
        err = np.linalg.norm(got.marker(name) - ref.marker(name)[:, :2], axis=1)
        assert np.sqrt(np.nanmean(err ** 2)) < tol_m, name


def _body_detections(sag, scale=450.0, origin=(300.0, 650.0), swing_deg=35.0):
    """Detections [n, 3] of a running-like pose from the template: the far leg swung forward about the hip."""
    pts = []
    hip = np.array(sag.template["R.GTR"])
    c, s = np.cos(np.radians(swing_deg)), np.sin(np.radians(swing_deg))
    for n in sag.names:
        if n.startswith("L.") and ("Iliac" in n or "GTR" in n):
            continue                                                  # hidden behind the near pelvis
        p = np.array(sag.template[n])
        if n.startswith("L."):
            d = p - hip
            p = hip + np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]]) * 0.95   # forward, a bit further away
        pts.append((origin[0] + scale * p[0], origin[1] - scale * p[1], 7.0 if n.startswith("R.") else 6.6))
    return np.array(pts)


def test_whole_body_labels_from_one_frame(sag):
    from gaitfit.vision.autolabel_body import label_body
    det = _body_detections(sag)
    rng = np.random.default_rng(3)
    order = rng.permutation(len(det))
    clutter = np.array([[1100.0, 80.0, 6.0]])                         # a bright spot far from the body
    labels = label_body(np.concatenate([det[order], clutter]), sag)
    assert labels is not None
    labels.pop("_diam")
    want = [n for n in sag.names if not (n.startswith("L.") and ("Iliac" in n or "GTR" in n))]
    got = {sag.names[m]: xy for m, xy in labels.items()}
    legs = {lm: {got[f"R.{lm}"], got[f"L.{lm}"]} for lm in ("Knee", "Ankle", "Heel", "MT5")}
    for n, row in zip(want, det):                                      # right landmark, leg side open
        if n.split(".", 1)[1] in ("Iliac.Crest", "GTR"):
            assert got[n] == pytest.approx(tuple(row[:2]))
        else:
            assert tuple(row[:2]) in legs[n.split(".", 1)[1]]


def test_no_labels_when_a_leg_is_missing(sag):
    from gaitfit.vision.autolabel_body import label_body
    det = _body_detections(sag)
    assert label_body(det[:-3], sag) is None


def test_cluster_set_gives_the_lab_joint_centres_on_running_trials(rbds_dir):
    """video_side (cluster plates): joint centres carried by the plates with offsets from the standing
    trial match the rbds joint centres on the running trials (the plates' sagittal projection, i.e.
    perfect tracks in their planes); the far leg's hip and knee are not in the set."""
    from gaitfit.intake.markers import load_markerset
    from gaitfit.io.rbds import load_rbds_markers
    from gaitfit.model.markerset import joint_centres
    from gaitfit.vision.landmarks import model_points, offsets_from_static
    side = load_video_markerset("video_side")
    assert "L.knee" not in side.model and "L.hip" not in side.model
    rbds = load_markerset("rbds")
    static = load_rbds_markers(rbds_dir / "RBDS0041static.txt")
    offsets = offsets_from_static(static, side, rbds)
    np.testing.assert_allclose(offsets["R.knee"], side.model["R.knee"].offset_m, atol=1e-3)   # the stated priors
    for trial in ("RBDS0041runT252.txt", "RBDS0041runT452.txt"):
        run = load_rbds_markers(rbds_dir / trial).slice_time(0.0, 3.0)
        plane = MarkerTracks(times_s=run.times_s, positions_m=run.select(side.names).positions_m[:, :, :2],
                             names=side.names, rate_hz=run.rate_hz)
        got = model_points(plane, side, offsets)
        ref = joint_centres(run, rbds, static=static, names=list(side.model))
        for name in side.model:       # measured 5-13 mm RMS over the three trials
            err = np.linalg.norm(got.marker(name) - ref.marker(name)[:, :2], axis=1)
            assert np.sqrt(np.nanmean(err ** 2)) < 0.015, (trial, name)


def test_a_small_spot_in_place_of_a_marker_is_not_labelled_as_it(sag):
    from gaitfit.vision.autolabel_body import label_body
    det = _body_detections(sag)
    assert label_body(det, sag) is not None
    spot = det.copy()
    spot[5, 2] = 2.0                                   # R.MT5 (row 5) replaced by a 2 px reflection
    assert label_body(spot, sag) is None


def test_automatic_labels_say_why_they_failed(sag, tmp_path):
    from gaitfit.vision.autolabel import labels_from_template
    from gaitfit.vision.video import VideoWriter
    video = tmp_path / "empty.avi"
    with VideoWriter(video, 30.0, (320, 240)) as w:
        for _ in range(12):
            w.write(np.full((240, 320, 3), 40, np.uint8))
    with pytest.raises(InputError, match=r"of 6 frames tried, 6 had fewer than the 10 blobs needed"):
        labels_from_template(video, sag, max_seconds=0.4, tries_per_s=15.0)


def test_far_pelvis_anchors_scale_the_template_by_the_labelled_near_thigh(sag):
    from gaitfit.vision.autolabel_body import FAR_PELVIS_REACH_M, far_pelvis_anchors
    det = _body_detections(sag, scale=450.0)                      # the near leg is the template, unturned
    names = list(sag.names)
    near = [n for n in names if not (n.startswith("L.") and ("Iliac" in n or "GTR" in n))]
    labels = {7: {names.index(n): tuple(row[:2]) for n, row in zip(near, det)}}
    anchors = far_pelvis_anchors(sag, labels)
    assert set(anchors) == {names.index("L.Iliac.Crest"), names.index("L.GTR")}
    a = anchors[names.index("L.GTR")]
    tpl = sag.template
    want = 450.0 * np.hypot(tpl["L.GTR"][0] - tpl["L.Knee"][0], tpl["L.GTR"][1] - tpl["L.Knee"][1])
    assert a.length_px == pytest.approx(want, rel=1e-9)
    assert a.reach_px == pytest.approx(450.0 * FAR_PELVIS_REACH_M, rel=1e-9)
    assert (a.partner, a.anchor) == (names.index("R.GTR"), names.index("L.Knee"))
    labels[7][names.index("L.GTR")] = (0.0, 0.0)                  # labelled by hand: no anchor for it
    assert set(far_pelvis_anchors(sag, labels)) == {names.index("L.Iliac.Crest")}
