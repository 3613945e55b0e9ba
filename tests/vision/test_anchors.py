"""Markers without a group found where they peek out (the far pelvis): hand-placed blobs."""
import numpy as np

from gaitfit.vision.anchors import Anchor, acquire

# markers: 0 = near GTR (partner), 1 = far knee (anchor), 2 = far GTR (anchored)
ANCHORS = {2: Anchor(partner=0, anchor=1, reach_px=40.0, length_px=180.0)}


def _out():
    out = np.full((3, 2), np.nan)
    out[0] = (500.0, 300.0)
    out[1] = (520.0, 470.0)
    return out


def _run(blobs, diam=np.array([12.0, 10.0, np.nan]), used=None):
    det = np.array(blobs, float).reshape(-1, 3)
    out, used = _out(), set() if used is None else set(used)
    acquire(ANCHORS, det, used, out, diam, size_ratio=0.5)
    return out[2], used


def test_the_one_blob_near_the_partner_at_thigh_length_is_taken():
    # |(488, 292) - knee| = hypot(32, 178) = 180.9 (length within 25 %); 14 px from the near GTR
    # blob 0 is the near GTR itself, taken by it this frame
    xy, used = _run([(500.0, 300.0, 12.0), (488.0, 292.0, 10.0), (900.0, 100.0, 10.0)], used={0})
    assert tuple(xy) == (488.0, 292.0) and used == {0, 1}


def test_two_fitting_blobs_leave_it_unseen():
    xy, _ = _run([(488.0, 292.0, 10.0), (512.0, 292.0, 10.0)])
    assert np.isnan(xy).all()


def test_blobs_of_another_size_too_far_or_off_length_are_not_taken():
    assert np.isnan(_run([(488.0, 292.0, 3.0)])[0]).all()                 # a 3 px reflection
    assert np.isnan(_run([(450.0, 280.0, 10.0)])[0]).all()                # 54 px from the near GTR
    assert np.isnan(_run([(505.0, 380.0, 10.0)])[0]).all()                # 91 px from the knee: no thigh


def test_used_blobs_and_an_unseen_partner_are_respected():
    det = np.array([(488.0, 292.0, 10.0)])
    out, used = _out(), {0}
    acquire(ANCHORS, det, used, out, np.array([12.0, 10.0, np.nan]), 0.5)
    assert np.isnan(out[2]).all()
    out, used = _out(), set()
    out[0] = np.nan
    acquire(ANCHORS, det, used, out, np.array([12.0, 10.0, np.nan]), 0.5)
    assert np.isnan(out[2]).all()
