"""Tracker on synthetic detections: identities through crossings and occlusion, swap handling, gap limits."""
import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.vision.gaps import fill_gaps
from gaitfit.vision.track import Tracker


def _run(tracker, frames, max_extra=20):
    return np.array([tracker.step(d, max_extra) for d in frames])


def _det(points):
    p = np.array([q for q in points if q is not None], float).reshape(-1, 2)
    return np.concatenate([p, np.full((len(p), 1), 6.0)], axis=1)


def test_two_markers_crossing_keep_their_identity():
    # A moves right, B moves left on a line 3 px lower; they pass each other at frame 20.
    t = np.arange(41)
    a = np.stack([100 + 5.0 * t, np.full(41, 200.0)], axis=1)
    b = np.stack([300 - 5.0 * t, np.full(41, 203.0)], axis=1)
    frames = [_det([b[k], a[k]]) for k in t]                 # detection order carries no identity
    out = _run(Tracker(["A", "B"], [], {0: {0: tuple(a[0]), 1: tuple(b[0])}}), frames)
    np.testing.assert_allclose(out[:, 0], a)
    np.testing.assert_allclose(out[:, 1], b)


def test_hidden_marker_is_nan_and_comes_back_with_its_name():
    t = np.arange(60)
    a = np.stack([100 + 2.0 * t, 100 + 10 * np.sin(t / 9)], axis=1)
    b = a + [0.0, 30.0]
    c = a + [25.0, 15.0]
    hidden = (t >= 20) & (t < 30)                            # C hides for 10 frames
    frames = [_det([a[k], b[k], None if hidden[k] else c[k]]) for k in t]
    labels = {0: {0: tuple(a[0]), 1: tuple(b[0]), 2: tuple(c[0])}}
    out = _run(Tracker(["A", "B", "C"], [(0, 1, 2)], labels), frames)
    assert np.isnan(out[hidden, 2]).all()
    np.testing.assert_allclose(out[~hidden, 2], c[~hidden])
    np.testing.assert_allclose(out[:, 0], a)


def test_frames_without_detections_give_nan_not_positions():
    a = np.array([[50.0 + k, 60.0] for k in range(10)])
    frames = [_det([a[k]]) if k < 5 else _det([]) for k in range(10)]
    out = _run(Tracker(["A"], [], {0: {0: (50.0, 60.0)}}), frames)
    assert np.isnan(out[5:]).all() and not np.isnan(out[:5]).any()


def test_flipped_triangle_is_not_accepted():
    # A rigid triangle; in frame 5 two members jump onto each other's places (an impossible swap
    # the motion model cannot explain): the tracker must not report them swapped.
    tri = np.array([[0.0, 0.0], [30.0, 0.0], [0.0, 20.0]])
    frames = [_det(tri + [100 + 2 * k, 100]) for k in range(10)]
    frames[5] = _det([tri[0] + [110, 100], tri[2] + [110, 100] + [2, -1], tri[1] + [110, 100]])
    labels = {0: {i: tuple(tri[i] + [100, 100]) for i in range(3)}}
    out = _run(Tracker(["A", "B", "C"], [(0, 1, 2)], labels), frames)
    truth = np.array([tri + [100 + 2 * k, 100] for k in range(10)])
    err = np.linalg.norm(out - truth, axis=2)
    assert np.nanmax(err) < 3.0


def test_fill_gaps_fills_only_short_interior_gaps_and_flags_them():
    t = np.arange(30, dtype=float)
    x = np.stack([2 * t + 1, 3 * t], axis=1)[:, None, :]
    p = x.copy()
    p[5:8] = np.nan        # 3 frames: filled
    p[12:20] = np.nan      # 8 frames: too long
    p[:2] = np.nan         # at the start: never filled
    out, filled = fill_gaps(p, max_gap_frames=4)
    np.testing.assert_allclose(out[5:8], x[5:8])             # straight motion is filled exactly
    assert filled[5:8, 0].all() and filled.sum() == 3
    assert np.isnan(out[12:20]).all() and np.isnan(out[:2]).all()
    assert not fill_gaps(p, 0)[1].any()
    with pytest.raises(InputError):
        fill_gaps(p, -1)


def test_marker_back_from_a_gap_keeps_its_segment_length_not_a_look_alike():
    """A pelvis marker C (group with G, 100 px apart) hides for two frames while the segment turns
    (C moves 14 px across the G-C line); it comes back beside an unlabelled look-alike (the far
    side's landmark, never labelled) that lies nearer its straight-line extrapolation but 10 px
    too close to G: C takes its own detection, and the look-alike stays unlabelled afterwards."""
    t = np.arange(30)
    g = np.stack([300 + 3.0 * t, np.full(30, 300.0)], axis=1)
    c = g + [0.0, -100.0]
    c[12:] += [14.0, 0.0]                                                      # the segment turned
    far = g + [-4.0, -90.0]                                                    # look-alike, 90 px from G
    hidden = (t >= 10) & (t < 12)
    frames = [_det([g[k], None if hidden[k] else c[k]] + ([far[k]] if k >= 12 else [])) for k in t]
    out = _run(Tracker(["G", "C"], [(0, 1)], {0: {0: tuple(g[0]), 1: tuple(c[0])}}), frames)
    pred = c[9] + 3 * (c[9] - c[8])
    assert np.linalg.norm(far[12] - pred) < np.linalg.norm(c[12] - pred)     # the trap: nearer the extrapolation
    np.testing.assert_allclose(out[~hidden, 1], c[~hidden])
    assert np.isnan(out[hidden, 1]).all()


def _det_sized(points, diam):
    return np.array([(x, y, d) for (x, y), d in zip(points, diam)], float).reshape(-1, 3)


def test_a_small_reflection_beside_a_marker_is_not_taken_for_it():
    # A moves right 4 px a frame; at frames 10-14 it is hidden and a small reflection (3 px
    # against A's 12 px) sits where A's extrapolation points. A must stay NaN there and come back.
    t = np.arange(30)
    a = np.stack([100 + 4.0 * t, np.full(30, 200.0)], axis=1)
    hidden = (t >= 10) & (t < 15)
    frames = [_det_sized([a[k] + [1.0, 1.0]], [3.0]) if hidden[k] else _det_sized([a[k]], [12.0]) for k in t]
    labels = {0: {0: tuple(a[0])}}
    tr = Tracker(["A"], [], labels)
    tr.state.diam[0] = 12.0
    out = _run(tr, frames)
    assert np.isnan(out[hidden, 0]).all()
    np.testing.assert_allclose(out[~hidden, 0], a[~hidden])
    # without the size rule the reflection is taken (this is what the rule prevents)
    from gaitfit.vision.track import TrackSettings
    loose = Tracker(["A"], [], labels, TrackSettings(size_ratio=0.01, size_ratio_lost=0.01))
    loose.state.diam[0] = 12.0
    assert not np.isnan(_run(loose, frames)[hidden, 0]).all()


def test_gating_by_all_pairs_and_by_k_d_tree_agree():
    from gaitfit.vision import gating as T
    rng = np.random.default_rng(21)
    det = np.concatenate([rng.uniform(0, 1280, (300, 1)), rng.uniform(0, 720, (300, 1)), np.full((300, 1), 8.0)], 1)
    free = np.flatnonzero(rng.uniform(size=300) < 0.8)
    centres = rng.uniform((0, 0), (1280, 720), (12, 2))
    centres[3] = np.nan                                          # a marker without a prediction
    radius = rng.uniform(10, 80, 12)
    tree = T.near(det, free, centres, radius)                   # > DENSE_BLOBS free: the tree
    few = free[:T.DENSE_BLOBS]
    dense = T.near(det, few, centres, radius)
    d = np.linalg.norm(det[:, None, :2] - centres[None], axis=2)
    want = np.flatnonzero(np.nan_to_num((d <= radius[None]), nan=False).any(axis=1))
    np.testing.assert_array_equal(tree, np.intersect1d(want, free))
    np.testing.assert_array_equal(dense, np.intersect1d(want, few))
