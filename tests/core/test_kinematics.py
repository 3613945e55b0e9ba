"""Planar chain (eq 10-12) vs DH chain (eq 7-8), segment-length invariance, scaling, validation."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from gaitfit.model.dh import dh_points, dh_transform
from gaitfit.model.skeleton import MODEL_POINTS, PAPER_LENGTHS, SEGMENTS, planar_points, skeleton_from_height, \
    skeleton_from_lengths

SK = skeleton_from_height(1.75)
PLANAR = jax.jit(planar_points)
DH = jax.jit(dh_points)
TOL = 1e-9
# (segment, proximal point, distal point) for the length-invariance check
SEGMENT_POINTS = {"trunk": ("pelvis", "neck"), "head": ("neck", "head"), "r_upper_arm": ("R.shoulder", "R.elbow"),
                  "r_forearm": ("R.elbow", "R.wrist"), "l_upper_arm": ("L.shoulder", "L.elbow"),
                  "l_forearm": ("L.elbow", "L.wrist"), "r_thigh": ("R.hip", "R.knee"), "r_shank": ("R.knee", "R.ankle"),
                  "r_foot": ("R.ankle", "R.toe"), "l_thigh": ("L.hip", "L.knee"), "l_shank": ("L.knee", "L.ankle"),
                  "l_foot": ("L.ankle", "L.toe")}
angles = st.lists(st.floats(-np.pi, np.pi), min_size=11, max_size=11)
roots = st.tuples(st.floats(-5, 5), st.floats(0, 2))


@settings(max_examples=60, deadline=None)
@given(angles, roots)
def test_planar_chain_equals_dh_chain(a, root):
    a = jnp.asarray(a)
    p2 = PLANAR(SK, a, jnp.asarray(root))
    p3 = DH(SK, a, jnp.asarray([*root, 0.0]))
    assert np.max(np.abs(np.asarray(p2) - np.asarray(p3[:, :2]))) < TOL


@settings(max_examples=60, deadline=None)
@given(angles, roots)
def test_segment_lengths_invariant_under_any_pose(a, root):
    p3 = np.asarray(DH(SK, jnp.asarray(a), jnp.asarray([*root, 0.0])))
    idx = {n: i for i, n in enumerate(MODEL_POINTS)}
    for seg, (p, q) in SEGMENT_POINTS.items():
        d = np.linalg.norm(p3[idx[q]] - p3[idx[p]])
        assert d == pytest.approx(float(SK.length(seg)), abs=TOL), seg
    heel_ankle = np.linalg.norm(p3[idx["R.heel"]] - p3[idx["R.ankle"]])
    assert heel_ankle == pytest.approx(float(np.hypot(SK.heel_back_m, SK.heel_down_m)), abs=TOL)


def test_standing_pose_by_hand():
    # All angles zero, no lean: trunk straight up, legs straight down, feet forward.
    sk = skeleton_from_height(2.59)  # 1 proportion unit = 1 cm
    p = np.asarray(planar_points(sk, jnp.zeros(11), jnp.array([0.0, 0.0])))
    idx = {n: i for i, n in enumerate(MODEL_POINTS)}
    np.testing.assert_allclose(p[idx["neck"]], [0.0, 1.00], atol=1e-12)
    np.testing.assert_allclose(p[idx["head"]], [0.0, 1.20], atol=1e-12)
    np.testing.assert_allclose(p[idx["R.knee"]], [0.0, -0.70], atol=1e-12)
    np.testing.assert_allclose(p[idx["R.ankle"]], [0.0, -1.30], atol=1e-12)
    np.testing.assert_allclose(p[idx["R.toe"]], [0.20, -1.30], atol=1e-12)
    np.testing.assert_allclose(p[idx["R.heel"]], [-0.08, -1.39], atol=1e-12)
    np.testing.assert_allclose(p[idx["R.wrist"]], [0.0, 1.00 - 0.90], atol=1e-12)


def test_knee_flexion_moves_ankle_backward():
    a = jnp.zeros(11).at[2].set(jnp.pi / 2)  # right knee flexed 90 degrees
    p = np.asarray(planar_points(SK, a, jnp.zeros(2)))
    knee, ankle = p[MODEL_POINTS.index("R.knee")], p[MODEL_POINTS.index("R.ankle")]
    np.testing.assert_allclose(ankle - knee, [-float(SK.length("r_shank")), 0.0], atol=1e-12)


def test_dh_transform_is_rigid():
    T = np.asarray(dh_transform(0.7, 0.1, 0.3, 0.4))
    np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(T[:3, 3], [0.3 * np.cos(0.7), 0.3 * np.sin(0.7), 0.1], atol=1e-14)


def test_skeleton_from_height_keeps_paper_proportions():
    sk = skeleton_from_height(1.80)
    ratios = np.asarray(sk.lengths_m) / np.asarray(PAPER_LENGTHS)
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-12)
    assert float(sk.height_m) == pytest.approx(1.80, rel=1e-12)


def test_non_positive_segment_length_rejected_eagerly_and_under_jit():
    lengths = np.asarray(SK.lengths_m).copy()
    lengths[SEGMENTS.index("r_shank")] = 0.0
    extras = dict(hip_half_width_m=0.1, shoulder_half_width_m=0.15, heel_back_m=0.05, heel_down_m=0.06)
    with pytest.raises(ValueError, match=r"r_shank length_m = 0 is outside the allowed range \(0, inf\) m"):
        skeleton_from_lengths(lengths, **extras)
    with pytest.raises(Exception, match=r"r_shank length_m = 0 is outside"):
        jax.block_until_ready(jax.jit(lambda l: skeleton_from_lengths(l, **extras).lengths_m)(jnp.asarray(lengths)))
    with pytest.raises(ValueError, match=r"height_m = -1.7"):
        skeleton_from_height(-1.7)
