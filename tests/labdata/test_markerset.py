"""Joint centres from marker sets: rigid cluster fits (CAST), Harrington hip, the real static trial."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gaitfit.errors import InputError
from gaitfit.intake.markers import load_markerset
from gaitfit.model.markerset import harrington_hip, joint_centres, markerset_from_dict, rigid_fit, segment_lengths
from gaitfit.model.tracks import MarkerTracks


def test_rigid_fit_matches_scipy_and_recovers_motion():
    rng = np.random.default_rng(1)
    ref = rng.normal(scale=0.05, size=(4, 3))
    rots = Rotation.random(50, random_state=2)
    shift = rng.normal(size=(50, 3))
    obs = np.einsum("tij,nj->tni", rots.as_matrix(), ref) + shift[:, None]
    obs[10, 2] = np.nan                       # one marker missing: 3 left, still a fit
    obs[20, :2] = np.nan                      # two missing: no fit
    rot, d, ok = rigid_fit(ref, obs)
    assert ok.sum() == 49 and not ok[20] and np.isnan(rot[20]).all()
    np.testing.assert_allclose(rot[ok], rots.as_matrix()[ok], atol=1e-10)
    np.testing.assert_allclose(d[ok], shift[ok], atol=1e-10)
    # independent: scipy's Kabsch on one frame with noise
    noisy = obs[5] + rng.normal(scale=1e-3, size=(4, 3))
    r_sp, _ = Rotation.align_vectors(noisy - noisy.mean(0), ref - ref.mean(0))
    r_gf, _, _ = rigid_fit(ref, noisy[None])
    np.testing.assert_allclose(r_gf[0], r_sp.as_matrix(), atol=1e-10)


def test_harrington_hand_computed():
    # ASIS 0.25 m apart at y = 1; PSIS 0.16 m behind: PW = 0.25, PD = 0.16 (gaitfit axes)
    ra, la = np.array([0.0, 1.0, 0.125]), np.array([0.0, 1.0, -0.125])
    rp, lp = np.array([-0.16, 1.0, 0.05]), np.array([-0.16, 1.0, -0.05])
    np.testing.assert_allclose(harrington_hip(ra, la, rp, lp, "R"), [-0.0483, 1 - 0.0859, 0.0898], atol=1e-12)
    np.testing.assert_allclose(harrington_hip(ra, la, rp, lp, "L"), [-0.0483, 1 - 0.0859, -0.0898], atol=1e-12)


def _cast_case():
    """A static trial and a moving trial of one rigid segment: 4 cluster markers + 2 anatomical ones."""
    rng = np.random.default_rng(5)
    cluster = rng.normal(scale=0.04, size=(4, 3)) + [0, 0.6, 0.1]
    anat = np.array([[0.0, 0.5, 0.15], [0.0, 0.5, 0.05]])            # lateral/medial epicondyle
    names = ("c1", "c2", "c3", "c4", "lat", "med")
    static = MarkerTracks(times_s=np.arange(3) / 100, positions_m=np.repeat(np.vstack([cluster, anat])[None], 3, 0),
                          names=names, rate_hz=100.0, source="static")
    rots = Rotation.from_euler("zx", np.column_stack([np.linspace(-0.8, 0.8, 30), np.linspace(0, 0.3, 30)])).as_matrix()
    shift = np.column_stack([np.linspace(0, 1, 30), np.zeros(30), np.zeros(30)])
    moving = np.einsum("tij,nj->tni", rots, np.vstack([cluster, anat])) + shift[:, None]
    moving[:, 4:] = np.nan                      # no anatomical markers while running
    trial = MarkerTracks(times_s=np.arange(30) / 100, positions_m=moving, names=names, rate_hz=100.0, source="run")
    truth = np.einsum("tij,j->ti", rots, anat.mean(0)) + shift
    ms = markerset_from_dict({"points": {"knee": {"static": ["lat", "med"], "cluster": ["c1", "c2", "c3", "c4"]},
                                         "c1": {"mean": ["c1"]}}})
    return static, trial, truth, ms


def test_cast_carries_static_point_into_moving_frames():
    static, trial, truth, ms = _cast_case()
    jc = joint_centres(trial, ms, static=static)
    assert jc.names == ("knee", "c1")
    np.testing.assert_allclose(jc.marker("knee"), truth, atol=1e-12)
    with pytest.raises(InputError, match="pass static="):
        joint_centres(trial, ms)
    bad_static = replace(static, positions_m=np.where(np.arange(6)[None, :, None] == 4, np.nan, static.positions_m))
    with pytest.raises(InputError, match=r"static trial has no samples of \['lat'\]"):
        joint_centres(trial, ms, static=bad_static)


@pytest.fixture(scope="module")
def rbds_static_and_run(rbds_dir):
    from gaitfit.io.rbds import load_rbds_markers
    return (load_rbds_markers(rbds_dir / "RBDS0041static.txt"),
            load_rbds_markers(rbds_dir / "RBDS0041runT252.txt"))


def test_segment_lengths_of_the_real_runner(rbds_static_and_run):
    static, _ = rbds_static_and_run
    seg = segment_lengths(static, load_markerset("rbds"))
    for side in "RL":
        assert 0.38 < seg[f"{side}.thigh_m"] < 0.52 and 0.36 < seg[f"{side}.shank_m"] < 0.50
        assert 0.85 < seg[f"{side}.hip_height_m"] < 1.10
    assert abs(seg["R.thigh_m"] - seg["L.thigh_m"]) < 0.02 and abs(seg["R.shank_m"] - seg["L.shank_m"]) < 0.02
    assert 0.12 < seg["hip_width_m"] < 0.22


def test_running_joint_centres_keep_segment_lengths(rbds_static_and_run):
    static, run = rbds_static_and_run
    ms = load_markerset("rbds")
    jc = joint_centres(run, ms, static=static)
    assert set(jc.names) == set(ms.points)
    seg = segment_lengths(static, ms)
    for side in "RL":
        for a, b, key in (("hip", "knee", "thigh"), ("knee", "ankle", "shank")):
            d = np.linalg.norm(jc.marker(f"{side}.{a}") - jc.marker(f"{side}.{b}"), axis=1)
            assert np.isfinite(d).mean() > 0.99
            # soft-tissue artefact moves clusters: the length stays within 2 cm, 1 cm SD
            assert abs(np.nanmean(d) - seg[f"{side}.{key}_m"]) < 0.02 and np.nanstd(d) < 0.01


def test_fallback_cluster_fills_frames_the_cluster_cannot():
    static, trial, truth, _ = _cast_case()
    pos = trial.positions_m.copy()
    pos[10:15, 0] = np.nan                                  # c1 lost: c1-c3 has only 2 markers there
    ms = markerset_from_dict({"points": {"knee": {"static": ["lat", "med"], "cluster": ["c1", "c2", "c3"],
                                                  "fallback_cluster": ["c2", "c3", "c4"]}}})
    only = markerset_from_dict({"points": {"knee": {"static": ["lat", "med"], "cluster": ["c1", "c2", "c3"]}}})
    lost = replace(trial, positions_m=pos)
    assert np.isnan(joint_centres(lost, only, static=static).marker("knee")[10:15]).all()
    np.testing.assert_allclose(joint_centres(lost, ms, static=static).marker("knee"), truth, atol=1e-12)


def test_4_5_m_s_knee_survives_thigh_marker_dropout(rbds_dir):
    from gaitfit.io.rbds import load_rbds_markers
    ms = load_markerset("rbds")
    jc = joint_centres(load_rbds_markers(rbds_dir / "RBDS0041runT452.txt"), ms,
                       static=load_rbds_markers(rbds_dir / "RBDS0041static.txt"))
    assert jc.missing_fraction()["L.knee"] == 0.0 and jc.missing_fraction()["pelvis"] == 0.0
